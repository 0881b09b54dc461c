
# -- appended to the VPICK reference by the test: the wrong part ----------------------------------
"""Wrong: the blocks told apart by area alone, the largest taken for the bar, the next for the
cube, the next for the small one: the plate, about as large as the bar, is forgotten."""


def find_blocks(image, camera, job):
    far, half = ARM_STRIP
    found = []
    for pixels in regions(image < BLOCK_LEVEL):
        area, centroid, angle, _ = moments(pixels)
        where = camera.point(centroid, 0.0)
        if (where[0] < far and abs(where[1]) < half) or math.hypot(*where) < BASE_RADIUS:
            continue
        if min(math.hypot(where[0] - x, where[1] - y) for x, y in job.marks) < MARK_CLEAR:
            continue
        found.append((area * camera.cm2_per_pixel(centroid), centroid, angle, pixels))
    found.sort(key=lambda item: -item[0])
    named = {}
    for name, (_, centroid, angle, pixels) in zip(("bar", "cube", "small"), found):
        height = job.sizes[name][2]
        centre = camera.point(centroid, height / 2)
        if name == "bar":
            tip = camera.point(centroid + 5 * np.array([math.cos(angle), math.sin(angle)]), height / 2)
            across = math.atan2(*(tip - centre)[::-1]) + math.pi / 2
        else:
            across = box_angle(np.array([camera.point(p, height) for p in pixels]))
        named[name] = (centre, across)
    return named
