"""Record the demos' sessions from the reference solutions (in the source checkout only).

    python scripts/record_demos.py                  # every demo, at the seed the docs show
    python scripts/record_demos.py home --seed 3    # one demo, another seed
    python scripts/record_demos.py --check          # record again and compare, write nothing

Each demo (rhino_gym/demos/) replays a recording instead of running its reference, because
the references (projects/*/reference) are not in the wheel. This runs a reference on the
demo's own env or device, as the demo will replay it, keeps every text it sent with the sim
time it was sent at (or, for TORQUE, every torque its controllers gave), and writes the
recording into rhino_gym/demos/recordings/ (see rhino_gym.demos.recording). It lives here,
outside the package, because it imports the references.
"""
from __future__ import annotations

import argparse
import json
import sys

import rhino_gym  # noqa: F401  (registers the envs)
from rhino_gym.demos import DEMOS, home, pick, thread, torque
from rhino_gym.demos.recording import TIME_DIGITS, dumps, file_name, load, source_folder
from rhino_gym.envs.line import EnvLine
from rhino_gym.serial.inprocess import DeviceLine
from rhino_gym.sim import TorqueArm


class RecordingEnvLine(EnvLine):
    """An EnvLine that keeps [sim time, text] of every send with commands in it."""

    def __init__(self, env) -> None:
        super().__init__(env)
        self.sends: list[list] = []

    def send(self, commands: str) -> bytes:
        if commands:
            self.sends.append([round(self.time(), TIME_DIGITS), commands])
        return super().send(commands)


class RecordingDeviceLine(DeviceLine):
    """A DeviceLine that keeps [sim time, text] of every line it hands the device."""

    def __init__(self, device) -> None:
        super().__init__(device)
        self.sends: list[list] = []

    def _exchange(self, text: str) -> bytes:
        self.sends.append([round(self.device.rig.time, TIME_DIGITS), text])
        return super()._exchange(text)


def session(demo: str, seed: int, env: str, line: str, sends: list, end: float,
            outcome: dict) -> dict:
    return {"demo": demo, "seed": seed, "env": env, "line": line,
            "program": f"projects/{demo}/reference/solution.py", "end": round(end, TIME_DIGITS),
            "outcome": outcome, "sends": sends}


def record_home(seed: int) -> dict:
    from rhino_gym.projects.home.reference.solution import home as solve

    env = home.make_env()
    try:
        env.reset(seed=seed)
        line = RecordingEnvLine(env)
        solve(line)
        return session("home", seed, home.ENV, "env", line.sends, line.time(), home.outcome(line))
    finally:
        env.close()


def record_pick(seed: int) -> dict:
    from rhino_gym.projects.pick.checker import job
    from rhino_gym.projects.pick.reference.solution import pick as solve

    env = pick.make_env()
    try:
        env.reset(seed=seed)
        line = RecordingEnvLine(env)
        solve(line, job(seed)[0])
        return session("pick", seed, pick.ENV, "env", line.sends, line.time(), pick.outcome(line))
    finally:
        env.close()


def record_thread(seed: int) -> dict:
    from rhino_gym.projects.thread.checker import job
    from rhino_gym.projects.thread.reference.solution import thread as solve

    device = thread.make_device(seed)
    try:
        line = RecordingDeviceLine(device)
        solve(line, job(seed)[0])
        line.wait(1.0)  # the demo shows a second more: the rod through the last opening
        return session("thread", seed, thread.ENV, "device", line.sends, device.rig.time,
                       thread.outcome(device.judge))
    finally:
        device.close()


def record_torque(seed: int) -> dict:
    from rhino_gym.projects.torque.reference import solution

    if seed != DEMOS["torque"].seed:
        raise ValueError(f"the torque demo's start and goal are fixed: its one seed is "
                         f"{DEMOS['torque'].seed}, not {seed}")
    path = torque.reference_path()
    targets = {"pid": lambda t: (torque.GOAL,), "pd_gravity": lambda t: (torque.GOAL,),
               "computed_torque": lambda t: (path.position(t), path.velocity(t),
                                             path.acceleration(t))}
    torques: dict[str, list] = {}
    runs = {}
    arm = TorqueArm(torque.ROBOT)
    try:
        for name in torque.CONTROLLERS:  # on one arm, in the replay's order
            solution.start(name)
            controller, target, given = getattr(solution, name), targets[name], []

            def torque_at(step, t, q, qd):
                tau = [float(v) for v in controller(t, q, qd, *target(t))]
                given.append(tau)
                return tau

            runs[name] = torque.drive(arm, torque_at)
            torques[name] = given
    finally:
        arm.close()
    return {"demo": "torque", "seed": seed, "robot": torque.ROBOT,
            "program": "projects/torque/reference/solution.py", "period": torque.PERIOD,
            "seconds": torque.SECONDS, "outcome": torque.outcome(runs), "torques": torques}


RECORDERS = {"home": record_home, "pick": record_pick, "thread": record_thread,
             "torque": record_torque}


def record(demo: str, seed: int) -> dict:
    """A fresh recording of `demo`'s reference on `seed`, as the recording file would hold
    it (through JSON: what load() would give back)."""
    return json.loads(dumps(RECORDERS[demo](seed)))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("demos", nargs="*", metavar="DEMO",
                        help=f"which: {', '.join(DEMOS)} (default: all)")
    parser.add_argument("--seed", type=int, help="the seed (default: each demo's own)")
    parser.add_argument("--check", action="store_true", help="compare with the shipped "
                        "recordings instead of writing them")
    args = parser.parse_args(argv)
    unknown = [name for name in args.demos if name not in DEMOS]
    if unknown:
        parser.error(f"no demo {', '.join(unknown)}: the demos are {', '.join(DEMOS)}")
    differ = 0
    for name in args.demos or list(DEMOS):
        seed = DEMOS[name].seed if args.seed is None else args.seed
        fresh = record(name, seed)
        path = source_folder() / file_name(name, seed)
        if args.check:
            same = path.is_file() and load(name, seed) == fresh
            differ += not same
            print(f"{path}: {'as recorded' if same else 'DIFFERS from a recording made now'}")
            continue
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(dumps(fresh))
        size = (f"{len(fresh['sends'])} sends" if "sends" in fresh else
                f"{sum(map(len, fresh['torques'].values()))} torques")
        print(f"{path}: {size}, outcome {fresh['outcome']}")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
