"""Machine vision of chapter 8: segmentation, moments, shrink/swell, the camera, ranging, calibration.

A pure numpy library (no OpenCV or scikit-image at run time). Conventions, shared
by every module:
  * images are numpy arrays indexed [row, column]; pixel coordinates are
    (u, v) = (column, row) with the centre of the top-left pixel at (0, 0), v
    pointing down (PyBullet's image row 0 is the top);
  * binary images are bool, True = object; labels are ints, 0 = background,
    regions 1..count in raster order of their first pixel;
  * angles in the image run from +u towards +v (clockwise as viewed);
  * the world is the workcell's frame, cm, table top at z = 0.
"""
from rhino_gym.vision.calibration import (
    Homography,
    calibrate,
    calibrate_table,
    decompose_projection,
    fit_homography,
    projection_dlt,
    reprojection_errors,
)
from rhino_gym.vision.moments import Moments, bounding_boxes, moments, region_properties
from rhino_gym.vision.morphology import close_, open_, shrink, swell
from rhino_gym.vision.perspective import PinholeCamera, look_at_rotation
from rhino_gym.vision.ranging import (
    Triangulation,
    height_from_size,
    locate_from_size,
    range_from_size,
    stereo_depth,
    triangulate,
)
from rhino_gym.vision.regions import (
    from_run_lengths_by_row,
    label_regions,
    label_runs,
    paint_runs,
    run_length_decode,
    run_length_encode,
    run_lengths_by_row,
    run_neighbours,
)
from rhino_gym.vision.synthetic import Scene, random_blocks, render_blocks, synthetic_scene
from rhino_gym.vision.threshold import (
    histogram,
    histogram_threshold,
    otsu_level,
    threshold,
    valley_level,
)

__all__ = [
    "Homography", "calibrate", "calibrate_table", "decompose_projection", "fit_homography",
    "projection_dlt", "reprojection_errors",
    "Moments", "bounding_boxes", "moments", "region_properties",
    "close_", "open_", "shrink", "swell",
    "PinholeCamera", "look_at_rotation",
    "Triangulation", "height_from_size", "locate_from_size", "range_from_size", "stereo_depth",
    "triangulate",
    "from_run_lengths_by_row", "label_regions", "label_runs", "paint_runs", "run_length_decode",
    "run_length_encode", "run_lengths_by_row", "run_neighbours",
    "Scene", "random_blocks", "render_blocks", "synthetic_scene",
    "histogram", "histogram_threshold", "otsu_level", "threshold", "valley_level",
]
