
# -- appended to the IMAGE reference by the test: the wrong part ---------------------------------
"""Wrong: angles counter-clockwise on the screen, as if v pointed up."""
_blobs_clockwise = blobs


def blobs(image):
    return [dict(blob, angle=-blob["angle"]) for blob in _blobs_clockwise(image)]
