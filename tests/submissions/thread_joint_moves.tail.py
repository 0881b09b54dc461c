
# -- appended to the THREAD reference by the test: the wrong part --------------------------------
"""Wrong: each line a joint-space move between its ends (no knots): the tip swings off the line."""


def ends_only(self):
    return [(0.0, self.joints(0.0)), (1.0, self.joints(1.0))]


StraightLine.knots = ends_only
