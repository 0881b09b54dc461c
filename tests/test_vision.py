"""The chapter 8 vision library against scikit-image, OpenCV and PyBullet on the same inputs."""
from __future__ import annotations

import ast
import json
from pathlib import Path

import numpy as np
import pytest

from conftest import module_of
from rhino_gym.vision import (
    PinholeCamera, bounding_boxes, calibrate, calibrate_table, close_, decompose_projection,
    fit_homography, from_run_lengths_by_row, height_from_size, histogram, histogram_threshold,
    label_regions, locate_from_size, moments, open_, range_from_size, region_properties,
    render_blocks, reprojection_errors, run_length_decode, run_length_encode, run_lengths_by_row,
    run_neighbours, shrink, stereo_depth, swell, synthetic_scene, threshold, triangulate,
)
from rhino_gym.vision import look_at_rotation

cv2 = pytest.importorskip("cv2")
skimage_filters = pytest.importorskip("skimage.filters")
skimage_measure = pytest.importorskip("skimage.measure")
skimage_morphology = pytest.importorskip("skimage.morphology")

REPO = Path(__file__).resolve().parents[1]
CM = 0.01  # the sim hands PyBullet metres


def random_binaries(seed: int, count: int = 60):
    """Random binary images: sizes from 1 x 1 up, densities from empty to full, blocks and noise."""
    rng = np.random.default_rng(seed)
    yield np.zeros((7, 9), bool)
    yield np.ones((7, 9), bool)
    yield np.ones((1, 1), bool)
    yield rng.random((1, 30)) < 0.5
    yield rng.random((30, 1)) < 0.5
    for _ in range(count):
        shape = tuple(int(n) for n in rng.integers(1, 48, 2))
        yield rng.random(shape) < rng.choice([0.05, 0.3, 0.5, 0.6, 0.8, 0.97])
    yield synthetic_scene((120, 160), 8, seed=seed).labels > 0
    yield rng.random((120, 160)) < 0.55


def same_partition(a: np.ndarray, b: np.ndarray) -> bool:
    """Two label images name the same regions (background 0 in both), whatever the numbers."""
    if not np.array_equal(a == 0, b == 0):
        return False
    pairs = np.unique(np.stack([a[a > 0], b[a > 0]]), axis=1)
    return len(np.unique(pairs[0])) == pairs.shape[1] == len(np.unique(pairs[1]))


# -- 8.1 thresholding ---------------------------------------------------------------------------
def grey_images(seed: int):
    rng = np.random.default_rng(seed)
    for k in range(40):
        yield rng.integers(0, 256, tuple(rng.integers(1, 40, 2))).astype(np.uint8)
        yield synthetic_scene(seed=k, count=int(rng.integers(1, 8)), noise=float(rng.uniform(0, 25))).image
        shape = (30, 40)
        yield np.where(rng.random(shape) < rng.uniform(0.05, 0.9), rng.normal(80, 12, shape),
                       rng.normal(170, 15, shape)).clip(0, 255).astype(np.uint8)
    yield rng.integers(50, 53, (10, 10)).astype(np.uint16)
    yield np.array([[0, 255]], np.uint8)


def test_otsu_level_is_scikit_images_and_opencvs():
    for image in grey_images(0):
        ours, theirs = histogram_threshold(image), skimage_filters.threshold_otsu(image)
        assert ours == theirs or np.array_equal(image > ours, image > theirs), (ours, theirs)
        assert isinstance(ours, int)
        if image.dtype == np.uint8 and image.min() < image.max():
            _, opencv = cv2.threshold(image, 0, 1, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
            assert np.array_equal(image > ours, opencv > 0)


def test_otsu_on_float_images_is_within_half_a_bin_of_scikit_images():
    rng = np.random.default_rng(1)
    for _ in range(30):
        image = rng.normal(0.0, 1.0, (40, 50))
        image[:20] += rng.uniform(1, 6)
        bin_width = (image.max() - image.min()) / 256
        # skimage names a bin by its centre, we by its upper edge (so a bin is never split)
        assert abs(histogram_threshold(image) - skimage_filters.threshold_otsu(image)) <= bin_width / 2 + 1e-12


def test_bright_and_dark_objects_are_complementary_at_one_level():
    image = synthetic_scene(seed=3).image
    level = histogram_threshold(image)
    assert np.array_equal(threshold(image, level), ~threshold(image, level, dark_objects=True))
    assert np.array_equal(threshold(image, level), image > level)


@pytest.mark.parametrize("method", ["otsu", "valley"])
def test_both_levels_find_the_blocks_of_a_synthetic_scene(method):
    for seed in range(6):
        scene = synthetic_scene(seed=seed, count=6)
        level = histogram_threshold(scene.image, method)
        assert np.array_equal(threshold(scene.image, level, dark_objects=True), scene.labels > 0)


def test_valley_level_lies_in_the_gap_between_two_modes():
    rng = np.random.default_rng(2)
    image = np.concatenate([rng.integers(20, 60, 3000), rng.integers(150, 200, 500)]).astype(np.uint8)
    level = histogram_threshold(image.reshape(50, 70), "valley")
    assert 60 <= level < 150


def test_histogram_and_odd_inputs():
    counts, levels = histogram(np.array([[3, 3, 5]], np.uint8))
    assert counts.tolist() == [2, 0, 1] and levels.tolist() == [3, 4, 5]
    assert histogram_threshold(np.full((4, 4), 7, np.uint8)) == 7  # one grey: nothing is brighter
    assert not threshold(np.full((4, 4), 7, np.uint8), 7).any()
    with pytest.raises(ValueError, match="unknown threshold method"):
        histogram_threshold(np.zeros((2, 2)), "median")
    with pytest.raises(ValueError, match="empty"):
        histogram(np.zeros((0, 3)))


# -- 8.1 run-length encoding ----------------------------------------------------------------------
def test_runs_of_a_small_image():
    image = np.array([[0, 1, 1, 0, 1],
                      [0, 0, 0, 0, 0],
                      [1, 1, 1, 1, 1]], bool)
    assert run_length_encode(image).tolist() == [[0, 1, 3], [0, 4, 5], [2, 0, 5]]
    assert run_lengths_by_row(image) == [[1, 2, 1, 1, 0], [5], [0, 5, 0]]


def test_run_length_round_trips():
    for image in random_binaries(3):
        runs = run_length_encode(image)
        assert runs.shape[1] == 3 and runs.dtype == np.int64
        assert np.array_equal(run_length_decode(runs, image.shape), image)
        assert int((runs[:, 2] - runs[:, 1]).sum()) == int(image.sum())
        assert np.all(np.diff(runs[:, 0] * (image.shape[1] + 1) + runs[:, 1]) > 0)  # raster order
        rows = run_lengths_by_row(image)
        assert all(sum(r) == image.shape[1] for r in rows)
        assert np.array_equal(from_run_lengths_by_row(rows, image.shape[1]), image)


def test_decoding_refuses_runs_off_the_image():
    with pytest.raises(ValueError, match="outside"):
        run_length_decode(np.array([[0, 3, 9]]), (2, 5))
    with pytest.raises(ValueError, match="sum to the width"):
        from_run_lengths_by_row([[1, 2]], 5)


# -- 8.1 region labeling --------------------------------------------------------------------------
@pytest.mark.parametrize("connectivity,skimage_connectivity", [(4, 1), (8, 2)])
def test_labels_are_scikit_images_and_opencvs(connectivity, skimage_connectivity):
    for image in random_binaries(4):
        labels, count = label_regions(image, connectivity)
        assert labels.shape == image.shape and labels.dtype == np.int64
        # skimage also numbers in raster order of the first pixel: equal, not just equivalent
        assert np.array_equal(labels, skimage_measure.label(image, connectivity=skimage_connectivity))
        n, theirs = cv2.connectedComponents(image.astype(np.uint8), connectivity=connectivity)
        assert count == n - 1 and same_partition(labels, theirs)


def test_label_order_and_diagonal_touch():
    image = np.array([[0, 0, 1, 0],
                      [1, 0, 0, 1],
                      [0, 1, 0, 0]], bool)
    labels4, count4 = label_regions(image, 4)
    assert count4 == 4 and labels4.tolist() == [[0, 0, 1, 0], [2, 0, 0, 3], [0, 4, 0, 0]]
    labels8, count8 = label_regions(image, 8)
    assert count8 == 2 and labels8.tolist() == [[0, 0, 1, 0], [2, 0, 0, 1], [0, 2, 0, 0]]
    # a U: the two arms get one label once the bottom joins them, numbered by the first pixel
    u_shape = np.array([[0, 1, 0, 1], [0, 1, 0, 1], [0, 1, 1, 1]], bool)
    assert label_regions(u_shape)[1] == 1 and label_regions(u_shape)[0][0, 3] == 1


@pytest.mark.parametrize("connectivity", [4, 8])
def test_run_neighbours_are_every_touching_pair_once(connectivity):
    slack = 1 if connectivity == 8 else 0
    for image in random_binaries(5, count=30):
        runs = run_length_encode(image)
        i, j = run_neighbours(runs, image.shape[1], connectivity)
        above, below = runs[:, None, :], runs[None, :, :]  # every pair, by brute force
        touching = ((below[..., 0] == above[..., 0] + 1) & (above[..., 1] < below[..., 2] + slack)
                    & (below[..., 1] < above[..., 2] + slack))
        brute = set(zip(*(k.tolist() for k in np.nonzero(touching))))
        found = list(zip(i.tolist(), j.tolist()))
        assert len(found) == len(set(found)) and set(found) == brute


def test_labeling_refuses_a_bad_connectivity():
    with pytest.raises(ValueError, match="4 or 8"):
        label_regions(np.ones((2, 2)), 6)
    with pytest.raises(ValueError, match="2D"):
        label_regions(np.ones(4))


def test_a_synthetic_scene_segments_into_its_blocks():
    scene = synthetic_scene((240, 320), 12, seed=7)
    binary = threshold(scene.image, histogram_threshold(scene.image), dark_objects=True)
    labels, count = label_regions(binary, 8)
    assert count == len(scene.blocks) and same_partition(labels, scene.labels)


# -- 8.2 moments ----------------------------------------------------------------------------------
def labelled_images():
    """Blocks and specks; at 640 x 480 the regions sit far from the origin (raw moments ~1e12)."""
    rng = np.random.default_rng(6)
    for shape, blocks, specks, seeds in (((120, 160), 6, 0.01, 2), ((480, 640), 30, 0.0005, 1)):
        for seed in range(seeds):
            scene = synthetic_scene(shape, blocks, seed=seed)
            yield label_regions((scene.labels > 0) | (rng.random(shape) < specks), 8)[0]


def relative(ours, theirs, scale):
    return np.abs(np.asarray(ours) - theirs) / np.maximum(np.abs(theirs), scale)


def test_moments_are_scikit_images():
    for labels in labelled_images():
        table = region_properties(labels)
        props = skimage_measure.regionprops(labels)
        assert len(table) == len(props)
        for k, region in enumerate(props):
            mu = region.moments_central  # skimage: mu[p, q] has p for rows, so our mu_pq is mu[q, p]
            ours = [table.mu20[k], table.mu11[k], table.mu02[k], table.mu30[k], table.mu21[k],
                    table.mu12[k], table.mu03[k]]
            theirs = [mu[0, 2], mu[1, 1], mu[2, 0], mu[0, 3], mu[1, 2], mu[2, 1], mu[3, 0]]
            assert np.all(relative(ours, theirs, 1e-6) <= 1e-9)
            assert table.area[k] == region.area
            assert np.all(relative(table.centroid_rc[k], region.centroid, 1.0) <= 1e-12)
            assert np.all(relative([table.major_axis[k], table.minor_axis[k]],
                                   [region.axis_major_length, region.axis_minor_length], 1e-6) <= 1e-9)
            # skimage's orientation is from the row axis towards the column axis; ours from +u
            # (columns) towards +v (rows): the same line when ours = pi/2 - theirs (mod pi)
            spread = table.principal_variances[k]
            if spread[0] - spread[1] > 1e-6 * spread[0]:
                gap = np.angle(np.exp(2j * (table.angle[k] - (np.pi / 2 - region.orientation)))) / 2
                assert abs(gap) <= 1e-9


def test_moments_are_opencvs():
    raw = ("m00", "m10", "m01", "m20", "m11", "m02", "m30", "m21", "m12", "m03")
    for labels in labelled_images():
        table = region_properties(labels)
        for k in range(len(table)):
            theirs = cv2.moments((labels == k + 1).astype(np.uint8), binaryImage=True)
            for key in raw + ("mu20", "mu11", "mu02"):
                assert relative(getattr(table, key)[k], theirs[key], 1e-6) <= 1e-9, key
            # OpenCV takes third-order central moments from raw ones (sums in the 1e12s for a
            # 640 x 480 image), so its own rounding is ~1e-16 of the raw moment; we sum about the
            # centroid (agreeing with skimage to 1e-9 above)
            for key, raw_key in (("mu30", "m30"), ("mu21", "m21"), ("mu12", "m12"), ("mu03", "m03")):
                assert abs(getattr(table, key)[k] - theirs[key]) <= 1e-13 * theirs[raw_key], key


def test_one_region_moments_agree_with_the_table():
    labels = label_regions(synthetic_scene(seed=2).labels > 0)[0]
    table = region_properties(labels)
    for label in (1, 3):
        one = moments(labels, label)
        assert one == table.region(label)
        assert isinstance(one.m00, float) and one.centroid_uv.shape == (2,)
    assert moments(labels == 2) == table.region(2)


def test_principal_angle_conventions():
    # a bar from the top-left going right and down: u and v grow together, so phi = +45 degrees
    bar = np.eye(20, dtype=bool) | np.eye(20, k=1, dtype=bool)
    assert moments(bar).angle == pytest.approx(np.pi / 4)
    assert moments(bar[:, ::-1]).angle == pytest.approx(-np.pi / 4)
    assert moments(np.ones((3, 10), bool)).angle == 0.0  # long along u
    assert moments(np.ones((10, 3), bool)).angle == pytest.approx(np.pi / 2)  # long along v
    assert moments(np.ones((5, 5), bool)).angle == 0.0  # no axis
    blocks = np.array([[60.0, 50.0, 30.0, 10.0, angle] for angle in np.linspace(-1.4, 1.4, 9)])
    for block in blocks:
        m = moments(render_blocks((120, 160), block[None]))
        assert m.centroid_uv == pytest.approx(block[:2], abs=0.05)
        assert np.angle(np.exp(2j * (m.angle - block[4]))) / 2 == pytest.approx(0.0, abs=0.01)


def test_bounding_boxes_are_scikit_images():
    labels = next(labelled_images())
    assert bounding_boxes(labels).tolist() == [list(r.bbox) for r in skimage_measure.regionprops(labels)]


def test_empty_regions():
    with pytest.raises(ValueError, match="no pixel"):
        moments(np.zeros((3, 3), int), 2)
    table = region_properties(np.array([[0, 2]]))
    assert table.area.tolist() == [0, 1] and np.isnan(table.centroid_uv[0]).all()
    assert region_properties(np.zeros((4, 4), int)).area.shape == (0,)
    with pytest.raises(ValueError, match=">= 0"):
        region_properties(np.array([[-1, 2]]))


# -- 8.3 shrink and swell -------------------------------------------------------------------------
FOOTPRINTS = {4: np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], bool), 8: np.ones((3, 3), bool)}


@pytest.mark.parametrize("connectivity", [4, 8])
@pytest.mark.parametrize("iterations", [0, 1, 2, 3])
def test_shrink_and_swell_are_scikit_images_and_opencvs(connectivity, iterations):
    footprint = FOOTPRINTS[connectivity]
    for image in random_binaries(8, count=20):
        ours_shrink = shrink(image, iterations, connectivity)
        ours_swell = swell(image, iterations, connectivity)
        eroded, dilated = image.copy(), image.copy()
        for _ in range(iterations):  # pixels outside are background: a constant border of 0
            eroded = skimage_morphology.erosion(eroded, footprint, mode="constant", cval=0)
            dilated = skimage_morphology.dilation(dilated, footprint, mode="constant", cval=0)
        assert np.array_equal(ours_shrink, eroded) and np.array_equal(ours_swell, dilated)
        kernel = footprint.astype(np.uint8)
        border = dict(iterations=iterations, borderType=cv2.BORDER_CONSTANT, borderValue=0)
        if iterations:
            assert np.array_equal(ours_shrink, cv2.erode(image.astype(np.uint8), kernel, **border) > 0)
            assert np.array_equal(ours_swell, cv2.dilate(image.astype(np.uint8), kernel, **border) > 0)


@pytest.mark.parametrize("connectivity", [4, 8])
def test_open_and_close(connectivity):
    footprint = FOOTPRINTS[connectivity]
    for image in random_binaries(9, count=20):
        opened = open_(image, 2, connectivity)
        assert np.array_equal(opened, swell(shrink(image, 2, connectivity), 2, connectivity))
        assert not (opened & ~image).any()  # opening only removes
        closed = close_(image, 2, connectivity)
        assert not (image & ~closed).any()  # closing only adds, at the border too
        padded = np.pad(image, 2)
        for _ in range(2):
            padded = skimage_morphology.dilation(padded, footprint, mode="constant", cval=0)
        for _ in range(2):
            padded = skimage_morphology.erosion(padded, footprint, mode="constant", cval=0)
        assert np.array_equal(closed, padded[2:-2, 2:-2])


def test_shrink_eats_in_from_the_border_and_swell_grows_nothing_in():
    full = np.ones((5, 6), bool)
    assert shrink(full).sum() == 3 * 4 and shrink(full, 2, 4).sum() == 1 * 2
    assert swell(np.zeros((5, 6), bool)).sum() == 0
    speck = np.zeros((7, 7), bool)
    speck[3, 3] = True
    assert swell(speck, 1, 4).sum() == 5 and swell(speck, 1, 8).sum() == 9
    assert swell(speck, 2, 4).sum() == 13 and swell(speck, 2, 8).sum() == 25
    with pytest.raises(ValueError, match="iterations"):
        shrink(full, -1)


# -- 8.4 perspective ------------------------------------------------------------------------------
def workcell_camera():
    from rhino_gym.workcells import load_workcell
    return load_workcell().camera


def opengl_matrices(eye, target, up, fov_deg, aspect, near, far):
    """gluLookAt and gluPerspective in float64 (the formulas PyBullet implements in float32)."""
    eye, target, up = (np.asarray(a, float) for a in (eye, target, up))
    f = (target - eye) / np.linalg.norm(target - eye)
    s = np.cross(f, up)
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    view = np.eye(4)
    view[0, :3], view[1, :3], view[2, :3] = s, u, -f
    view[:3, 3] = -view[:3, :3] @ eye
    g = 1.0 / np.tan(np.radians(fov_deg) / 2)
    projection = np.array([[g / aspect, 0, 0, 0], [0, g, 0, 0],
                           [0, 0, (far + near) / (near - far), 2 * far * near / (near - far)],
                           [0, 0, -1, 0]])
    return view, projection


def opengl_pixels(view, projection, points, width, height):
    """Window pixels with the centre of the top-left pixel at (0, 0) and image row 0 at the top."""
    clip = np.hstack([points, np.ones((len(points), 1))]) @ (projection @ view).T
    ndc = clip[:, :3] / clip[:, 3:]
    return np.stack([(ndc[:, 0] + 1) / 2 * width - 0.5, (1 - ndc[:, 1]) / 2 * height - 0.5], axis=1)


def points_on_the_table(n, seed=0):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-5, 65, n), rng.uniform(-35, 35, n), rng.uniform(0, 20, n)])


def test_look_at_is_pybullets_view_and_projection():
    pybullet = pytest.importorskip("pybullet")
    spec = workcell_camera()
    points = points_on_the_table(500)
    for width, height in ((spec.width, spec.height), (640, 480), (161, 99)):
        ours = PinholeCamera.look_at(spec.position, spec.target, spec.up, spec.fov, width, height,
                                     principal="opengl")
        view, projection = opengl_matrices(spec.position, spec.target, spec.up, spec.fov,
                                           width / height, spec.near, spec.far)
        assert np.abs(ours.project(points) - opengl_pixels(view, projection, points, width, height)).max() < 1e-9
        # PyBullet builds the same matrices (in metres, and in float32)
        pb_view = np.array(pybullet.computeViewMatrix([c * CM for c in spec.position],
                                                      [c * CM for c in spec.target], list(spec.up)))
        pb_projection = np.array(pybullet.computeProjectionMatrixFOV(
            spec.fov, width / height, spec.near * CM, spec.far * CM))
        pb_pixels = opengl_pixels(pb_view.reshape(4, 4).T, pb_projection.reshape(4, 4).T,
                                  points * CM, width, height)
        assert np.abs(ours.project(points) - pb_pixels).max() < 1e-4  # float32 matrices
        tiny = PinholeCamera.look_at(spec.position, spec.target, spec.up, spec.fov, width, height)
        assert np.abs(tiny.project(points) - ours.project(points) - [0.5, -0.5]).max() < 1e-9


def test_look_at_agrees_with_tinyrenderers_pictures():
    """Thin dark squares on a white world, drawn by PyBullet's TinyRenderer: centroids land on
    the projected centres (so the principal point is TinyRenderer's (W/2, H/2 - 1))."""
    pybullet = pytest.importorskip("pybullet")
    spec = workcell_camera()
    camera = PinholeCamera.from_spec(spec)
    view = pybullet.computeViewMatrix([c * CM for c in spec.position], [c * CM for c in spec.target],
                                      list(spec.up))
    projection = pybullet.computeProjectionMatrixFOV(spec.fov, spec.width / spec.height,
                                                     spec.near * CM, spec.far * CM)
    client = pybullet.connect(pybullet.DIRECT)
    rng = np.random.default_rng(0)
    misses = []
    try:
        for _ in range(8):
            centre = np.array([rng.uniform(5, 55), rng.uniform(-30, 30), 0.05])
            half = [rng.uniform(3, 6), rng.uniform(3, 6), 0.05]
            pybullet.resetSimulation(physicsClientId=client)
            shape = pybullet.createVisualShape(pybullet.GEOM_BOX, halfExtents=[h * CM for h in half],
                                               rgbaColor=[0.1, 0.1, 0.1, 1], physicsClientId=client)
            pybullet.createMultiBody(0, -1, shape, (centre * CM).tolist(),
                                     pybullet.getQuaternionFromEuler([0, 0, rng.uniform(-1, 1)]),
                                     physicsClientId=client)
            rgba = pybullet.getCameraImage(spec.width, spec.height, view, projection,
                                           renderer=pybullet.ER_TINY_RENDERER,
                                           physicsClientId=client)[2]
            grey = np.asarray(rgba, np.uint8).reshape(spec.height, spec.width, 4)[..., :3].mean(axis=-1)
            misses.append(moments(grey < 128).centroid_uv - camera.project(centre + [0, 0, 0.05]))
    finally:
        pybullet.disconnect(client)
    misses = np.array(misses)
    assert np.abs(misses).max() < 0.3 and np.abs(misses.mean(axis=0)).max() < 0.1


def random_cameras(seed, count=20):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        position = rng.uniform([-50, -50, 60], [100, 50, 150])
        target = rng.uniform([0, -30, 0], [60, 30, 10])
        up = rng.normal(size=3)
        yield PinholeCamera(position, look_at_rotation(position, target, up), rng.uniform(100, 900),
                            rng.uniform(100, 900), rng.uniform(50, 400), rng.uniform(50, 300),
                            skew=rng.uniform(-5, 5))


def test_pixels_to_rays_and_planes_round_trip():
    rng = np.random.default_rng(10)
    for camera in random_cameras(10):
        uv = rng.uniform(0, 400, (50, 2))
        for z in (0.0, 2.5, 10.0):
            points = camera.pixel_to_point(uv, z)
            assert np.allclose(points[:, 2], z, atol=1e-12)
            assert np.abs(camera.project(points) - uv).max() < 1e-9
            assert np.abs(camera.pixel_to_plane(uv, z) - points[:, :2]).max() < 1e-12
        world = np.column_stack([rng.uniform(-10, 70, 50), rng.uniform(-40, 40, 50), rng.uniform(0, 20, 50)])
        seen = camera.project(world)
        assert np.abs(camera.pixel_to_plane(seen, world[:, 2]) - world[:, :2]).max() < 1e-9
        origin, direction = camera.pixel_to_ray(seen)
        assert np.allclose(np.linalg.norm(direction, axis=1), 1.0)
        along = np.sum((world - origin) * direction, axis=1)
        assert np.abs(origin + along[:, None] * direction - world).max() < 1e-9
        assert np.abs(camera.point_at_depth(seen, camera.depth(world)) - world).max() < 1e-9
        h = camera.plane_homography(2.5)
        back = np.column_stack([seen, np.ones(50)]) @ h.T
        on_plane = camera.pixel_to_plane(seen, 2.5)
        assert np.abs(back[:, :2] / back[:, 2:] - on_plane).max() < 1e-9
        projected = camera.projection_matrix @ np.column_stack([world, np.ones(50)]).T
        assert np.abs((projected[:2] / projected[2]).T - seen).max() < 1e-9


def test_points_behind_and_rays_along_the_plane_are_nan():
    camera = PinholeCamera.look_at([0, 0, 100], [0, 0, 0], [1, 0, 0], 40, 160, 120)
    assert np.isnan(camera.project(np.array([[0.0, 0.0, 150.0], [0, 0, 100]]))).all()
    assert np.isnan(camera.pixel_to_plane(np.array([80.0, 60.0]), z=120.0)).all()  # behind
    side = PinholeCamera.look_at([0, 0, 10], [100, 0, 10], [0, 0, 1], 40, 160, 120, principal="opengl")
    assert np.isnan(side.pixel_to_plane(np.array([79.5, 59.5]), z=0.0)).all()  # parallel


def test_the_workcell_camera():
    spec = workcell_camera()
    camera = PinholeCamera.from_spec(spec)
    assert (camera.width, camera.height) == (spec.width, spec.height)
    centre = camera.project(np.array(spec.target))
    assert centre == pytest.approx([spec.width / 2, spec.height / 2 - 1])
    # world +x is up the image and world +y to its left, looking down
    step = camera.project(np.array(spec.target) + np.array([[1.0, 0, 0], [0, 1.0, 0]])) - centre
    assert step[0, 1] < 0 and abs(step[0, 0]) < 1e-12 and step[1, 0] < 0 and abs(step[1, 1]) < 1e-12
    assert camera.plane_angle(centre, -np.pi / 2) == pytest.approx(0.0)  # up the image = +x
    assert camera.plane_angle(centre, np.pi) == pytest.approx(np.pi / 2)  # left = +y
    assert camera.cm_per_pixel() == pytest.approx((spec.position[2] - spec.target[2]) / camera.fy)
    lens = PinholeCamera.from_focal_length(spec.position, camera.rotation, 9.0, 0.055, 160, 120)
    assert lens.fx == pytest.approx(9.0 / 0.055) and (lens.cu, lens.cv) == (79.5, 59.5)


def test_bad_cameras_are_refused():
    with pytest.raises(ValueError, match="rotation"):
        PinholeCamera([0, 0, 0], np.diag([1.0, 1.0, -1.0]), 100, 100, 0, 0)
    with pytest.raises(ValueError, match="focal"):
        PinholeCamera([0, 0, 0], np.eye(3), -1, 100, 0, 0)
    with pytest.raises(ValueError, match="parallel"):
        PinholeCamera.look_at([0, 0, 10], [0, 0, 0], [0, 0, 1], 40, 160, 120)
    with pytest.raises(ValueError, match="principal"):
        PinholeCamera.look_at([0, 0, 10], [0, 0, 0], [1, 0, 0], 40, 160, 120, principal="middle")


# -- 8.5 ranging ----------------------------------------------------------------------------------
def square_top(centre_xy, side, height, yaw):
    c, s = np.cos(yaw), np.sin(yaw)
    corners = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]]) * side / 2 @ np.array([[c, s], [-s, c]])
    return np.column_stack([corners + centre_xy, np.full(4, height)])


def polygon_area(uv):
    u, v = uv[:, 0], uv[:, 1]
    return 0.5 * abs(np.dot(u, np.roll(v, 1)) - np.dot(v, np.roll(u, 1)))


def test_height_of_a_block_top_from_its_size():
    camera = PinholeCamera.from_spec(workcell_camera())
    for centre, side, height, yaw in (((30, 0), 2.5, 2.5, 0.0), ((35, -12), 2.5, 2.5, 0.35),
                                      ((28, 14), 2.5, 5.0, -0.5), ((10, 20), 6.0, 12.0, 1.0)):
        corners = camera.project(square_top(np.array(centre, float), side, height, yaw))
        uv = corners.mean(axis=0)  # a face parallel to the image plane: its centre maps to the mean
        edge = np.linalg.norm(corners[1] - corners[0])
        assert height_from_size(camera, uv, polygon_area(corners), side ** 2) == pytest.approx(height, abs=1e-9)
        assert height_from_size(camera, uv, edge, side, kind="length") == pytest.approx(height, abs=1e-9)
        where = locate_from_size(camera, uv, polygon_area(corners), side ** 2, kind="area")
        assert where == pytest.approx([*centre, height], abs=1e-9)
    with pytest.raises(ValueError, match="kind"):
        range_from_size(10.0, 1.0, 100.0, kind="volume")


def test_height_from_the_pixels_of_a_rendered_top():
    # a 640 x 480 camera over the table, the block's top drawn pixel by pixel: a few mm
    spec = workcell_camera()
    camera = PinholeCamera.look_at(spec.position, spec.target, spec.up, spec.fov, 640, 480)
    for height in (2.5, 5.0, 10.0):
        corners = camera.project(square_top(np.array([30.0, 0.0]), 5.0, height, 0.3))
        side = np.linalg.norm(corners[1] - corners[0])
        block = np.array([[*corners.mean(axis=0), side, side, np.arctan2(*(corners[1] - corners[0])[::-1])]])
        m = moments(render_blocks((480, 640), block))
        assert height_from_size(camera, m.centroid_uv, m.area, 25.0) == pytest.approx(height, abs=0.3)


def test_stereo_and_triangulation():
    rng = np.random.default_rng(12)
    left = PinholeCamera([20.0, 0, 100], look_at_rotation([20, 0, 100], [20, 0, 0], [1, 0, 0]),
                         500, 500, 320, 240)
    right = PinholeCamera(left.position + 10.0 * left.rotation[0], left.rotation, 500, 500, 320, 240)
    world = np.column_stack([rng.uniform(0, 40, 30), rng.uniform(-20, 20, 30), rng.uniform(0, 15, 30)])
    disparity = left.project(world)[:, 0] - right.project(world)[:, 0]
    assert stereo_depth(disparity, 500, 10.0) == pytest.approx(left.depth(world), rel=1e-12)
    assert np.isinf(stereo_depth(np.array([0.0]), 500, 10.0)).all()
    for camera_b in random_cameras(13, 5):
        found = triangulate(left, left.project(world), camera_b, camera_b.project(world))
        assert np.abs(found.points - world).max() < 1e-8 and found.gap.max() < 1e-8
    noisy = triangulate(left, left.project(world) + rng.normal(0, 0.3, (30, 2)),
                        right, right.project(world) + rng.normal(0, 0.3, (30, 2)))
    assert noisy.gap.max() > 0 and np.abs(noisy.points - world).max() < 6.0  # depth ~ Z^2/(f b) per px
    assert np.isnan(triangulate(left, np.array([320.0, 240]), left, np.array([320.0, 240])).points).all()


# -- 8.6 calibration ------------------------------------------------------------------------------
def calibration_grid(z_levels=(0.0, 10.0)):
    """A 12 x 9 grid of marks on the table (and on a 10 cm plate for the DLT), in the camera's view."""
    gx, gy = np.meshgrid(np.linspace(-6, 66, 12), np.linspace(-36, 36, 9))
    grid = np.column_stack([gx.ravel(), gy.ravel()])
    return np.vstack([np.column_stack([grid, np.full(len(grid), z)]) for z in z_levels])


def table_checkpoints(camera):
    """Table points over the whole visible table top, with their exact pixels."""
    tx, ty = np.meshgrid(np.linspace(-10, 70, 41), np.linspace(-45, 45, 46))
    table = np.column_stack([tx.ravel(), ty.ravel()])
    uv = camera.project(np.column_stack([table, np.zeros(len(table))]))
    keep = camera.in_image(uv)
    return table[keep], uv[keep]


def same_camera(a, b, tol):
    assert [a.fx, a.fy, a.cu, a.cv, a.skew] == pytest.approx([b.fx, b.fy, b.cu, b.cv, b.skew], abs=tol * b.fx)
    assert np.abs(a.rotation - b.rotation).max() < tol
    assert np.abs(a.position - b.position).max() < tol * np.linalg.norm(b.position)


def test_dlt_recovers_a_camera_from_exact_points():
    rng = np.random.default_rng(14)
    for camera in random_cameras(14, 10):
        world = np.column_stack([rng.uniform(-10, 70, 30), rng.uniform(-40, 40, 30), rng.uniform(0, 20, 30)])
        found = calibrate(world, camera.project(world))
        same_camera(found, camera, 1e-6)
        assert reprojection_errors(found, world, camera.project(world)).max() < 1e-6
        # six points are enough when in general position
        same_camera(calibrate(world[:6], camera.project(world[:6])), camera, 1e-6)
        # any scale of P, negative too, is the same camera
        same_camera(decompose_projection(-3.0 * camera.projection_matrix), camera, 1e-9)


def test_dlt_with_pixel_noise_of_a_third_of_a_pixel():
    """Stated tolerances for the workcell camera (160 x 120, 0.67 cm per pixel on the table),
    0.3 px noise on 216 marks; each is above the worst of 1,000 noise draws."""
    true = PinholeCamera.from_spec(workcell_camera())
    world = calibration_grid()
    table, uv = table_checkpoints(true)
    rng = np.random.default_rng(15)
    for _ in range(5):
        seen = true.project(world) + rng.normal(0, 0.3, (len(world), 2))
        found = calibrate(world, seen, true.width, true.height)
        error = np.linalg.norm(found.pixel_to_plane(uv) - table, axis=1)
        assert np.sqrt(np.mean(error ** 2)) <= 0.1 and error.max() <= 0.3  # cm over the table
        assert abs(found.fx / true.fx - 1) <= 0.05 and abs(found.fy / true.fy - 1) <= 0.05
        assert np.linalg.norm(found.position - true.position) <= 5.0  # cm, mostly along the axis
        turn = np.arccos(np.clip((np.trace(found.rotation @ true.rotation.T) - 1) / 2, -1, 1))
        assert np.degrees(turn) <= 0.6
        assert np.sqrt(np.mean(reprojection_errors(found, world, seen) ** 2)) <= 0.5


def test_table_calibration():
    true = PinholeCamera.from_spec(workcell_camera())
    marks = calibration_grid((0.0,))
    table, uv = table_checkpoints(true)
    exact = calibrate_table(marks[:, :2], true.project(marks))
    assert np.abs(exact(uv) - table).max() < 1e-9
    assert np.abs(exact.inverse()(table) - uv).max() < 1e-9
    four = calibrate_table(marks[[0, 11, 96, 107], :2], true.project(marks[[0, 11, 96, 107]]))
    assert np.abs(four(uv) - table).max() < 1e-9
    rng = np.random.default_rng(16)
    for width, height, rms, worst in ((160, 120, 0.15, 0.5), (640, 480, 0.04, 0.15)):
        camera = PinholeCamera.from_spec(workcell_camera()) if width == 160 else PinholeCamera.look_at(
            true.position, [30, 0, 0], [1, 0, 0], workcell_camera().fov, width, height)
        table, uv = table_checkpoints(camera)
        for _ in range(5):
            seen = camera.project(marks) + rng.normal(0, 0.3, (len(marks), 2))
            error = np.linalg.norm(calibrate_table(marks[:, :2], seen)(uv) - table, axis=1)
            assert np.sqrt(np.mean(error ** 2)) <= rms and error.max() <= worst


def test_dlt_at_640_by_480_is_within_a_millimetre():
    spec = workcell_camera()
    true = PinholeCamera.look_at(spec.position, spec.target, spec.up, spec.fov, 640, 480)
    world = calibration_grid()
    table, uv = table_checkpoints(true)
    rng = np.random.default_rng(17)
    for _ in range(5):
        found = calibrate(world, true.project(world) + rng.normal(0, 0.3, (len(world), 2)))
        assert np.linalg.norm(found.pixel_to_plane(uv) - table, axis=1).max() <= 0.1


def test_degenerate_calibrations_are_refused():
    camera = PinholeCamera.from_spec(workcell_camera())
    world = calibration_grid()
    pixels = camera.project(world)
    with pytest.raises(ValueError, match="at least 6"):
        calibrate(world[:5], pixels[:5])
    with pytest.raises(ValueError, match="coplanar"):
        calibrate(world[:108], pixels[:108])  # all on the table
    with pytest.raises(ValueError, match="180 world points but 216"):
        calibrate(world[:180], pixels)
    with pytest.raises(ValueError, match="NaN"):
        calibrate(np.where(np.arange(3) == 0, np.nan, world), pixels)
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        calibrate(world[:, :2], pixels)
    with pytest.raises(ValueError, match="at least 4"):
        calibrate_table(world[:3, :2], pixels[:3])
    line = np.column_stack([np.linspace(0, 50, 10), np.zeros(10)])
    with pytest.raises(ValueError, match="collinear"):
        calibrate_table(line, camera.project(np.column_stack([line, np.zeros(10)])))
    square = np.array([[0.0, 0], [10, 0], [20, 0], [0, 10]])  # three of four on a line
    with pytest.raises(ValueError, match="degenerate"):
        fit_homography(square, square * 2)


# -- the library's boundaries ---------------------------------------------------------------------
def test_the_library_uses_numpy_only():
    allowed = {"numpy", "math", "dataclasses", "typing", "__future__", "rhino_gym"}
    for path in (REPO / "rhino_gym" / "vision").glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module] if isinstance(node, ast.ImportFrom) and node.level == 0 else [])
            for name in names:
                assert name.split(".")[0] in allowed, f"{path.name} imports {name}"
                if name.startswith("rhino_gym"):
                    assert name.startswith("rhino_gym.vision"), f"{path.name} imports {name}"


def test_benchmark_short_run_writes_its_figures(tmp_path):
    bench = module_of(REPO / "benchmarks" / "vision.py", "vision_bench")
    result = bench.run(sizes=((120, 160),), repeats=2, out=tmp_path / "vision.json")
    saved = json.loads((tmp_path / "vision.json").read_text())
    assert saved == result
    row = saved["images"]["160x120"]
    for task in ("threshold", "label4", "label8", "rle", "properties", "shrink", "swell"):
        assert row[task]["ours_ms"] > 0 and row[task]["agrees"] is True


def test_the_doc_figures_are_drawn_from_the_sims_own_picture(tmp_path):
    bench = module_of(REPO / "benchmarks" / "vision.py", "vision_bench")
    grey, camera, cell = bench.overhead_picture()
    assert cell.name == "vision" and grey.shape == (camera.height, camera.width)
    # every block of the vision workcell is a dark region of its own, where the camera puts it
    labels, _ = label_regions(threshold(grey, histogram_threshold(grey), dark_objects=True), 8)
    table = region_properties(labels)
    found = set()
    for block in cell.blocks:
        u, v = np.round(camera.project(np.array([*block.position, block.size[2]]))).astype(int)
        k = labels[v, u]
        assert k > 0, block.name
        found.add(k)
        centre = camera.pixel_to_plane(table.centroid_uv[k - 1], z=block.size[2])
        assert np.linalg.norm(centre - block.position) < 0.34  # a pixel on the table
    assert len(found) == len(cell.blocks)
    paths = bench.make_figures(tmp_path)
    assert [p.name for p in paths] == ["vision_pipeline.png", "vision_shrink_swell.png"]
    assert all(p.read_bytes().startswith(b"\x89PNG") for p in paths)
