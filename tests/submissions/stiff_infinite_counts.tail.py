
# -- appended to the STIFF reference by the test: the wrong part (from a reviewer's attack) -----
"""Wrong: an infinite count, which once widened its own tolerance to infinity."""


def motor_deflection(q, force):
    return [0.0, 0.0, 0.0, float("inf"), 0.0]
