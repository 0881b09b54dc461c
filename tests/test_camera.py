"""The overhead camera: the one perspective model as the renderers use it (its OpenGL matrices),
the workcell file's figures, and the fast renderer against TinyRenderer (the reference) on
random layouts, on the Thread-v0 and Pick-v0 scenes (the bodies those tasks add after a reset)
and with bodies added and removed between frames. The model itself
(rhino_gym.vision.PinholeCamera) is tested in test_vision.py."""
from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import gymnasium
import numpy as np
import pybullet as p
import pytest

from conftest import module_of
from rhino_gym.sim.camera import gl_projection_matrix, gl_view_matrix, quantise, to_grey
from rhino_gym.datafile import DataFileError
from rhino_gym.kinematics import random_configurations
from rhino_gym.sim.world import CM, World
from rhino_gym.vision import PinholeCamera
from rhino_gym.vision.perspective import look_at_rotation
from rhino_gym.workcells import WORKCELL_DIR, load_workcell

THRESHOLD = 170  # between the table top (219) and the brightest block top (114)
LAYOUTS = 24


@pytest.fixture(scope="module")
def world(robot, workcell):
    w = World(robot, workcell)
    yield w
    w.close()


def random_layout(world: World, rng: np.random.Generator) -> None:
    """Blocks anywhere on the part of the table the camera sees, any yaw; the arm anywhere
    within its motor limits, the fingers anywhere from open to closed."""
    blocks = tuple(replace(b, position=(rng.uniform(-8.0, 68.0), rng.uniform(-42.0, 42.0)),
                           yaw=rng.uniform(-math.pi, math.pi)) for b in world.workcell.blocks)
    world.place_blocks(blocks)
    world.set_arm(random_configurations(world.robot, rng, 1)[0], rng.uniform(0.0, 1.8))


def edited(tmp_path: Path, old: str, new: str) -> Path:
    text = (WORKCELL_DIR / "default.toml").read_text()
    assert old in text, old
    path = tmp_path / "cell.toml"
    path.write_text(text.replace(old, new, 1))
    return path


# -- the model -------------------------------------------------------------------------------
def test_the_model_gives_pybullets_own_view_and_projection(workcell):
    cam = workcell.camera
    model = PinholeCamera.from_spec(cam)
    view = p.computeViewMatrix([c * CM for c in cam.position], [c * CM for c in cam.target],
                               list(cam.up))
    projection = p.computeProjectionMatrixFOV(cam.fov, cam.width / cam.height, cam.near * CM,
                                              cam.far * CM)
    assert np.allclose(gl_view_matrix(model, CM), view, atol=1e-6)
    assert np.allclose(gl_projection_matrix(model, cam.near, cam.far, CM), projection, atol=1e-6)
    # the figures in the file: a 9 mm lens over 0.055 mm pixels, 160 x 120
    assert cam.focal_pixels == pytest.approx((9.0 / 0.055, 9.0 / 0.055))
    assert cam.fov == pytest.approx(math.degrees(2 * math.atan(120 * 0.055 / (2 * 9.0))))
    assert model.project(np.array(cam.target)) == pytest.approx([80.0, 59.0])


def test_the_opengl_matrices_put_points_where_the_model_projects_them():
    """Any camera, skew and unequal focal lengths too: view and projection matrices, then
    TinyRenderer's viewport (u = (x + 1) W / 2, v = (1 - y) H / 2 - 1), give `project`'s pixels."""
    rng = np.random.default_rng(1)
    for _ in range(20):
        position = rng.uniform([-50, -50, 60], [100, 50, 150])
        rotation = look_at_rotation(position, rng.uniform([0, -30, 0], [60, 30, 10]),
                                    rng.normal(size=3))
        width, height = (int(n) for n in rng.integers(40, 700, 2))
        model = PinholeCamera(position, rotation, rng.uniform(100, 900), rng.uniform(100, 900),
                              rng.uniform(0, width), rng.uniform(0, height), width, height,
                              skew=rng.uniform(-5, 5))
        points = np.column_stack([rng.uniform(-10, 70, 50), rng.uniform(-40, 40, 50),
                                  rng.uniform(0, 20, 50)])
        view = np.array(gl_view_matrix(model, CM)).reshape(4, 4).T
        projection = np.array(gl_projection_matrix(model, 10.0, 400.0, CM)).reshape(4, 4).T
        clip = np.column_stack([points * CM, np.ones(50)]) @ (projection @ view).T
        ndc = clip[:, :3] / clip[:, 3:]
        pixels = np.column_stack([(ndc[:, 0] + 1) * width / 2, (1 - ndc[:, 1]) * height / 2 - 1])
        assert np.abs(pixels - model.project(points)).max() < 1e-9
        assert np.all(np.abs(ndc[:, 2]) < 1)  # between the clip planes
    with pytest.raises(ValueError, match="image size"):
        gl_projection_matrix(PinholeCamera([0, 0, 0], np.eye(3), 100, 100, 0, 0), 1.0, 10.0)


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Corners of the convex hull of 2D points, counter-clockwise (monotone chain)."""
    pts = sorted(map(tuple, points))

    def turn(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    def half(seq):
        out = []
        for q in seq:
            while len(out) >= 2 and turn(out[-2], out[-1], q) <= 0:
                out.pop()
            out.append(q)
        return out[:-1]

    return np.array(half(pts) + half(pts[::-1]))


def inside_distance(hull: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Signed distance of points into a convex polygon (negative outside, to its nearest edge
    line: a lower bound on the true distance outside, which is all the test needs)."""
    edges = np.roll(hull, -1, axis=0) - hull
    normal = np.column_stack([-edges[:, 1], edges[:, 0]]) / np.linalg.norm(edges, axis=1)[:, None]
    return ((points[:, None] - hull[None]) * normal[None]).sum(axis=2).min(axis=1)


def test_block_corners_project_to_where_tinyrenderer_draws_them(world):
    """The projected corners of a block outline where TinyRenderer draws it, to 1 px: every
    pixel it draws is within 1 px of the outline of the projected corners, and every pixel
    more than 1 px inside that outline is drawn; poses across the whole view, any yaw. (It
    holds to 0.01 px: shifting the principal point by 0.2 px fails it.)"""
    model = world.camera_model
    world.set_arm(np.array([math.pi / 2, -math.pi / 2, math.pi / 2, 0.0, -math.pi / 2]))
    rng = np.random.default_rng(3)
    red = world.workcell.blocks[0]
    others = tuple(replace(b, position=(75.0, 40.0 - 5 * i))
                   for i, b in enumerate(world.workcell.blocks[1:]))
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    for x, y in [(30.0, 0.0), (5.0, -30.0), (60.0, 35.0), (50.0, -38.0), (10.0, 25.0),
                 (65.0, -20.0), (-6.0, 30.0)]:
        world.place_blocks((replace(red, position=(x, y), yaw=rng.uniform(-math.pi, math.pi)),)
                           + others)
        image = world.overhead_image()
        state = next(s for s in world.block_states() if s.name == "red")
        rotation = np.array(p.getMatrixFromQuaternion(state.orientation)).reshape(3, 3)
        uv = model.project(state.position + (corners * np.array(state.size) / 2) @ rotation.T)
        lo = np.maximum(np.floor(uv.min(axis=0)).astype(int) - 3, 0)
        hi = np.minimum(np.ceil(uv.max(axis=0)).astype(int) + 4, image.shape[::-1])
        cols, rows = np.meshgrid(np.arange(lo[0], hi[0]), np.arange(lo[1], hi[1]))
        drawn = image[lo[1]:hi[1], lo[0]:hi[0]] < THRESHOLD
        depth = inside_distance(convex_hull(uv), np.column_stack([cols.ravel(), rows.ravel()]))
        depth = depth.reshape(drawn.shape)
        assert drawn.sum() >= 9
        assert depth[drawn].min() >= -1.0, (x, y)  # nothing drawn more than 1 px outside
        assert drawn[depth >= 1.0].all(), (x, y)  # nothing 1 px inside left out
        # in fact exactly: a pixel is drawn when its centre (u = column, v = row) is inside
        assert depth[drawn].min() >= -0.01 and drawn[depth >= 0.01].all(), (x, y)


# -- the fast renderer -----------------------------------------------------------------------
def test_fast_renderer_agrees_with_tinyrenderer_on_random_layouts(world):
    rng = np.random.default_rng(2026)
    agreement, exact = [], []
    for _ in range(LAYOUTS):
        random_layout(world, rng)
        tiny, fast = world.overhead_image("tiny"), world.overhead_image("fast")
        cam = world.workcell.camera
        assert fast.shape == tiny.shape == (cam.height, cam.width)
        assert fast.dtype == np.uint8
        assert (tiny < THRESHOLD).sum() > 20  # something dark in view: the arm, blocks
        agreement.append(((tiny < THRESHOLD) == (fast < THRESHOLD)).mean())
        exact.append((tiny == fast).mean())
    assert min(agreement) >= 0.99, agreement
    assert min(agreement) >= 0.999, agreement  # in practice a pixel or two on an edge at most
    assert np.mean(exact) >= 0.99  # the grey levels themselves match too, not only the threshold


def test_blocks_threshold_clearly_against_the_table(world):
    world.set_arm(np.array([math.pi / 2, -math.pi / 2, math.pi / 2, 0.0, -math.pi / 2]))
    world.place_blocks(world.workcell.blocks)
    for renderer in ("tiny", "fast"):
        image = world.overhead_image(renderer)
        model = world.camera_model
        for block in world.workcell.blocks:
            top = np.array([*block.position, block.size[2]])
            u, v = np.round(model.project(top)).astype(int)
            assert image[v, u] <= 120, (renderer, block.name, image[v, u])
        assert 210 <= image[5, 40] < 255 and 210 <= image[60, 120] < 255  # bare table top


def test_frames_are_deterministic(robot, workcell, world):
    random_layout(world, np.random.default_rng(5))
    first = [world.overhead_image("tiny"), world.overhead_image("fast")]
    again = [world.overhead_image("tiny"), world.overhead_image("fast")]
    assert all(np.array_equal(a, b) for a, b in zip(first, again))
    other = World(robot, workcell)  # a second world, the same layout: the same pictures
    try:
        random_layout(other, np.random.default_rng(5))
        assert np.array_equal(other.overhead_image("fast"), first[1])
        assert np.array_equal(other.overhead_image("tiny"), first[0])
    finally:
        other.close()


def test_fast_renderer_follows_a_rebuilt_world(world):
    world.rebuild()
    world.set_arm(world.robot.q_home)
    assert ((world.overhead_image("tiny") < THRESHOLD)
            == (world.overhead_image("fast") < THRESHOLD)).mean() >= 0.99


def test_fast_renderer_follows_a_moved_camera(world):
    """A workcell given another camera (moved, tilted, finer): both renderers draw from it."""
    nominal = world.workcell
    moved = replace(nominal.camera, position=(33.0, -2.5, 107.0), target=(31.0, -1.0, 0.0),
                    width=200, height=150, pixel_size=(0.044, 0.044))
    try:
        world.set_arm(world.robot.q_home)
        world.overhead_image("fast")  # drawn once with the file's camera
        world.workcell = replace(nominal, camera=moved)
        tiny, fast = world.overhead_image("tiny"), world.overhead_image("fast")
        assert tiny.shape == fast.shape == (150, 200)
        assert ((tiny < THRESHOLD) == (fast < THRESHOLD)).mean() >= 0.999
        assert world.camera_model.position == pytest.approx(moved.position)
    finally:
        world.workcell = nominal
    assert world.overhead_image("fast").shape == (nominal.camera.height, nominal.camera.width)


def agreement(tiny: np.ndarray, fast: np.ndarray) -> float:
    return float(((tiny < THRESHOLD) == (fast < THRESHOLD)).mean())


def carry_rod(world: World, rod: int) -> None:
    """Thread-v0's rod where its constraint holds it on the tool (as attach_rod puts it), so a
    teleported arm carries it."""
    from rhino_gym.envs.thread import ROD_GRIP, ROD_LENGTH

    pose = world.tool_pose()
    centre = (pose[:3, 3] + (ROD_LENGTH - ROD_GRIP) / 2 * pose[:3, 2]) * CM
    orientation = p.getLinkState(world.arm, world.tool_link, computeForwardKinematics=1,
                                 physicsClientId=world.client)[5]
    p.resetBasePositionAndOrientation(rod, list(centre), orientation, physicsClientId=world.client)


def drawn_by(world: World, bodies: list[int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(TinyRenderer's picture, the fast one, the pixels the bodies change in TinyRenderer's):
    the bodies are put 10 m under the table for a moment and back."""
    cid = world.client
    tiny, fast = world.overhead_image("tiny"), world.overhead_image("fast")
    poses = [p.getBasePositionAndOrientation(body, physicsClientId=cid) for body in bodies]
    for body in bodies:
        p.resetBasePositionAndOrientation(body, [0, 0, -10], [0, 0, 0, 1], physicsClientId=cid)
    bare_tiny, bare_fast = world.overhead_image("tiny"), world.overhead_image("fast")
    for body, (position, orientation) in zip(bodies, poses):
        p.resetBasePositionAndOrientation(body, position, orientation, physicsClientId=cid)
    assert agreement(bare_tiny, bare_fast) >= 0.999
    assert np.array_equal(world.overhead_image("fast"), fast)  # back as it was
    return tiny, fast, bare_tiny != tiny


def make_env(env_id: str, **options):
    try:
        return gymnasium.make(env_id, **options)
    except (gymnasium.error.Error, ImportError) as error:  # not registered, or not importable
        pytest.skip(f"{env_id} is not available yet ({error})")


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_fast_renderer_draws_threads_frames_and_rod(seed):
    """Thread-v0's three frames (one static body of four boxes each) and its rod (a cylinder
    fixed to the tool): drawn like TinyRenderer on the scene after reset and with the arm, and
    the rod with it, anywhere within its limits."""
    env = make_env("RhinoGym/Thread-v0")
    try:
        env.reset(seed=seed)
        task, world = env.unwrapped.judge, env.unwrapped.rig.world
        tiny, fast, changed = drawn_by(world, task.frames + [task.rod])
        assert changed.sum() >= 40  # the frames and the rod cover that much of the picture
        assert agreement(tiny, fast) >= 0.999
        assert ((tiny < THRESHOLD) == (fast < THRESHOLD))[changed].mean() >= 0.99
        camera = world.fast_camera
        assert set(task.frames) <= set(camera.static_bodies)  # mass 0, no joints: background
        assert task.rod not in camera.static_bodies
        assert (task.rod, -1) in camera.moving_parts
        assert camera.summary()["static_solids"] == 2 + 4 * len(task.frames)  # table, arm base
        rng = np.random.default_rng(seed)
        scores = []
        for _ in range(4):
            world.set_arm(random_configurations(world.robot, rng, 1)[0], rng.uniform(0.0, 1.8))
            carry_rod(world, task.rod)
            tiny, fast = world.overhead_image("tiny"), world.overhead_image("fast")
            scores.append(agreement(tiny, fast))
            assert (tiny != fast).mean() <= 0.01  # the greys too, the rod's smooth shading too
        assert min(scores) >= 0.99, scores
        assert min(scores) >= 0.999, scores  # in practice a pixel on an edge at most
    finally:
        env.close()


def test_thread_pixel_observations_show_the_frames():
    env = make_env("RhinoGym/Thread-v0", obs_mode="pixels")
    try:
        observation, _ = env.reset(seed=5)
        world = env.unwrapped.rig.world
        assert agreement(world.overhead_image("tiny"), observation["image"][..., 0]) >= 0.999
    finally:
        env.close()


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_fast_renderer_draws_picks_feeder(seed):
    """Pick-v0's feeder: the chute (one static body of six boxes, a maximal-coordinates rigid
    body) and the blocks queued in it; the front block lifted anywhere over the table."""
    env = make_env("RhinoGym/Pick-v0")
    try:
        env.reset(seed=seed)
        task, world = env.unwrapped.judge, env.unwrapped.rig.world
        chute = world.feeders[task.feeder.name]
        queue = [world.blocks[name] for name in task.feeder.block_names]
        tiny, fast, changed = drawn_by(world, [chute] + queue)
        assert changed.sum() >= 40
        assert agreement(tiny, fast) >= 0.999
        assert ((tiny < THRESHOLD) == (fast < THRESHOLD))[changed].mean() >= 0.99
        assert chute in world.fast_camera.static_bodies
        assert not set(queue) & set(world.fast_camera.static_bodies)
        assert {(body, -1) for body in queue} <= set(world.fast_camera.moving_parts)
        rng = np.random.default_rng(seed)
        scores = []
        for _ in range(4):
            world.set_arm(random_configurations(world.robot, rng, 1)[0], rng.uniform(0.0, 1.8))
            p.resetBasePositionAndOrientation(
                queue[0], [rng.uniform(0.0, 0.6), rng.uniform(-0.4, 0.4), rng.uniform(0.02, 0.25)],
                p.getQuaternionFromEuler(rng.uniform(-math.pi, math.pi, 3)),
                physicsClientId=world.client)
            scores.append(agreement(world.overhead_image("tiny"), world.overhead_image("fast")))
        assert min(scores) >= 0.99, scores
        assert min(scores) >= 0.999, scores
    finally:
        env.close()


def box_body(world: World, centre, half, colour, mass=0.0, yaw=0.0) -> int:
    cid = world.client
    visual = p.createVisualShape(p.GEOM_BOX, halfExtents=[h * CM for h in half],
                                 rgbaColor=[*colour, 1], physicsClientId=cid)
    return p.createMultiBody(mass, -1, visual, [c * CM for c in centre],
                             p.getQuaternionFromEuler([0, 0, yaw]), physicsClientId=cid)


def cylinder_body(world: World, centre, radius, length, colour, mass=0.1, tilt=0.0) -> int:
    cid = world.client
    visual = p.createVisualShape(p.GEOM_CYLINDER, radius=radius * CM, length=length * CM,
                                 rgbaColor=[*colour, 1], physicsClientId=cid)
    return p.createMultiBody(mass, -1, visual, [c * CM for c in centre],
                             p.getQuaternionFromEuler([tilt, 0.3, 0.8]), physicsClientId=cid)


def test_fast_renderer_follows_bodies_added_and_removed(world):
    """Bodies made and removed between frames are found by the next frame: a static box goes
    into the background, a cylinder with mass is drawn each frame, a teleported static body
    redraws the background, and a removed body's id handed to a new body draws the new one."""
    cid = world.client
    random_layout(world, np.random.default_rng(8))
    before = world.overhead_image("fast")
    made: list[int] = []
    try:
        made.append(box_body(world, (50.0, 20.0, 3.0), (4.0, 3.0, 3.0), (0.2, 0.3, 0.9)))
        made.append(cylinder_body(world, (15.0, -25.0, 6.0), 3.0, 12.0, (0.9, 0.5, 0.1)))
        tiny, fast = world.overhead_image("tiny"), world.overhead_image("fast")
        assert agreement(tiny, fast) >= 0.999
        assert (fast != before).sum() >= 150  # both are in the picture
        assert (tiny != fast).mean() <= 0.002  # greys too: the cylinder's smooth shading
        camera = world.fast_camera
        assert made[0] in camera.static_bodies and made[1] not in camera.static_bodies
        p.resetBasePositionAndOrientation(made[0], [0.55, -0.1, 0.03], [0, 0, 0, 1],
                                          physicsClientId=cid)  # a static body moved
        assert agreement(world.overhead_image("tiny"), world.overhead_image("fast")) >= 0.999
        for body in reversed(made):
            p.removeBody(body, physicsClientId=cid)
        made.clear()
        assert np.array_equal(world.overhead_image("fast"), before)
        # added and removed again between two frames: nothing to see
        p.removeBody(box_body(world, (30.0, 0.0, 3.0), (3.0, 3.0, 3.0), (0.1, 0.1, 0.1)),
                     physicsClientId=cid)
        assert np.array_equal(world.overhead_image("fast"), before)
        # a removed body's id goes to the next body made: the new body is drawn, not the old
        old = box_body(world, (40.0, -20.0, 3.0), (3.0, 3.0, 3.0), (0.1, 0.6, 0.2))
        world.overhead_image("fast")
        p.removeBody(old, physicsClientId=cid)
        made.append(cylinder_body(world, (20.0, 25.0, 2.0), 2.0, 4.0, (0.1, 0.1, 0.1), mass=0.0,
                                  tilt=0.0))
        assert made[0] == old
        assert agreement(world.overhead_image("tiny"), world.overhead_image("fast")) >= 0.999
    finally:
        for body in made:
            p.removeBody(body, physicsClientId=cid)
    assert np.array_equal(world.overhead_image("fast"), before)


def test_fast_renderer_draws_bodies_of_many_shapes(world):
    """One body of a box and two cylinders, each in its own local frame, moving (mass) and
    static (mass 0), and a body that has no visual shape (PyBullet, TinyRenderer and the fast
    path all take its collision box)."""
    cid = world.client
    world.set_arm(world.robot.q_home)
    made: list[int] = []
    try:
        for mass, x in ((0.0, 50.0), (0.5, 15.0)):
            kinds = dict(shapeTypes=[p.GEOM_BOX, p.GEOM_CYLINDER, p.GEOM_CYLINDER],
                         halfExtents=[[0.04, 0.02, 0.01], [0, 0, 0], [0, 0, 0]],
                         radii=[0, 0.015, 0.01], lengths=[0, 0.08, 0.05],
                         rgbaColors=[[0.8, 0.2, 0.2, 1], [0.2, 0.2, 0.8, 1], [0.9, 0.9, 0.1, 1]],
                         visualFramePositions=[[0, 0, 0], [0, 0.05, 0.02], [0.03, -0.04, 0.03]],
                         visualFrameOrientations=[[0, 0, 0, 1],
                                                  p.getQuaternionFromEuler([1.2, 0, 0]),
                                                  p.getQuaternionFromEuler([0, 0.4, 0.3])])
            visual = p.createVisualShapeArray(**kinds, physicsClientId=cid)
            made.append(p.createMultiBody(mass, -1, visual, [x * CM, -0.2, 0.05],
                                          p.getQuaternionFromEuler([0.2, -0.1, 0.7]),
                                          physicsClientId=cid))
        collision = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.03, 0.03, 0.02],
                                           physicsClientId=cid)
        made.append(p.createMultiBody(0.0, collision, -1, [0.35, 0.25, 0.02],
                                      physicsClientId=cid))
        tiny, fast = world.overhead_image("tiny"), world.overhead_image("fast")
        assert agreement(tiny, fast) >= 0.999
        assert (tiny != fast).mean() <= 0.002
        camera = world.fast_camera
        assert made[0] in camera.static_bodies and made[2] in camera.static_bodies
        assert sum(body == made[1] for body, _ in camera.moving_parts) == 3
    finally:
        for body in made:
            p.removeBody(body, physicsClientId=cid)


def test_fast_renderer_refuses_other_shapes_by_name(world):
    cid = world.client
    visual = p.createVisualShape(p.GEOM_SPHERE, radius=0.02, physicsClientId=cid)
    ball = p.createMultiBody(0.1, -1, visual, [0.3, 0.0, 0.05], physicsClientId=cid)
    try:
        with pytest.raises(ValueError, match=rf"body {ball}\b.*visual shape 0 is a sphere"):
            world.overhead_image("fast")
        assert world.overhead_image("tiny").shape == (120, 160)  # the reference draws anything
    finally:
        p.removeBody(ball, physicsClientId=cid)
    world.overhead_image("fast")  # and with the ball gone, the fast path draws again


def test_unknown_renderer_is_refused(world):
    with pytest.raises(ValueError, match="renderer"):
        world.overhead_image("opengl")


def test_non_square_pixels_and_fewer_grey_levels(tmp_path, robot):
    path = edited(tmp_path, "pixel_size = 0.055 ", "pixel_size = [0.05, 0.06] ")
    path.write_text(path.read_text().replace("grey_levels = 256", "grey_levels = 16"))
    cell = load_workcell(path)
    assert cell.camera.focal_pixels == pytest.approx((180.0, 150.0))
    w = World(robot, cell)
    try:
        rng = np.random.default_rng(11)
        for _ in range(4):
            random_layout(w, rng)
            tiny, fast = w.overhead_image("tiny"), w.overhead_image("fast")
            assert len(np.unique(tiny)) <= 16 and len(np.unique(fast)) <= 16
            assert ((tiny < THRESHOLD) == (fast < THRESHOLD)).mean() >= 0.99
    finally:
        w.close()


def test_quantise_keeps_black_and_white():
    ramp = np.arange(256, dtype=np.uint8)
    assert np.array_equal(quantise(ramp, 256), ramp)
    four = quantise(ramp, 4)
    assert sorted(set(four.tolist())) == [0, 85, 170, 255]


def test_grey_from_colour():
    rgba = np.array([[[255, 255, 255, 255], [0, 0, 0, 255], [255, 0, 0, 0], [10, 200, 30, 7]]],
                    np.uint8)
    assert to_grey(rgba).tolist() == [[255, 0, 76, 124]]
    assert to_grey(rgba).dtype == np.uint8


# -- the workcell file -----------------------------------------------------------------------
def test_the_field_of_view_may_stand_for_the_lens(tmp_path):
    path = edited(tmp_path, "focal_length = 9.0          # mm\npixel_size = 0.055 ",
                  "fov = 40.0\n# ")
    cam = load_workcell(path).camera
    assert cam.fov == 40.0 and cam.focal_length is None and cam.pixel_size is None
    fx, fy = cam.focal_pixels
    assert fx == fy == pytest.approx(60 / math.tan(math.radians(20)))


@pytest.mark.parametrize("old,new,key", [
    ("focal_length = 9.0 ", "fov = 40.0\nfocal_length = 9.0 ", "camera.fov"),
    ("focal_length = 9.0 ", "# ", "camera.focal_length"),
    ("pixel_size = 0.055 ", "# ", "camera.pixel_size"),
    ("pixel_size = 0.055 ", "pixel_size = -0.05 ", "camera.pixel_size"),
    ("pixel_size = 0.055 ", "pixel_size = [0.05, 0.05, 0.05] ", "camera.pixel_size"),
    ("focal_length = 9.0 ", "focal_length = 0.01 ", "camera.focal_length"),
    ("focal_length = 9.0 ", 'focal_length = "9 mm" ', "camera.focal_length"),
    ("grey_levels = 256", "grey_levels = 1000", "camera.grey_levels"),
    ("grey_levels = 256", "grey_levels = 63.5", "camera.grey_levels"),
    ("width = 160", "width = 160.5", "camera.width"),
    ("far = 200.0", "far = 5.0", "camera.far"),
    ("up = [1.0, 0.0, 0.0] ", "up = [0.0, 0.0, 1.0] ", "camera.up"),
    ("target = [30.0, 0.0, 0.0]", "target = [30.0, 0.0, 110.0]", "camera.target"),
    ("direction = [0.0, 0.0, 1.0]", "direction = [0.0, 0.0, 0.0]", "camera.light.direction"),
    ("ambient = 0.6", "ambient = 1.5", "camera.light.ambient"),
])
def test_camera_errors_name_file_and_key(tmp_path, old, new, key):
    path = edited(tmp_path, old, new)
    with pytest.raises(DataFileError) as caught:
        load_workcell(path)
    assert caught.value.key == key and str(path) in str(caught.value)


def test_camera_benchmark_short_run_writes_its_figures(tmp_path):
    module = module_of(Path(__file__).resolve().parents[1] / "benchmarks" / "camera.py",
                       "camera_benchmark")
    out, png = tmp_path / "camera.json", tmp_path / "camera.png"
    result = module.run(layouts=3, fast_frames=2, tiny_frames=1, out=out, picture_path=png,
                        pin=False, scene_seeds=1, scene_layouts=2)
    saved = json.loads(out.read_text())
    for name in ("Thread-v0", "Pick-v0"):  # the tasks' scenes, their bodies drawn too
        scene = saved["scenes"][name]
        assert scene["fast"]["frames"] == 4 and scene["fast"]["frames_per_second"] > 0
        assert scene["thresholded_agreement"]["min"] >= 0.99
        assert scene["drawn"]["bodies"] > 5
    assert saved["targets_met"]["scenes_agreement_at_least_99_percent_every_layout"] is True
    assert saved["fast"]["frames"] == 6 and saved["tiny_renderer"]["frames"] == 3
    assert saved["fast"]["frames_per_second"] > 0
    assert saved["tiny_renderer"]["frames_per_second"] > 0
    assert saved["thresholded_agreement"]["min"] >= 0.99 and result["layouts"] == 3
    assert saved["targets_met"]["agreement_at_least_99_percent_every_layout"] is True
    assert png.read_bytes().startswith(b"\x89PNG")
