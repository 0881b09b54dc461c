"""Straight-line motion (chapter 5.4): the true tip in the sim, and planning speed against rtb.

(a) In the sim: random reachable lines (half with the tool pointing down,
half with other approaches, turning its pitch and roll along the way) are
planned at the default tolerance (0.1 cm, the Rhino's repeatability), run
count by count on a Rig at the servo rate (schedule + run_schedule through a
RigLine), and the true tool tip (the physics' own, every servo period) is
measured against the line. Figures: the worst deviation of the true tip over
every line (target <= 0.1 cm), the planned joint path's worst deviation, and
the knots each line took (mean and max). A line starts where an arm could be
(whole encoder counts) with its tip 10 to 50 cm from the base axis (beyond
50 cm half a count of the base motor alone moves the tip more than 0.1 cm)
and 5 to 40 cm above the table.

(b) Planning speed, in one run on the same lines: ours (plan_straight_lines,
one batch over all lines, best of a few passes; and straight_line line by
line) against roboticstoolbox-python's ctraj between the two end poses with
as many poses as our plan has knots, then ikine_LM on each pose (warm-started
from the previous solution), line by line as a user would. Target: ours
batched at least 100x faster. What rtb's poses are worth is reported beside
it: ikine_LM knows neither the Rhino's motor limits nor its branches, and
nothing bounds the path between its poses.

    python benchmarks/trajectory.py [--lines 100] [--speed-lines 300] [--rtb-lines 60]
                                    [--picture docs/straight_line.png]
"""
from __future__ import annotations

import argparse
import time
from collections import Counter
from pathlib import Path

import numpy as np

from _results import write_results
from rhino_gym.kinematics import (
    Status, counts_to_joint, inverse_kinematics_batch, joint_to_counts, joint_to_motor,
    to_roboticstoolbox, tool_configuration, tool_pose,
)
from rhino_gym.robots import load_robot
from rhino_gym.trajectory import (
    REPEATABILITY, StraightLine, motor_angle_limits, plan_straight_lines, run_schedule, schedule,
    straight_line, tool_configuration_from,
)

RESULTS = Path(__file__).parent / "results" / "trajectory.json"
PASSES = 3  # timed passes of our batch (the best is kept)
RADIUS = (10.0, 50.0)  # cm from the base axis, both ends
HEIGHT = (5.0, 40.0)  # cm above the table, both ends
LENGTH = (5.0, 30.0)  # cm
EXAMPLE = ((38.0, -18.0, 6.0), (16.0, 22.0, 18.0))  # the picture's line: tool down, roll turning


def _configuration(p: np.ndarray, pitch: np.ndarray, roll: np.ndarray) -> np.ndarray:
    """w at tips p (m, 3) with the tool at `pitch` in the arm's plane (0: pointing down)."""
    radius = np.hypot(p[:, 0], p[:, 1])
    outward = np.column_stack([p[:, 0] / radius, p[:, 1] / radius, np.zeros(len(p))])
    approach = -(np.sin(pitch)[:, None] * outward + np.cos(pitch)[:, None] * [0.0, 0.0, 1.0])
    return tool_configuration_from(p, approach, roll)


def random_lines(robot, rng: np.random.Generator, n: int, approach: str = "down"):
    """n candidate lines (w_start, w_end, q_start): starts at whole counts on the elbow-up
    branch; approach "down" keeps the tool pointing down, "any" starts at a pitch in
    -0.3..1.3 rad and turns it by up to 0.5 rad. Every line turns the roll by up to 1 rad."""
    starts, ends, configurations = [], [], []
    while len(starts) < n:
        m = 4 * n
        radius, azimuth = rng.uniform(*RADIUS, m), rng.uniform(-2.6, 2.6, m)
        p0 = np.column_stack([radius * np.cos(azimuth), radius * np.sin(azimuth),
                              rng.uniform(*HEIGHT, m)])
        pitch0 = np.zeros(m) if approach == "down" else rng.uniform(-0.3, 1.3, m)
        pitch1 = pitch0 if approach == "down" else pitch0 + rng.uniform(-0.5, 0.5, m)
        roll0 = rng.uniform(-3.0, 3.0, m)
        q, status = inverse_kinematics_batch(_configuration(p0, pitch0, roll0), robot, "up")
        ok = status == Status.OK
        q = counts_to_joint(joint_to_counts(np.where(ok[:, None], q, robot.q_home), robot), robot)
        w0 = tool_configuration(q, robot)
        direction = rng.normal(size=(m, 3))
        direction /= np.linalg.norm(direction, axis=1, keepdims=True)
        p1 = w0[:, :3] + rng.uniform(*LENGTH, (m, 1)) * direction
        r1 = np.hypot(p1[:, 0], p1[:, 1])
        w1 = _configuration(p1, pitch1, roll0 + rng.uniform(-1.0, 1.0, m))
        keep = (ok & (p1[:, 2] >= HEIGHT[0]) & (p1[:, 2] <= HEIGHT[1])
                & (r1 >= RADIUS[0]) & (r1 <= RADIUS[1]))
        starts += list(w0[keep])
        ends += list(w1[keep])
        configurations += list(q[keep])
    return np.array(starts[:n]), np.array(ends[:n]), np.array(configurations[:n])


def run_on_rig(rig, plan: StraightLine, robot, rounding: str = "path") -> np.ndarray:
    """Run one plan on the Rig from its start; the true tip at every servo period (t, x, y, z)."""
    from rhino_gym.envs.line import RigLine
    from rhino_gym.sim import Layout

    rig.reset(Layout(plan.q[0]))
    moves = schedule(plan, robot, rounding=rounding)
    report = run_schedule(RigLine(rig, period=robot.servo.period), moves)
    if report.late or report.stopped:
        raise RuntimeError(f"the schedule did not run on time: {report}")
    return np.array(rig.record.tips)


def plan_reachable(robot, rng, n: int, approach: str, tolerance: float):
    """n planned lines of the given approach, and how the others were refused."""
    plans, refused = [], Counter()
    while len(plans) < n:
        w0, w1, q0 = random_lines(robot, rng, 2 * (n - len(plans)), approach)
        for plan, q in zip(plan_straight_lines(w0, w1, robot, tolerance), q0):
            if isinstance(plan, Exception):
                status = getattr(plan, "status", None)
                refused[status.name if status is not None else type(plan).__name__] += 1
            elif np.abs(plan.q[0] - q).max() < 1e-9 and len(plans) < n:
                plans.append(plan)
    return plans, refused


def sim_figures(robot, lines: int, seed: int, tolerance: float) -> dict:
    from rhino_gym.sim import Rig

    rng = np.random.default_rng(seed)
    rig = Rig(robot, record=True)
    rows, refused = [], Counter()
    try:
        for approach in ("down", "any"):
            plans, why = plan_reachable(robot, rng, lines // 2 if approach == "down"
                                        else lines - lines // 2, approach, tolerance)
            refused.update(why)
            for plan in plans:
                tips = run_on_rig(rig, plan, robot)
                _, distance = plan.line.closest(tips[:, 1:])
                _, nearest = plan.line.closest(run_on_rig(rig, plan, robot, "nearest")[:, 1:])
                rows.append((approach, float(distance.max()), plan.deviation, plan.knots,
                             plan.count_resolution, plan.line.length, len(tips),
                             plan.path_tolerance, float(nearest.max())))
    finally:
        rig.close()
    worst = max(r[1] for r in rows)
    knots = np.array([r[3] for r in rows])
    return {
        "lines": len(rows),
        "tolerance_cm": tolerance,
        "path_tolerance_cm": rows[0][7],
        "true_tip_worst_deviation_cm": worst,
        "true_tip_mean_of_worst_per_line_cm": float(np.mean([r[1] for r in rows])),
        "true_tip_worst_tool_down_cm": max(r[1] for r in rows if r[0] == "down"),
        "true_tip_worst_other_approaches_cm": max(r[1] for r in rows if r[0] == "any"),
        "true_tip_worst_rounding_nearest_cm": max(r[8] for r in rows),
        "planned_path_worst_deviation_cm": max(r[2] for r in rows),
        "knots_mean": float(knots.mean()),
        "knots_max": int(knots.max()),
        "count_resolution_worst_cm": max(r[4] for r in rows),
        "line_length_cm": [min(r[5] for r in rows), max(r[5] for r in rows)],
        "servo_periods_measured": int(sum(r[6] for r in rows)),
        "candidates_refused": dict(refused),
    }


def rtb_plan(model, plan: StraightLine, robot) -> tuple[float, bool, np.ndarray]:
    """ctraj with as many poses as our knots, then ikine_LM on each: (seconds, all solved, q)."""
    import roboticstoolbox as rtb
    from spatialmath import SE3

    start = time.perf_counter()
    poses = rtb.ctraj(SE3(tool_pose(plan.q[0], robot), check=False),
                      SE3(tool_pose(plan.q[-1], robot), check=False), plan.knots)
    q, solved, out = robot.q_home, True, []
    for pose in poses:
        solution = model.ikine_LM(pose, q0=q, mask=[1, 1, 1, 1, 1, 0])
        solved &= bool(solution.success)
        q = solution.q
        out.append(q)
    return time.perf_counter() - start, solved, np.array(out)


def speed_figures(robot, speed_lines: int, rtb_lines: int, seed: int, tolerance: float) -> dict:
    rng = np.random.default_rng(seed + 1)
    plans, _ = plan_reachable(robot, rng, speed_lines, "down", tolerance)
    w0 = np.array([p.w[0] for p in plans])
    w1 = np.array([p.w[-1] for p in plans])
    ours = np.inf
    for _ in range(PASSES):
        start = time.perf_counter()
        batch = plan_straight_lines(w0, w1, robot, tolerance)
        ours = min(ours, time.perf_counter() - start)
    assert all(isinstance(p, StraightLine) for p in batch)
    single_count = min(len(plans), rtb_lines)
    start = time.perf_counter()
    for k in range(single_count):
        straight_line(w0[k], w1[k], robot, tolerance)
    single = (time.perf_counter() - start) / single_count

    model = to_roboticstoolbox(robot)
    rtb_seconds, rtb_solved, deviations, in_limits, jumps = 0.0, 0, [], 0, 0
    s = np.linspace(0.0, 1.0, 33)[:, None]
    low, high = motor_angle_limits(robot)
    for plan in plans[:rtb_lines]:
        seconds, solved, q = rtb_plan(model, plan, robot)
        rtb_seconds += seconds
        rtb_solved += solved
        path = q[:-1, None, :] + s[None] * (q[1:] - q[:-1])[:, None, :]
        deviations.append(float(plan.line.closest(tool_pose(path, robot)[..., :3, 3])[1].max()))
        phi = joint_to_motor(q, robot)
        in_limits += bool(np.all((phi >= low) & (phi <= high)))
        jumps += bool(np.abs(np.diff(q, axis=0)).max() > np.pi)
    rtb_rate = rtb_lines / rtb_seconds
    ours_rate = len(plans) / ours
    return {
        "lines": len(plans),
        "knots_mean": float(np.mean([p.knots for p in plans])),
        "ours_batched": {"plans_per_second": ours_rate, "seconds": ours,
                         "how": f"plan_straight_lines on all {len(plans)} lines at once, "
                                f"best of {PASSES} passes"},
        "ours_one_at_a_time": {"plans_per_second": 1.0 / single, "lines": single_count,
                               "how": "straight_line in a loop"},
        "rtb_ctraj_ikine_LM": {"plans_per_second": rtb_rate, "lines": rtb_lines,
                               "solved": int(rtb_solved),
                               "joint_path_median_deviation_cm": float(np.median(deviations)),
                               "lines_with_deviation_over_tolerance": int(
                                   np.sum(np.array(deviations) > tolerance)),
                               "lines_within_motor_limits": int(in_limits),
                               "lines_with_a_joint_jumping_over_pi": int(jumps),
                               "how": "ctraj with as many poses as our knots, then ikine_LM "
                                      "on each pose, warm-started, line by line"},
        "speedup_batched": ours_rate / rtb_rate,
        "speedup_one_at_a_time": (1.0 / single) / rtb_rate,
    }


def picture(robot, path: Path, tolerance: float) -> dict:
    """The example line: top view with knots, deviation along the line, and the cross-section."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rhino_gym.sim import Rig

    start, end = (np.array(p, dtype=float) for p in EXAMPLE)
    q, _ = inverse_kinematics_batch(_configuration(start[None], np.zeros(1), np.zeros(1)),
                                    robot, "up")
    q = counts_to_joint(joint_to_counts(q[0], robot), robot)
    w0 = tool_configuration(q, robot)
    w1 = _configuration(end[None], np.zeros(1), np.array([2.0]))[0]
    plan = straight_line(w0, w1, robot, tolerance)
    rig = Rig(robot, record=True)
    try:
        tips = run_on_rig(rig, plan, robot)
    finally:
        rig.close()
    line = plan.line
    direction = (np.asarray(line.end) - np.asarray(line.start)) / line.length
    u = np.linspace(0.0, 1.0, 4001)
    planned = tool_pose(plan.joint_path(u), robot)[:, :3, 3]
    s_plan, d_plan = line.closest(planned)
    s_true, d_true = line.closest(tips[:, 1:])
    s_knots = plan.u * line.length

    fig = plt.figure(figsize=(12.5, 4.4), dpi=110, layout="constrained")
    grid = fig.add_gridspec(1, 3, width_ratios=[1.0, 1.6, 1.0])
    top = fig.add_subplot(grid[0])
    top.plot(*np.array([line.start, line.end])[:, :2].T, color="0.6", lw=6, alpha=0.4,
             solid_capstyle="round", label="planned line")
    top.plot(tips[:, 1], tips[:, 2], color="C3", lw=1.2, label="true tip (sim)")
    top.plot(plan.w[:, 0], plan.w[:, 1], "o", ms=4, color="C0", label=f"{plan.knots} knots")
    top.annotate("start", line.start[:2], (4, -2), textcoords="offset points", fontsize=8)
    top.annotate("end", line.end[:2], (4, 2), textcoords="offset points", fontsize=8)
    top.plot(0, 0, "k+", ms=10)
    top.annotate("base axis", (0, 0), (2, -3), fontsize=8)
    top.set_aspect("equal")
    top.set_xlabel("x (cm)")
    top.set_ylabel("y (cm)")
    top.set_title("seen from above", fontsize=10)
    top.legend(fontsize=8, loc="upper right")

    along = fig.add_subplot(grid[1])
    along.axhline(tolerance, color="k", lw=1, ls="--")
    along.text(line.length, tolerance, f"tolerance {tolerance:g} cm ", ha="right", va="bottom",
               fontsize=8)
    along.axhline(plan.path_tolerance, color="0.4", lw=0.8, ls=":")
    along.text(line.length, plan.path_tolerance, f"joint path's share {plan.path_tolerance:g} cm ",
               ha="right", va="bottom", fontsize=8, color="0.3")
    along.plot(s_true, d_true, ".", ms=2.5, color="C3", label="true tip, every servo period")
    along.plot(s_plan, d_plan, color="C0", lw=1.3, label="planned joint path (forward kinematics)")
    for s_knot in s_knots:
        along.axvline(s_knot, color="C0", lw=0.5, alpha=0.35)
    along.set_xlim(0, line.length)
    along.set_ylim(0, 1.35 * tolerance)
    along.set_xlabel("distance along the line (cm); vertical lines: knots")
    along.set_ylabel("distance from the line (cm)")
    along.set_title(f"deviation along the {line.length:.1f} cm line", fontsize=10)
    along.legend(fontsize=8, loc="upper left")

    # the cross-section: offsets from the line in two directions across it
    across1 = np.cross(direction, [0.0, 0.0, 1.0])
    across1 /= np.linalg.norm(across1)
    across2 = np.cross(direction, across1)
    offset = tips[:, 1:] - np.asarray(line.start)
    section = fig.add_subplot(grid[2])
    circle = np.linspace(0, 2 * np.pi, 200)
    section.plot(tolerance * np.cos(circle), tolerance * np.sin(circle), "k--", lw=1,
                 label="tolerance")
    section.plot(plan.path_tolerance * np.cos(circle), plan.path_tolerance * np.sin(circle),
                 ":", color="0.4", lw=0.8, label="joint path's share")
    offset_plan = planned - np.asarray(line.start)
    section.plot(offset_plan @ across1, offset_plan @ across2, color="C0", lw=1,
                 label="planned joint path")
    section.plot(offset @ across1, offset @ across2, ".", ms=2.5, color="C3", label="true tip")
    section.legend(fontsize=7, loc="lower left", ncol=2, handlelength=1.5)
    section.set_aspect("equal")
    limit = 1.2 * tolerance
    section.set_xlim(-limit, limit)
    section.set_ylim(-1.5 * limit, limit)
    section.set_xlabel("across the line, level (cm)")
    section.set_ylabel("across the line, up (cm)")
    section.set_title("looking along the line: the tube around it", fontsize=10)
    fig.suptitle(f"Straight line from ({', '.join(f'{v:.0f}' for v in line.start)}) to "
                 f"({', '.join(f'{v:.0f}' for v in line.end)}) cm, tool pointing down, roll "
                 f"turning 2 rad: worst "
                 f"true-tip deviation {d_true.max():.3f} cm, planned {plan.deviation:.3f} cm",
                 fontsize=11)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    print(f"picture written to {path}")
    return {"path": str(path), "knots": plan.knots, "length_cm": line.length,
            "true_tip_worst_deviation_cm": float(d_true.max()),
            "planned_deviation_cm": plan.deviation}


def run(lines: int = 100, speed_lines: int = 300, rtb_lines: int = 60, seed: int = 0,
        tolerance: float = REPEATABILITY, out: Path = RESULTS, picture_path: Path | None = None,
        sim: bool = True) -> dict:
    """Both parts (sim=False skips the sim), the picture if asked; the figures, also in `out`."""
    robot = load_robot()
    result: dict = {"tolerance_cm": tolerance}
    if sim:
        result["sim"] = sim_figures(robot, lines, seed, tolerance)
        s = result["sim"]
        print(f"(a) {s['lines']} random reachable lines run on a Rig at the servo rate "
              f"({s['servo_periods_measured']} periods):")
        print(f"    true tip's worst deviation {s['true_tip_worst_deviation_cm']:.4f} cm "
              f"(tool down {s['true_tip_worst_tool_down_cm']:.4f}, other approaches "
              f"{s['true_tip_worst_other_approaches_cm']:.4f}; target <= {tolerance} cm)")
        print(f"    (each motor rounded on its own instead: "
              f"{s['true_tip_worst_rounding_nearest_cm']:.4f} cm)")
        print(f"    planned joint path's worst {s['planned_path_worst_deviation_cm']:.4f} cm; "
              f"knots mean {s['knots_mean']:.1f}, max {s['knots_max']}")
    result["speed"] = speed_figures(robot, speed_lines, rtb_lines, seed, tolerance)
    v = result["speed"]
    print(f"(b) planning {v['lines']} lines (mean {v['knots_mean']:.1f} knots):")
    print(f"    ours, batched:     {v['ours_batched']['plans_per_second']:10.0f} plans/s")
    print(f"    ours, one by one:  {v['ours_one_at_a_time']['plans_per_second']:10.0f} plans/s")
    theirs = v["rtb_ctraj_ikine_LM"]
    print(f"    ctraj + ikine_LM:  {theirs['plans_per_second']:10.1f} plans/s "
          f"({theirs['solved']}/{theirs['lines']} solved; {theirs['lines_within_motor_limits']} "
          f"within the motor limits, {theirs['lines_with_a_joint_jumping_over_pi']} with a joint "
          f"jumping over pi, {theirs['lines_with_deviation_over_tolerance']} deviating over "
          f"{tolerance} cm between poses)")
    print(f"    batched is {v['speedup_batched']:,.0f}x, one by one "
          f"{v['speedup_one_at_a_time']:,.1f}x ctraj + ikine_LM (target >= 100x)")
    result["targets_met"] = {
        "true_tip_within_tolerance": (result["sim"]["true_tip_worst_deviation_cm"] <= tolerance
                                      if sim else None),
        "at_least_100x_ctraj_ikine_LM": v["speedup_batched"] >= 100,
    }
    if picture_path is not None:
        result["picture"] = picture(robot, Path(picture_path), tolerance)
    return write_results(result, out)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lines", type=int, default=100)
    parser.add_argument("--speed-lines", type=int, default=300)
    parser.add_argument("--rtb-lines", type=int, default=60)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--tolerance", type=float, default=REPEATABILITY)
    parser.add_argument("--picture", type=Path, default=None)
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    return run(args.lines, args.speed_lines, args.rtb_lines, args.seed, args.tolerance, args.out,
               args.picture)


if __name__ == "__main__":
    main()
