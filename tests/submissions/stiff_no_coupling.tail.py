
# -- appended to the STIFF reference by the test: the wrong part ---------------------------------
"""Wrong: the motors' stiffness taken for the joints', as if no chain coupled them."""


def joint_stiffness():
    return K_MOTOR.copy()
