
# -- appended to the IMAGE reference by the test: the wrong part ---------------------------------
"""Wrong: a nominal pixel scale (110 cm / 327 px) about the picture's centre, no calibration."""


def calibrate(pixels, points):
    return {"cm_per_pixel": 110.0 / (9.0 / (0.0275 / 1.5))}


def to_table(model, pixels, height):
    s = model["cm_per_pixel"]
    return [[30.0 + (179.0 - v) * s, (240.0 - u) * s] for u, v in pixels]
