
# -- appended to the THREAD reference by the test: the wrong part (a reviewer's attack) --------
"""Wrong: the rod's tip poked 0.15 cm past each frame's mid-plane, inside the hole, and backed
out, with joint-space moves between the lines' ends: once 9/10, for never passing through."""
_read = parse_job


def parse_job(text):
    job = _read(text)
    job["depth"] = [0.15]
    return job


def ends_only(self):
    return [(0.0, self.joints(0.0)), (1.0, self.joints(1.0))]


StraightLine.knots = ends_only
