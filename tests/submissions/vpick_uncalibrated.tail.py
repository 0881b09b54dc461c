
# -- appended to the VPICK reference by the test: the wrong part ----------------------------------
"""Wrong: the camera taken to be where the job says it nominally is; the marks never used."""


def calibrate(image, job):
    corners = [(x, y) for x in (10.0, 50.0) for y in (-30.0, 30.0)]
    pixels = np.array([nominal_pixel(job, x, y, job.mark_height / 2) for x, y in corners])
    return Camera(fit_homography(pixels, np.array(corners)), job.camera, job.mark_height / 2)
