
# -- appended to the PICK reference by the test: the wrong part ----------------------------------
"""Wrong: no speed variation. The straight lines to and from the part are run at full speed
too (every motor flat out), as the moves between the parts are."""


def _full_speed_line(self, start, end, approach, roll):
    self.fast_to(joints_for(end, approach, roll))


Arm.slow_line = _full_speed_line
