"""The overhead camera: the fast numpy renderer against PyBullet's TinyRenderer, in one run.

On `--layouts` random layouts (blocks anywhere on the part of the table the camera sees, at
any yaw; the arm anywhere within its motor limits, fingers anywhere from open to closed) both
renderers draw the workcell's default camera image; each layout is drawn `--fast-frames` times
by the fast path and `--tiny-frames` times by TinyRenderer, timed frame by frame (posing the
world is not timed; the fast path's one-off set-up on its first frame is reported apart).
Agreement is the share of pixels on the same side of a fixed threshold (170: between the
table top's grey, 219, and the brightest block top's, 114); the share of pixels with exactly
the same grey is given too. The process is held to one CPU and one BLAS thread.

The same is then done with the bodies tasks add after a reset: Thread-v0's three frames (one
static body of four boxes each) and its rod (a cylinder fixed to the tool), and Pick-v0's
feeder (its chute, a static body of six boxes, and the four blocks queued in it), on
`--scene-seeds` seeds of each, each seed drawn in `--scene-layouts` arm configurations (the
rod carried to the tool with the arm; Pick's front block lifted to a random pose over the
table), each drawn as often as a default layout.

Targets: the fast path at least 1,000 frames/s at the default resolution on one core with
nothing added, and at least 99% agreement on every layout, the tasks' scenes too.

    python benchmarks/camera.py [--layouts 200] [--fast-frames 20] [--tiny-frames 2]
                                [--scene-seeds 10] [--scene-layouts 10]
                                [--picture docs/camera.png]
"""
from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402
from dataclasses import replace  # noqa: E402
from pathlib import Path  # noqa: E402

import gymnasium  # noqa: E402
import numpy as np  # noqa: E402
import pybullet as p  # noqa: E402

import rhino_gym  # noqa: E402,F401  (registers the envs)
from _results import write_results  # noqa: E402
from rhino_gym.kinematics import random_configurations  # noqa: E402
from rhino_gym.robots import load_robot  # noqa: E402
from rhino_gym.sim.world import World  # noqa: E402
from rhino_gym.workcells import load_workcell  # noqa: E402

RESULTS = Path(__file__).parent / "results" / "camera.json"
THRESHOLD = 170


def one_core() -> int | None:
    """Hold this process to one CPU (where the OS allows), so the figure is one core's."""
    if not hasattr(os, "sched_setaffinity"):
        return None
    cpu = min(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {cpu})
    return cpu


def time_frames(world, tiny_frames: int, fast_frames: int) -> tuple[float, float, float, float]:
    """One layout: (TinyRenderer seconds, fast seconds, thresholded agreement, exact agreement)
    over the given numbers of frames of each."""
    tiny_time = fast_time = 0.0
    for _ in range(tiny_frames):
        start = time.perf_counter()
        tiny = world.overhead_image("tiny")
        tiny_time += time.perf_counter() - start
    for _ in range(fast_frames):
        start = time.perf_counter()
        fast = world.overhead_image("fast")
        fast_time += time.perf_counter() - start
    return (tiny_time, fast_time, float(((tiny < THRESHOLD) == (fast < THRESHOLD)).mean()),
            float((tiny == fast).mean()))


def random_layout(world: World, rng: np.random.Generator) -> None:
    blocks = tuple(replace(b, position=(rng.uniform(-8.0, 68.0), rng.uniform(-42.0, 42.0)),
                           yaw=rng.uniform(-math.pi, math.pi)) for b in world.workcell.blocks)
    world.place_blocks(blocks)
    world.set_arm(random_configurations(world.robot, rng, 1)[0], rng.uniform(0.0, 1.8))


def carry_rod(world: World, rod: int) -> None:
    """Put Thread-v0's rod where its constraint holds it on the tool (as attach_rod does), so a
    teleported arm carries it."""
    from rhino_gym.envs.thread import ROD_GRIP, ROD_LENGTH

    pose = world.tool_pose()
    centre = (pose[:3, 3] + (ROD_LENGTH - ROD_GRIP) / 2 * pose[:3, 2]) * 0.01
    orientation = p.getLinkState(world.arm, world.tool_link, computeForwardKinematics=1,
                                 physicsClientId=world.client)[5]
    p.resetBasePositionAndOrientation(rod, list(centre), orientation, physicsClientId=world.client)


def scene_layout(env, rng: np.random.Generator) -> None:
    """The arm anywhere within its motor limits (Thread's rod with it); Pick's front block
    lifted to a random pose over the table."""
    world = env.unwrapped.rig.world
    world.set_arm(random_configurations(world.robot, rng, 1)[0], rng.uniform(0.0, 1.8))
    task = env.unwrapped.judge
    if hasattr(task, "rod"):
        carry_rod(world, task.rod)
    if hasattr(task, "feeder"):
        yaw, tilt = rng.uniform(-math.pi, math.pi), rng.uniform(-0.5, 0.5)
        p.resetBasePositionAndOrientation(
            world.blocks[task.feeder.block_names[0]],
            [rng.uniform(0.0, 0.6), rng.uniform(-0.4, 0.4), rng.uniform(0.02, 0.25)],
            p.getQuaternionFromEuler([tilt, 0.0, yaw]), physicsClientId=world.client)


def comparison_figures(tiny_frames: int, tiny_fps: float, fast_fps: float, agreement: list,
                       exact: list, pixels: int) -> dict:
    """TinyRenderer's figures, the speed-up and the two agreements: the same for a layout
    benchmark and an env's scenes."""
    return {
        "tiny_renderer": {"frames": tiny_frames, "frames_per_second": tiny_fps,
                          "ms_per_frame": 1000 / tiny_fps},
        "speedup": fast_fps / tiny_fps,
        "thresholded_agreement": {"mean": float(np.mean(agreement)),
                                  "min": float(np.min(agreement)),
                                  "worst_pixels_differing": round((1 - min(agreement)) * pixels)},
        "exact_grey_agreement": {"mean": float(np.mean(exact)), "min": float(np.min(exact))},
    }


def scene_figures(env_id: str, seeds: int, layouts: int, fast_frames: int,
                  tiny_frames: int) -> dict:
    """Frames/s and agreement on an env's scenes (after env.reset(seed), with the bodies the
    task adds), as for the default layouts."""
    env = gymnasium.make(env_id)
    fast_time = tiny_time = 0.0
    first, agreement, exact = [], [], []
    try:
        for seed in range(seeds):
            env.reset(seed=seed)
            world = env.unwrapped.rig.world
            start = time.perf_counter()
            world.overhead_image("fast")  # the new bodies found; the background drawn again
            first.append(time.perf_counter() - start)
            rng = np.random.default_rng(seed)
            for _ in range(layouts):
                scene_layout(env, rng)
                tiny_s, fast_s, agrees, same = time_frames(world, tiny_frames, fast_frames)
                tiny_time, fast_time = tiny_time + tiny_s, fast_time + fast_s
                agreement.append(agrees)
                exact.append(same)
        drawn = world.fast_camera.summary()
    finally:
        env.close()
    frames = seeds * layouts
    fast_fps = frames * fast_frames / fast_time
    tiny_fps = frames * tiny_frames / tiny_time
    pixels = world.workcell.camera.width * world.workcell.camera.height
    return {
        "env": env_id, "seeds": seeds, "layouts_per_seed": layouts, "drawn": drawn,
        "fast": {"frames": frames * fast_frames, "frames_per_second": fast_fps,
                 "ms_per_frame": 1000 / fast_fps,
                 "first_frame_after_reset_ms": float(np.mean(first)) * 1000},
        **comparison_figures(frames * tiny_frames, tiny_fps, fast_fps, agreement, exact, pixels),
    }


def picture(world: World, path: Path, seed: int = 4) -> int:
    """TinyRenderer's image, the fast one, and where their thresholded images differ (red on
    the thresholded TinyRenderer image), side by side and enlarged 3x, as a PNG."""
    from PIL import Image, ImageDraw

    random_layout(world, np.random.default_rng(seed))
    tiny, fast = world.overhead_image("tiny"), world.overhead_image("fast")
    dark_tiny, dark_fast = tiny < THRESHOLD, fast < THRESHOLD
    difference = np.where(dark_tiny, 60, 235).astype(np.uint8)[..., None].repeat(3, axis=2)
    difference[dark_tiny != dark_fast] = (230, 30, 30)
    panels = [np.repeat(tiny[..., None], 3, axis=2), np.repeat(fast[..., None], 3, axis=2),
              difference]
    scale, gap, band = 3, 8, 18
    h, w = tiny.shape
    sheet = Image.new("RGB", (3 * w * scale + 2 * gap, h * scale + band), (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    labels = ["TinyRenderer (reference)", "fast (numpy)",
              f"thresholded at {THRESHOLD}: {int((dark_tiny != dark_fast).sum())} px differ"]
    for i, (panel, label) in enumerate(zip(panels, labels)):
        x = i * (w * scale + gap)
        sheet.paste(Image.fromarray(panel).resize((w * scale, h * scale), Image.NEAREST), (x, band))
        draw.text((x + 2, 3), label, fill=(0, 0, 0))
    path.parent.mkdir(parents=True, exist_ok=True)
    sheet.save(path)
    print(f"picture written to {path}")
    return int((dark_tiny != dark_fast).sum())


def run(layouts: int = 200, fast_frames: int = 20, tiny_frames: int = 2, seed: int = 0,
        out: Path = RESULTS, picture_path: Path | None = None, pin: bool = True,
        scene_seeds: int = 10, scene_layouts: int = 10) -> dict:
    cpu = one_core() if pin else None
    world = World(load_robot(), load_workcell())
    cam = world.workcell.camera
    try:
        start = time.perf_counter()
        world.overhead_image("fast")  # builds the scene and draws the fixed background
        setup = time.perf_counter() - start
        rng = np.random.default_rng(seed)
        fast_time = tiny_time = 0.0
        agreement, exact = [], []
        for _ in range(layouts):
            random_layout(world, rng)
            tiny_s, fast_s, agrees, same = time_frames(world, tiny_frames, fast_frames)
            tiny_time, fast_time = tiny_time + tiny_s, fast_time + fast_s
            agreement.append(agrees)
            exact.append(same)
        if picture_path is not None:
            picture(world, picture_path)
    finally:
        world.close()
    fast_fps = layouts * fast_frames / fast_time
    tiny_fps = layouts * tiny_frames / tiny_time
    pixels = cam.width * cam.height
    result = {
        "resolution": [cam.width, cam.height],
        "layouts": layouts,
        "threshold": THRESHOLD,
        "fast": {"frames": layouts * fast_frames, "frames_per_second": fast_fps,
                 "ms_per_frame": 1000 / fast_fps, "first_frame_setup_ms": setup * 1000},
        **comparison_figures(layouts * tiny_frames, tiny_fps, fast_fps, agreement, exact, pixels),
        "machine": {"python": platform.python_version(), "processor": platform.machine(),
                    "pinned_to_cpu": cpu, "cpus_visible": os.cpu_count()},
    }
    scenes = [scene_figures(env_id, scene_seeds, scene_layouts, fast_frames, tiny_frames)
              for env_id in ("RhinoGym/Thread-v0", "RhinoGym/Pick-v0")] if scene_seeds else []
    result["scenes"] = {figures["env"].split("/")[-1]: figures for figures in scenes}
    result["targets_met"] = {
        "fast_at_least_1000_fps": fast_fps >= 1000,
        "agreement_at_least_99_percent_every_layout": min(agreement) >= 0.99,
        "scenes_agreement_at_least_99_percent_every_layout": all(
            figures["thresholded_agreement"]["min"] >= 0.99 for figures in scenes),
    }
    print(f"{cam.width} x {cam.height}, {layouts} random layouts, threshold {THRESHOLD}")
    print(f"{'':16}{'frames/s':>10}{'ms/frame':>10}")
    print(f"{'fast (numpy)':16}{fast_fps:10.0f}{1000 / fast_fps:10.3f}")
    print(f"{'TinyRenderer':16}{tiny_fps:10.0f}{1000 / tiny_fps:10.3f}")
    print(f"fast is {result['speedup']:.1f}x TinyRenderer (target >= 1,000 frames/s)")
    print(f"thresholded agreement: mean {np.mean(agreement):.5%}, min {min(agreement):.5%} "
          f"(worst {result['thresholded_agreement']['worst_pixels_differing']} of {pixels} px); "
          f"exact grey: mean {np.mean(exact):.5%}, min {min(exact):.5%}")
    for figures in scenes:
        drawn, agree = figures["drawn"], figures["thresholded_agreement"]
        print(f"{figures['env']} ({figures['seeds']} seeds x {figures['layouts_per_seed']} "
              f"layouts; {drawn['bodies']} bodies, {drawn['static_solids']} static and "
              f"{drawn['moving_solids']} moving solids): "
              f"fast {figures['fast']['frames_per_second']:.0f} frames/s, "
              f"TinyRenderer {figures['tiny_renderer']['frames_per_second']:.0f}; "
              f"agreement mean {agree['mean']:.5%}, min {agree['min']:.5%} "
              f"(worst {agree['worst_pixels_differing']} px)")
    return write_results(result, out)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--layouts", type=int, default=200)
    parser.add_argument("--fast-frames", type=int, default=20)
    parser.add_argument("--tiny-frames", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--scene-seeds", type=int, default=10,
                        help="seeds of Thread-v0 and of Pick-v0 drawn (0: none)")
    parser.add_argument("--scene-layouts", type=int, default=10,
                        help="arm configurations drawn on each seed")
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("--picture", type=Path, default=None, metavar="PNG",
                        help="also save the two images and their difference (docs/camera.png)")
    args = parser.parse_args(argv)
    return run(args.layouts, args.fast_frames, args.tiny_frames, args.seed, args.out, args.picture,
               scene_seeds=args.scene_seeds, scene_layouts=args.scene_layouts)


if __name__ == "__main__":
    main()
