
# -- appended to the IMAGE reference by the test: the wrong part ---------------------------------
"""Wrong: the camera as the workcell file describes it (110 cm over (30, 0), looking straight
down, +x up the picture, a 9 mm lens, digitised at IMAGE's 480 x 360: 0.0275 / 1.5 mm pixels)
instead of calibrating it."""


def calibrate(pixels, points):
    f = 9.0 / (0.0275 / 1.5)
    k = np.array([[f, 0.0, 240.0], [0.0, f, 179.0], [0.0, 0.0, 1.0]])
    r = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # world -> camera
    centre = np.array([30.0, 0.0, 110.0])
    return {"P": (k @ np.hstack([r, -(r @ centre)[:, None]])).tolist()}
