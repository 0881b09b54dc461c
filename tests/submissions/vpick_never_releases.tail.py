
# -- appended to the VPICK reference by the test: the wrong part ----------------------------------
"""Wrong: over the target the gripper is never opened."""


def _hold_on(self, counts):
    self.line.wait(0.5)


Arm.open = _hold_on
