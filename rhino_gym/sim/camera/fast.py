"""A fast overhead camera for this workcell: convex solids projected with the camera model.

PyBullet's TinyRenderer draws the overhead picture in a few milliseconds; a learning loop
that looks at every step wants it far quicker. Everything in these workcells is boxes and
cylinders: the table, the blocks, the arm's links, the part feeder's chute, the threading
frames, the rod. So this renderer draws every body in the world from its visual shapes
(`p.getVisualShapeData`: each shape's type, size, local frame and colour; a body of many
shapes is many solids), with a box as its six faces and a cylinder as the very polyhedron
TinyRenderer makes of it (below). Each frame it reads the poses (one batched getLinkStates
call for a body's moving links, one call for a moving base), carries precomputed vertex sets
into the camera frame, keeps the faces turned towards the camera, projects them with the one
pinhole model (`rhino_gym.vision.PinholeCamera.from_spec`, from which TinyRenderer's matrices
are built too) and fills them row span by row span, all in numpy, with a per-pixel depth
test. A box face is one flat grey, shaded as TinyRenderer shades it (ambient plus diffuse
from the workcell's lamp, no specular); a cylinder's triangles are shaded per pixel from
normals interpolated across them, as TinyRenderer does. The two images agree pixel for pixel
but for the odd pixel on an edge.

Which bodies, and when: each frame costs one look at the world's bodies (their ids and their
visual-shape records, about 20 us); when that changes (a task added or removed a body, the
world was rebuilt into another workcell, a colour was changed) the solids are read again.
The ids alone would not do: PyBullet hands a removed body's id to the next body made.

Static and moving: a body's base is static when its mass is 0 (PyBullet never moves a
mass-0 base: the table, the arm's fixed base, the chute, the threading frames); it is drawn
once, with its depths, into a background the frame starts from, and the background is drawn
again if any static base is ever put somewhere else (their poses are read each frame) or the
camera handed in is another. Everything else (a base with mass, every link of a
body with joints) is drawn every frame. TinyRenderer stays the reference; tests/test_camera.py
compares the two on random layouts and on the Thread-v0 and Pick-v0 scenes.

Other visual shapes (sphere, capsule, mesh, plane) are refused: `image()` raises a ValueError
naming the body, the link, the shape and its type, rather than draw a picture without them.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from functools import lru_cache
import numpy as np
import pybullet as p

from rhino_gym.sim.camera.grey import quantise, to_grey
from rhino_gym.vision import PinholeCamera
from rhino_gym.workcells import Camera

CM = 0.01
CYLINDER_SIDES = 32  # TinyRenderer's ring of a cylinder, before its hull is taken
HULL_MARGIN = 0.1  # cm: the collision margin (1 mm) TinyRenderer's cylinder hull is pushed out by
BACKGROUND = 255  # TinyRenderer clears to white
RIGID_BODY = 1  # getDynamicsInfo's body type of a maximal-coordinates body (2 is a multibody)
SHAPE_NAMES = {p.GEOM_SPHERE: "sphere", p.GEOM_BOX: "box", p.GEOM_CYLINDER: "cylinder",
               p.GEOM_MESH: "mesh", p.GEOM_PLANE: "plane", p.GEOM_CAPSULE: "capsule"}

def _hull_directions() -> np.ndarray:
    """The 42 directions a convex hull of a cylinder is sampled in (as Bullet's shape hull
    does): the 12 corners of an icosahedron with a corner at each pole of z (its rings at
    z = -+1/sqrt 5, the lower turned -36 degrees, the upper -72) and the middles of its 30
    edges, all of unit length. Built here from that description."""
    ring, height = 2 / np.sqrt(5), 1 / np.sqrt(5)
    corners = [(0.0, 0.0, -1.0)]
    for first, z in ((-36.0, -height), (-72.0, height)):
        corners += [(ring * np.cos(np.radians(first + 72 * k)), ring * np.sin(np.radians(first + 72 * k)), z)
                    for k in range(5)]
    corners.append((0.0, 0.0, 1.0))
    corners = np.array(corners)
    gaps = np.linalg.norm(corners[:, None] - corners[None], axis=-1)
    edge = gaps[gaps > 1e-9].min()
    middles = [corners[i] + corners[j] for i in range(12) for j in range(i + 1, 12)
               if abs(gaps[i, j] - edge) < 1e-9]
    directions = np.vstack([corners, middles])
    return directions / np.linalg.norm(directions, axis=1, keepdims=True)


_HULL_DIRECTIONS = _hull_directions()


@dataclass
class _Solids:
    """Convex solids as flat arrays: P parts of up to V vertices, F faces of up to K corners."""

    vertices: np.ndarray  # P x V x 3, cm, in the frame the part's pose is read in
    faces: np.ndarray  # F x K indices into the P*V vertices (a short face repeats its last)
    face_part: np.ndarray  # F
    normals: np.ndarray  # F x 3, outward, part frame
    colours: np.ndarray  # P x 3 colour bytes, as TinyRenderer holds them
    sources: list[tuple[int, int]]  # (body, link) of each part, link -1 for a base
    smooth: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # F: row of
    # corner_normals for a triangle shaded per pixel (a cylinder's), -1 for a flat face
    corner_normals: np.ndarray = field(default_factory=lambda: np.zeros((0, 3, 3)))  # S x 3
    # corners x 3, part frame: TinyRenderer's vertex normals, interpolated across the triangle

    @property
    def count(self) -> int:
        return len(self.sources)


def _box(size: np.ndarray) -> tuple[np.ndarray, list[list[int]], np.ndarray, None]:
    h = np.asarray(size, float) / 2
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
    faces = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]
    normals = np.array([[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0], [0, 0, -1], [0, 0, 1]], float)
    return corners, faces, normals, None


def _convex_hull(points: np.ndarray) -> np.ndarray:
    """Outward triangles (T x 3 indices) of the convex hull of a few points, by brute force:
    every triple whose plane has all the points on one side is on the hull; a hull face with
    more than three points on its plane is fanned from its corners in order, once."""
    n = len(points)
    i, j, k = np.array(list(itertools.combinations(range(n), 3))).T
    normal = np.cross(points[j] - points[i], points[k] - points[i])
    length = np.linalg.norm(normal, axis=1)
    scale = float(np.ptp(points, axis=0).max())
    keep = length > 1e-12 * scale * scale
    i, j, k, normal = i[keep], j[keep], k[keep], normal[keep] / length[keep, None]
    side = points @ normal.T - np.einsum("tj,tj->t", normal, points[i])  # n x triples
    eps = 1e-9 * scale
    outward = (side <= eps).all(axis=0)
    inward = (side >= -eps).all(axis=0)
    centre = points.mean(axis=0)
    triangles, planes = [], set()
    for t in np.flatnonzero(outward | inward):
        on = np.flatnonzero(np.abs(side[:, t]) <= eps)
        if len(on) > 3:
            if tuple(on) in planes:
                continue
            planes.add(tuple(on))
        n_out = normal[t] if outward[t] else -normal[t]
        # the plane's points in order round their middle, counter-clockwise seen from outside
        middle = points[on].mean(axis=0)
        e1 = points[on[0]] - middle
        e1 = e1 / np.linalg.norm(e1)
        e2 = np.cross(n_out, e1)
        offsets = points[on] - middle
        order = on[np.argsort(np.arctan2(offsets @ e2, offsets @ e1))]
        for a in range(1, len(order) - 1):
            triangles.append([order[0], order[a], order[a + 1]])
    triangles = np.array(triangles, np.int64)
    # orient every triangle outward (away from the points' middle)
    a, b, c = (points[triangles[:, m]] for m in range(3))
    flip = np.einsum("tj,tj->t", np.cross(b - a, c - a), a - centre) < 0
    triangles[flip] = triangles[flip][:, [0, 2, 1]]
    return triangles


@lru_cache(maxsize=64)
def _tiny_cylinder(length: float, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """The polyhedron TinyRenderer draws for a cylinder (cm, along z, centred): PyBullet makes
    a convex hull shape of a 32-sided prism with a 1 mm margin, and Bullet's btShapeHull keeps
    the hull of its support points in 42 directions, each pushed out by the margin along its
    direction: so the rod TinyRenderer shows is about 1 mm fatter all round than its radius,
    with fewer and uneven sides, and a domed cap. Returns (vertices V x 3, outward triangles
    T x 3), cached by size."""
    angles = 2 * np.pi * (np.arange(CYLINDER_SIDES, dtype=np.float32)
                          / np.float32(CYLINDER_SIDES)).astype(float)
    ring = np.stack([radius * np.sin(angles), radius * np.cos(angles)], axis=1)
    prism = np.empty((2 * CYLINDER_SIDES, 3))
    prism[0::2, :2], prism[0::2, 2] = ring, length / 2  # as Bullet lists them: top, bottom, ...
    prism[1::2, :2], prism[1::2, 2] = ring, -length / 2
    directions = _HULL_DIRECTIONS / np.linalg.norm(_HULL_DIRECTIONS, axis=1)[:, None]
    support = prism[np.argmax(directions @ prism.T, axis=1)]  # the first of equals, as Bullet
    points = support + HULL_MARGIN * directions
    points = np.unique(points, axis=0)
    triangles = _convex_hull(points)
    used = np.unique(triangles)
    remap = np.full(len(points), -1)
    remap[used] = np.arange(len(used))
    vertices, triangles = points[used], remap[triangles]
    vertices.flags.writeable = triangles.flags.writeable = False  # shared by the cache
    return vertices, triangles


def _cylinder(length: float, radius: float) -> tuple[np.ndarray, list[list[int]], np.ndarray,
                                                      np.ndarray]:
    corners, triangles = _tiny_cylinder(float(length), float(radius))
    a, b, c = (corners[triangles[:, m]] for m in range(3))
    normals = np.cross(b - a, c - a)
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    # TinyRenderer's vertex normal is the vertex's direction from the shape's centre
    vertex_normals = corners / np.linalg.norm(corners, axis=1)[:, None]
    return corners, triangles.tolist(), normals, vertex_normals[triangles]


def _rotations(quaternions: np.ndarray) -> np.ndarray:
    """Rotation matrices (N x 3 x 3) of quaternions x, y, z, w (N x 4)."""
    x, y, z, w = quaternions.T
    return np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
                     2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                     2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
                    axis=1).reshape(-1, 3, 3)


def _body_name(client: int, body: int) -> str:
    base, name = p.getBodyInfo(body, physicsClientId=client)
    label = name.decode(errors="replace") or base.decode(errors="replace")
    return f"body {body} ({label!r})" if label else f"body {body}"


def _inertial_frame(client: int, body: int) -> np.ndarray:
    """The base's centre-of-mass frame in its own frame (4 x 4, cm), where
    getBasePositionAndOrientation reads its pose. PyBullet reports it for a multibody; for a
    plain rigid body (useMaximalCoordinates, like the feeder's chute and queue) getDynamicsInfo
    leaves those fields unset (stale memory), so there it is taken as createMultiBody's
    default, the identity, which every body of this project's worlds has."""
    info = p.getDynamicsInfo(body, -1, physicsClientId=client)
    frame = np.eye(4)
    if info[10] != RIGID_BODY:
        frame[:3, :3] = _rotations(np.array([info[4]]))[0]
        frame[:3, 3] = np.array(info[3]) / CM
    return frame


def _solids(client: int, shapes: list[tuple[int, tuple]]) -> _Solids:
    """Vertex and face sets of visual shapes, each given as (its index among its body's shapes,
    its getVisualShapeData record)."""
    vertex_sets, face_sets, normal_sets, colours, sources = [], [], [], [], []
    smooth_sets, corner_normal_sets = [], []
    inertials: dict[int, np.ndarray] = {}
    for index, shape in shapes:
        body, link, kind, dims = shape[0], shape[1], shape[2], shape[3]
        if kind == p.GEOM_BOX:
            corners, faces, normals, vertex_normals = _box(np.array(dims) / CM)
        elif kind == p.GEOM_CYLINDER:
            corners, faces, normals, vertex_normals = _cylinder(dims[0] / CM, dims[1] / CM)
        else:
            raise ValueError(
                f"fast camera: {_body_name(client, body)}, link {link}, visual shape {index} is "
                f"a {SHAPE_NAMES.get(kind, 'shape')} (PyBullet geometry type {kind}); the fast "
                "renderer draws only boxes and cylinders (World.overhead_image(renderer='tiny') "
                "draws anything)")
        # A base's pose is read at its centre of mass, a link's at its URDF frame.
        frame = np.eye(4)
        frame[:3, :3] = _rotations(np.array([shape[6]]))[0]
        frame[:3, 3] = np.array(shape[5]) / CM
        if link == -1:
            if body not in inertials:
                inertials[body] = np.linalg.inv(_inertial_frame(client, body))
            frame = inertials[body] @ frame
        vertex_sets.append(corners @ frame[:3, :3].T + frame[:3, 3])
        face_sets.append(faces)
        normal_sets.append(normals @ frame[:3, :3].T)
        if vertex_normals is None:
            smooth_sets.append(np.full(len(faces), False))
        else:
            smooth_sets.append(np.full(len(faces), True))
            corner_normal_sets.append(vertex_normals @ frame[:3, :3].T)
        rgba = np.array(shape[7], np.float32)
        colours.append(np.floor(np.float32(255) * rgba[:3]))
        sources.append((body, link))
    most = max((len(v) for v in vertex_sets), default=1)
    corners_most = max((len(f) for faces in face_sets for f in faces), default=3)
    vertices = np.zeros((len(vertex_sets), most, 3))
    faces, face_part = [], []
    for index, (corners, sets) in enumerate(zip(vertex_sets, face_sets)):
        vertices[index, :len(corners)] = corners
        vertices[index, len(corners):] = corners[-1]
        for face in sets:
            padded = list(face) + [face[-1]] * (corners_most - len(face))
            faces.append([index * most + i for i in padded])
            face_part.append(index)
    smooth_mask = np.concatenate(smooth_sets) if smooth_sets else np.zeros(0, bool)
    smooth = np.full(len(smooth_mask), -1, np.int64)
    smooth[smooth_mask] = np.arange(int(smooth_mask.sum()))
    return _Solids(vertices, np.array(faces, np.int64).reshape(-1, corners_most),
                   np.array(face_part, np.int64),
                   np.vstack(normal_sets) if normal_sets else np.zeros((0, 3)),
                   np.array(colours).reshape(-1, 3), sources, smooth,
                   np.concatenate(corner_normal_sets) if corner_normal_sets
                   else np.zeros((0, 3, 3)))


class FastCamera:
    """Draws the overhead picture of one PyBullet client's world (grey uint8, height x width)
    without TinyRenderer, from the camera it is handed each frame (the workcell file's)."""

    def __init__(self, client: int) -> None:
        self.client = client
        self.camera: Camera | None = None
        self._scene: tuple | None = None

    def _follow_camera(self, camera: Camera) -> None:
        """Take this camera (its model and lamp) if it is not the one drawn with: another
        camera redraws the background too."""
        if camera is self.camera:
            return
        self.camera = camera
        self.model = PinholeCamera.from_spec(camera)
        light = camera.light
        self._light = np.array(light.direction, np.float32)
        self._ambient = np.float32(light.ambient)
        self._diffuse = np.float32(light.diffuse)
        self._static_poses = None

    # -- the scene ---------------------------------------------------------------------------
    @property
    def static_bodies(self) -> tuple[int, ...]:
        """The bodies drawn into the background, as of the last frame."""
        return tuple(self._static_bodies) if self._scene is not None else ()

    @property
    def moving_parts(self) -> tuple[tuple[int, int], ...]:
        """(body, link) of each solid drawn every frame (link -1: a base), as of the last
        frame."""
        return tuple(self._dynamic.sources) if self._scene is not None else ()

    def summary(self) -> dict[str, int]:
        """How much the last frame drew: bodies, static bodies, static and moving solids
        (one a visual shape), faces."""
        if self._scene is None:
            return {}
        return {"bodies": len(self._scene[1]), "static_bodies": len(self._static_bodies),
                "static_solids": self._static.count, "moving_solids": self._dynamic.count,
                "faces": len(self._static.faces) + len(self._dynamic.faces)}

    def _look(self) -> tuple:
        """What the scene is drawn from: the client, its bodies' ids and their visual-shape
        records (shape, size, local frame, colour of every shape of every link)."""
        cid = self.client
        bodies = tuple(p.getBodyUniqueId(i, physicsClientId=cid)
                       for i in range(p.getNumBodies(physicsClientId=cid)))
        return cid, bodies, tuple(p.getVisualShapeData(body, physicsClientId=cid)
                                  for body in bodies)

    def _build(self, scene: tuple) -> None:
        """Solids of every visual shape of every body: static bases into one set (drawn into
        the background), the rest into another (drawn each frame), and how to read the poses
        of the second set."""
        self._scene = None  # until built: a refused shape leaves nothing half made
        cid, bodies, records = scene
        static_shapes, moving_shapes = [], []
        self._static_bodies: list[int] = []
        for body, shapes in zip(bodies, records):
            if not shapes:
                continue
            fixed = p.getDynamicsInfo(body, -1, physicsClientId=cid)[0] == 0.0
            if fixed and any(shape[1] == -1 for shape in shapes):
                self._static_bodies.append(body)
            for index, shape in enumerate(shapes):
                static = fixed and shape[1] == -1
                (static_shapes if static else moving_shapes).append((index, shape))
        self._static = _solids(cid, static_shapes)
        self._static_rows = np.array([self._static_bodies.index(body)
                                      for body, _ in self._static.sources], np.int64)
        self._dynamic = _solids(cid, moving_shapes)
        # One getLinkStates a body for its moving links, one getBasePositionAndOrientation a
        # moving base; each part's row in the poses read in that order.
        links: dict[int, list[int]] = {}
        bases: list[int] = []
        for body, link in self._dynamic.sources:
            if link == -1:
                if body not in bases:
                    bases.append(body)
            elif link not in links.setdefault(body, []):
                links[body].append(link)
        self._link_reads = [(body, sorted(wanted)) for body, wanted in links.items()]
        row, rows = 0, {}
        for body, wanted in self._link_reads:
            for link in wanted:
                rows[body, link] = row
                row += 1
        for body in bases:
            rows[body, -1] = row
            row += 1
        self._base_reads = bases
        self._dynamic_rows = np.array([rows[source] for source in self._dynamic.sources],
                                      np.int64)
        self._static_poses = None
        self._scene = scene

    def _draw_background(self, poses: list) -> None:
        h, w = self.model.height, self.model.width
        self._background = np.full(h * w, BACKGROUND, np.uint8)
        self._background_depth = np.zeros(h * w)  # 1/Z; 0 is infinitely far
        if self._static.count:
            positions = np.array([pose[0] for pose in poses])[self._static_rows] / CM
            rotations = _rotations(np.array([pose[1] for pose in poses]))[self._static_rows]
            self._rasterise(self._static, positions, rotations, self._background,
                            self._background_depth, write_depth=True)
        self._static_poses = poses

    def _poses(self) -> tuple[np.ndarray, np.ndarray]:
        cid = self.client
        positions, orientations = [], []
        for body, links in self._link_reads:
            for state in p.getLinkStates(body, links, computeForwardKinematics=1,
                                         physicsClientId=cid):
                positions.append(state[4])
                orientations.append(state[5])
        for body in self._base_reads:
            position, orientation = p.getBasePositionAndOrientation(body, physicsClientId=cid)
            positions.append(position)
            orientations.append(orientation)
        rows = self._dynamic_rows
        return np.array(positions)[rows] / CM, _rotations(np.array(orientations))[rows]

    # -- drawing -----------------------------------------------------------------------------
    def image(self, camera: Camera) -> np.ndarray:
        """The picture `camera` takes now: grey uint8, height x width."""
        self._follow_camera(camera)
        scene = self._look()
        if scene != self._scene:
            self._build(scene)
        cid = self.client
        static = [p.getBasePositionAndOrientation(body, physicsClientId=cid)
                  for body in self._static_bodies]
        if static != self._static_poses:
            self._draw_background(static)
        frame = self._background.copy()
        if self._dynamic.count:
            positions, rotations = self._poses()
            self._rasterise(self._dynamic, positions, rotations, frame, self._background_depth)
        image = frame.reshape(self.model.height, self.model.width)
        return quantise(image, self.camera.grey_levels)

    def _shade(self, colour: np.ndarray, normals: np.ndarray) -> np.ndarray:
        """TinyRenderer's lit colour, as grey: colour bytes * (ambient + diffuse * max(0, n.l)),
        truncated per channel in float32, then to grey as the TinyRenderer picture is."""
        lit = np.maximum(np.float32(0), normals.astype(np.float32) @ self._light)
        colour = colour.astype(np.float32)
        rgb = np.minimum(np.floor(self._ambient * colour
                                  + (self._diffuse * lit)[:, None] * colour), 255)
        return to_grey(rgb)

    def _rasterise(self, solids: _Solids, positions: np.ndarray, rotations: np.ndarray,
                   image: np.ndarray, depth: np.ndarray, write_depth: bool = False) -> None:
        """Fill the solids' camera-facing faces into the flat image where they are nearer than
        `depth` (1/Z per pixel); nearest face wins where they overlap."""
        model = self.model
        width, height = model.width, model.height
        fx, fy, cx, cy = model.fx, model.fy, model.cu, model.cv
        # Part frames into the camera frame, vertices and normals with them.
        to_camera = model.rotation @ rotations  # P x 3 x 3
        offsets = model.to_camera(positions)  # P x 3
        vertices = solids.vertices @ to_camera.transpose(0, 2, 1) + offsets[:, None]
        vertices = vertices.reshape(-1, 3)
        part = solids.face_part
        normals = np.einsum("fij,fj->fi", to_camera[part], solids.normals)
        first = vertices[solids.faces[:, 0]]
        plane = np.einsum("fi,fi->f", normals, first)  # n . X on the face
        # The camera (at the origin) sees a face's outside; faces reaching in front of the
        # near plane are left out (nothing in this workcell comes that close to the lens).
        nearest = vertices[:, 2].reshape(len(positions), -1).min(axis=1)[part]
        front = np.flatnonzero((plane < 0) & (nearest > self.camera.near))
        if front.size == 0:
            return
        faces, normals, plane, part = solids.faces[front], normals[front], plane[front], part[front]
        # Flat shading of each face as TinyRenderer's (a cylinder's faces are redone per pixel).
        world_normals = np.einsum("fij,fj->fi", rotations[part], solids.normals[front])
        grey = self._shade(solids.colours[part], world_normals)
        # 1/Z is affine in the pixel coordinates over a plane: 1/Z = a u + b v + c.
        inverse = normals / plane[:, None]
        a = inverse[:, 0] / fx
        b = inverse[:, 1] / fy
        c = inverse[:, 2] - a * cx - b * cy
        # Project the corners; the rows each face covers (pixel centres on whole numbers).
        corners = vertices[faces]  # F x K x 3
        u = fx * corners[..., 0] / corners[..., 2] + cx
        v = fy * corners[..., 1] / corners[..., 2] + cy
        top = np.maximum(np.ceil(v.min(axis=1)), 0).astype(np.int64)
        bottom = np.minimum(np.floor(v.max(axis=1)), height - 1).astype(np.int64)
        rows = np.maximum(bottom - top + 1, 0)
        if rows.sum() == 0:
            return
        row_face = np.repeat(np.arange(len(faces)), rows)
        y = (np.arange(rows.sum()) - np.repeat(np.cumsum(rows) - rows, rows) + top[row_face])
        # Where each row crosses each edge: the span between the outermost crossings.
        following = (np.arange(u.shape[1]) + 1) % u.shape[1]  # each corner's next corner
        ua, va = u[row_face], v[row_face]
        ub, vb = ua[:, following], va[:, following]
        dv = vb - va
        with np.errstate(divide="ignore", invalid="ignore"):  # flat edges: t is inf or nan
            t = (y[:, None] - va) / dv
            x = ua + t * (ub - ua)
        crosses = (t >= 0) & (t <= 1)
        left = np.ceil(np.where(crosses, x, np.inf).min(axis=1))
        right = np.floor(np.where(crosses, x, -np.inf).max(axis=1))
        left = np.maximum(left, 0)
        right = np.minimum(right, width - 1)
        counts = np.where(right >= left, right - left + 1, 0).astype(np.int64)
        total = int(counts.sum())
        if total == 0:
            return
        span = np.repeat(np.arange(len(y)), counts)
        px = (np.arange(total) - np.repeat(np.cumsum(counts) - counts, counts)
              + left.astype(np.int64)[span])
        py = y[span]
        face = row_face[span]
        near = a[face] * px + b[face] * py + c[face]
        pixel = py * width + px
        keep = near > depth[pixel]
        pixel, near, face, px, py = pixel[keep], near[keep], face[keep], px[keep], py[keep]
        # The depth test: each pixel's greatest 1/Z, and the fragments that have it (a
        # scatter-max: far quicker than sorting the fragments by depth).
        best = depth if write_depth else depth.copy()
        np.maximum.at(best, pixel, near)
        win = near == best[pixel]
        pixel, face, px, py = pixel[win], face[win], px[win], py[win]
        shade = grey[face]
        if len(solids.smooth) and (solids.smooth[front] >= 0).any():
            self._shade_smooth(solids, solids.smooth[front], faces, part, vertices, rotations,
                               face, px, py, shade)
        image[pixel] = shade  # where two fragments tie, the later one, as before

    def _shade_smooth(self, solids: _Solids, smooth: np.ndarray, faces: np.ndarray,
                      part: np.ndarray, vertices: np.ndarray, rotations: np.ndarray,
                      face: np.ndarray, px: np.ndarray, py: np.ndarray,
                      shade: np.ndarray) -> None:
        """Shade the pixels of triangles drawn smooth as TinyRenderer does: the three corners'
        normals interpolated with the pixel's perspective-correct barycentric weights (those of
        the point its ray meets on the triangle), normalised, then lit."""
        chosen = np.flatnonzero(smooth >= 0)  # front faces that are smooth triangles
        lookup = np.full(len(smooth), -1, np.int64)
        lookup[chosen] = np.arange(len(chosen))
        which = lookup[face]
        mask = which >= 0
        if not mask.any():
            return
        # The ray through a pixel, d = ((u - cu) / fx, (v - cv) / fy, 1), meets the triangle
        # ABC at Z d = [A B C] w with w summing to 1: w is [A B C]^-1 d, normalised.
        triangles = vertices[faces[chosen, :3]]  # S x 3 corners x 3, camera frame
        with np.errstate(all="ignore"):
            inverse = np.linalg.inv(triangles.transpose(0, 2, 1))
        corner_normals = np.einsum("sij,skj->ski", rotations[part[chosen]],
                                   solids.corner_normals[smooth[chosen]])  # world frame
        s = which[mask]
        model = self.model
        ray = np.stack([(px[mask] - model.cu) / model.fx, (py[mask] - model.cv) / model.fy,
                        np.ones(int(mask.sum()))], axis=1)
        weights = np.maximum(np.einsum("pij,pj->pi", inverse[s], ray), 0)
        weights /= np.maximum(weights.sum(axis=1), 1e-12)[:, None]
        normal = np.einsum("pk,pki->pi", weights, corner_normals[s])
        normal /= np.maximum(np.linalg.norm(normal, axis=1), 1e-12)[:, None]
        shade[mask] = self._shade(solids.colours[part[chosen[s]]], normal)


__all__ = ["FastCamera"]
