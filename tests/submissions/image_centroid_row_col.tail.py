
# -- appended to the IMAGE reference by the test: the wrong part ---------------------------------
"""Wrong: centroids as (row, column), the order numpy indexes arrays in, not (u, v)."""
_blobs_in_u_v = blobs


def blobs(image):
    return [dict(blob, centroid=blob["centroid"][::-1]) for blob in _blobs_in_u_v(image)]
