
# -- appended to the PICK reference by the test: the wrong part ----------------------------------
"""Wrong: no lift-off point. The arm goes from wherever it is straight to the pick point, every
motor at once (joint-interpolated, not along the approach vector), so the fingers come in
across the chute's stop and the next block instead of straight down into the chute."""


def pick_block(arm, lift_off, pick_point, approach, roll):
    arm.fast_to(joints_for(pick_point, approach, roll))
    held = arm.grasp()
    arm.slow_line(pick_point, lift_off, approach, roll)
    return held
