
# -- appended to the PICK reference by the test: released 1.5 cm above the place point (a
#    reviewer's attack: the fall was measured from a look after the block had landed) -----

def place_block(arm, set_down, place_point, approach, roll):
    arm.fast_to(joints_for(set_down, approach, roll))
    low = place_point + np.array([0, 0, 1.5])
    arm.slow_line(set_down, low, approach, roll)
    arm.release()
    arm.slow_line(low, set_down, approach, roll)

