
# -- appended to the PICK reference by the test: the wrong part ----------------------------------
"""Wrong: lets go of each block at the set-down point, NU cm above its target, instead of
setting it down at the place point first."""


def place_block(arm, set_down, place_point, approach, roll):
    arm.fast_to(joints_for(set_down, approach, roll))
    arm.release()
