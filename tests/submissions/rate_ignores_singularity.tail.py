
# -- appended to the RATE reference by the test: the wrong part ----------------------------------
"""Wrong: a plain inverse of the Jacobian, its steps never scaled to the motors' speed."""
MAX_SPEED = MAX_SPEED * 1000.0


def damped_step(J, dx):
    return np.linalg.solve(J, dx)
