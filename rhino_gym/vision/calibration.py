"""Camera calibration (section 8.6): the camera from points whose world and pixel positions are known.

Two ways, both linear least squares solved by the SVD:

  * `calibrate` (the direct linear transform): the 3 x 4 projection matrix P
    (11 parameters: it is known up to scale) from at least 6 world points that
    are not all on one plane, then split into intrinsics K (upper triangular,
    positive diagonal) and the rotation R by an RQ decomposition of P's left 3 x 3
    block, and the camera centre c from P [c; 1] = 0.
  * `calibrate_table`: for the table alone (every point at z = 0), the 3 x 3
    homography between pixels and table (x, y) (8 parameters) from at least 4
    points, no 3 of them on a line. It maps pixels straight to the table and
    needs nothing else about the camera.

Points and pixels are first shifted to their centroid and scaled to unit-ish
spread (Hartley's normalisation), which keeps the SVD well conditioned.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rhino_gym.vision.perspective import PinholeCamera

_RANK_TOLERANCE = 1e-9


def _points(points: np.ndarray, dim: int, name: str) -> np.ndarray:
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != dim:
        raise ValueError(f"{name} must have shape (N, {dim}), got {points.shape}")
    if not np.all(np.isfinite(points)):
        raise ValueError(f"{name} contain NaN or infinite values")
    return points


def _normaliser(points: np.ndarray) -> np.ndarray:
    """The similarity T (homogeneous) moving points to centroid 0 and mean distance sqrt(dim)."""
    dim = points.shape[1]
    centre = points.mean(axis=0)
    spread = np.linalg.norm(points - centre, axis=1).mean()
    scale = np.sqrt(dim) / spread if spread > 0 else 1.0
    t = np.eye(dim + 1)
    t[:dim, :dim] *= scale
    t[:dim, dim] = -scale * centre
    return t


def _homogeneous(points: np.ndarray) -> np.ndarray:
    return np.hstack([points, np.ones((len(points), 1))])


def _flatness(points: np.ndarray) -> np.ndarray:
    """Singular values of the centred points over the largest (how far from a plane or a line)."""
    s = np.linalg.svd(points - points.mean(axis=0), compute_uv=False)
    return s / s[0] if s[0] > 0 else s


def _dlt_system(x: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """The DLT's 2N x 3k equations for a map m (3 x k) with uv ~ m x, x homogeneous (N, k):
    rows u (m3 . x) - m1 . x = 0 and v (m3 . x) - m2 . x = 0. The projection matrix (k = 4)
    and the homography (k = 3) are the same system."""
    n, k = x.shape
    a = np.zeros((2 * n, 3 * k))
    a[0::2, 0:k] = x
    a[0::2, 2 * k:] = -uv[:, :1] * x
    a[1::2, k:2 * k] = x
    a[1::2, 2 * k:] = -uv[:, 1:2] * x
    return a


def _null_vector(a: np.ndarray, what: str) -> np.ndarray:
    """The unit vector x minimising |a x|, refusing when it is not unique."""
    _, s, vt = np.linalg.svd(a)
    s = np.concatenate([s, np.zeros(a.shape[1] - len(s))])  # fewer equations than unknowns
    if s[-2] <= _RANK_TOLERANCE * s[0]:
        raise ValueError(f"degenerate points: the {what} is not determined by them")
    return vt[-1]


def _rq(m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """m = K R with K upper triangular (positive diagonal) and R orthonormal, via numpy's QR."""
    flip = np.eye(3)[::-1]
    q, u = np.linalg.qr((flip @ m).T)
    k = flip @ u.T @ flip
    r = flip @ q.T
    signs = np.diag(np.sign(np.diag(k)))
    return k @ signs, signs @ r


def projection_dlt(world: np.ndarray, pixels: np.ndarray) -> np.ndarray:
    """P, 3 x 4 (scaled to |P| = 1, det of its left block > 0), from N >= 6 non-coplanar points.

    Each point gives two equations linear in P's 12 entries:
    P1 X - u P3 X = 0 and P2 X - v P3 X = 0.
    """
    world = _points(world, 3, "world points")
    pixels = _points(pixels, 2, "pixels")
    if len(world) != len(pixels):
        raise ValueError(f"{len(world)} world points but {len(pixels)} pixels")
    if len(world) < 6:
        raise ValueError(f"the DLT needs at least 6 points (11 unknowns), got {len(world)}")
    if _flatness(world)[2] <= _RANK_TOLERANCE:
        raise ValueError("the world points are coplanar: the DLT needs points off one plane "
                         "(for the table plane alone use calibrate_table)")
    tw, tp = _normaliser(world), _normaliser(pixels)
    x = _homogeneous(world) @ tw.T
    uv = _homogeneous(pixels) @ tp.T
    p = _null_vector(_dlt_system(x, uv), "projection matrix").reshape(3, 4)
    p = np.linalg.inv(tp) @ p @ tw
    p /= np.linalg.norm(p)
    return -p if np.linalg.det(p[:, :3]) < 0 else p


def decompose_projection(p: np.ndarray, width: int | None = None,
                         height: int | None = None) -> PinholeCamera:
    """The camera (intrinsics, rotation, centre) whose projection matrix is P, up to scale."""
    p = np.asarray(p, dtype=np.float64)
    if np.linalg.det(p[:, :3]) < 0:
        p = -p  # the scale that puts points in front of the camera
    if abs(np.linalg.det(p[:, :3])) < 1e-300:
        raise ValueError("P's left 3 x 3 block is singular: not a finite camera")
    k, r = _rq(p[:, :3])
    centre = -np.linalg.solve(p[:, :3], p[:, 3])
    k = k / k[2, 2]
    return PinholeCamera(centre, r, k[0, 0], k[1, 1], k[0, 2], k[1, 2], width, height, skew=k[0, 1])


def calibrate(world: np.ndarray, pixels: np.ndarray, width: int | None = None,
              height: int | None = None) -> PinholeCamera:
    """The camera seeing world points (N, 3) at pixels (N, 2): DLT, then RQ decomposition.

    Needs N >= 6 points not all on one plane (a ValueError says which it lacks).
    The skew comes out as fitted (about 0 for a real camera).
    """
    return decompose_projection(projection_dlt(world, pixels), width, height)


def reprojection_errors(camera: PinholeCamera, world: np.ndarray, pixels: np.ndarray) -> np.ndarray:
    """Distance in pixels between where `camera` puts each world point and where it was seen."""
    return np.linalg.norm(camera.project(world) - np.asarray(pixels, dtype=np.float64), axis=-1)


@dataclass(frozen=True, eq=False)
class Homography:
    """A plane-to-plane projective map: [x w, y w, w] = matrix [u, v, 1]."""

    matrix: np.ndarray

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """Map points (..., 2); NaN where they go to infinity."""
        points = np.asarray(points, dtype=np.float64)
        h = np.concatenate([points, np.ones(points.shape[:-1] + (1,))], axis=-1) @ self.matrix.T
        with np.errstate(divide="ignore", invalid="ignore"):
            out = h[..., :2] / h[..., 2:]
        out[~np.isfinite(out).all(axis=-1)] = np.nan
        return out

    def inverse(self) -> "Homography":
        """The map the other way (table -> pixels for a pixel -> table homography)."""
        m = np.linalg.inv(self.matrix)
        return Homography(m / np.linalg.norm(m))


def fit_homography(source: np.ndarray, target: np.ndarray) -> Homography:
    """The homography taking source points (N, 2) to target points (N, 2), N >= 4, by DLT."""
    source = _points(source, 2, "source points")
    target = _points(target, 2, "target points")
    if len(source) != len(target):
        raise ValueError(f"{len(source)} source points but {len(target)} target points")
    if len(source) < 4:
        raise ValueError(f"a homography needs at least 4 points (8 unknowns), got {len(source)}")
    for points, name in ((source, "source"), (target, "target")):
        if _flatness(points)[1] <= _RANK_TOLERANCE:
            raise ValueError(f"the {name} points are collinear: a homography needs points spread over the plane")
    ts, tt = _normaliser(source), _normaliser(target)
    x = _homogeneous(source) @ ts.T
    y = _homogeneous(target) @ tt.T
    h = _null_vector(_dlt_system(x, y), "homography").reshape(3, 3)
    h = np.linalg.inv(tt) @ h @ ts
    return Homography(h / np.linalg.norm(h))


def calibrate_table(world_xy: np.ndarray, pixels: np.ndarray) -> Homography:
    """The pixel -> table (x, y) map from points on the table (z = 0) and where they were seen.

    Call the result on pixels (..., 2) to get table cm; `.inverse()` goes the other way.
    """
    return fit_homography(pixels, world_xy)
