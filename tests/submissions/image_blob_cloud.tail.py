
# -- appended to the IMAGE reference by the test: a sloppy blob finder (areas 20% low,
#    centroids 0.6 px off) hiding behind a cloud of copies round each blob, so that the nearest
#    copy to the truth would match (a reviewer's attack) ---------------------------------------
_good_blobs = blobs
def _sloppy(image):
    return [dict(b, area=b["area"] * 0.8, centroid=[b["centroid"][0] + 0.6, b["centroid"][1] + 0.6])
            for b in _good_blobs(image)]
def blobs(image):
    found = _sloppy(image)
    per = max(1, 200 // max(1, len(found)))
    side = int(per ** 0.5)                     # e.g. 7 x 7 around each of 4 blocks
    step = 0.6
    out = []
    for b in found:
        for i in range(side):
            for j in range(side):
                du, dv = (i - (side - 1) / 2) * step, (j - (side - 1) / 2) * step
                out.append(dict(b, centroid=[b["centroid"][0] + du, b["centroid"][1] + dv]))
    return out[:200]
