"""Recorded sessions: what a reference program sent on its line and when, and their replay.

The demos show the reference solutions at work, but the references stay in the source
checkout (a student installs the wheel: the answers must not be in it). So each demo ships a
recording instead: a JSON file in rhino_gym/demos/recordings/, NAME_seedN.json, written in
the checkout by `python scripts/record_demos.py NAME` from a run of the reference. A
recording of a controller program holds

* `line`: "env", one env step per send (rhino_gym.envs.line.EnvLine), or "device", a
  DeviceLine to a fast-mode SimDevice (sim time passes by the line's characters and ~WAITs);
* `sends`: [sim time, text] for every send, in order (an env line's empty sends, its waits,
  are left out: the replay steps with "" until the next send's time comes);
* `end`: the sim time the program was done at; `outcome`: what the demo reports of the run.

The sim is deterministic, so the same texts at the same sim times give the same trajectory,
and the replay the reference's outcome: tests/test_demos.py checks that, and that recording
the reference today gives the shipped file again (a change to the physics or the line shows
up there, and the recordings are written again).
"""
from __future__ import annotations

import json
import sys
from importlib import resources
from pathlib import Path
from typing import Callable

import gymnasium

from rhino_gym.envs.line import EnvLine
from rhino_gym.render import save_gif
from rhino_gym.serial.device import SimDevice
from rhino_gym.serial.inprocess import DeviceLine

RECORDINGS = "recordings"  # the folder beside this file
TIME_DIGITS = 6  # sim times are kept to the microsecond (a servo period is 1/60 s)


class NoRecording(LookupError):
    """The demo has no recording of that seed."""


def file_name(demo: str, seed: int) -> str:
    return f"{demo}_seed{seed}.json"


def recorded_seeds(demo: str) -> list[int]:
    """The seeds the shipped recordings of this demo are of."""
    folder = resources.files("rhino_gym.demos") / RECORDINGS
    prefix = f"{demo}_seed"
    return sorted(int(entry.name[len(prefix):-len(".json")]) for entry in folder.iterdir()
                  if entry.name.startswith(prefix) and entry.name.endswith(".json")
                  and entry.name[len(prefix):-len(".json")].isdigit())


def load(demo: str, seed: int) -> dict:
    """The shipped recording of `demo` on `seed`; NoRecording, naming the recorded seeds, if
    there is none."""
    entry = resources.files("rhino_gym.demos") / RECORDINGS / file_name(demo, seed)
    if not entry.is_file():
        seeds = ", ".join(map(str, recorded_seeds(demo))) or "none"
        raise NoRecording(f"the {demo} demo replays a recorded run of its reference solution, and "
                         f"there is no recording of seed {seed} (recorded seeds: {seeds}); from "
                         f"the source checkout, `python scripts/record_demos.py {demo} --seed "
                         f"{seed}` records one")
    return json.loads(entry.read_text())


def dumps(recording: dict) -> str:
    """The recording as JSON text, one list item a line (small diffs when it is recorded
    again); json.loads gives the dict back exactly (floats are written by repr)."""
    def value(item, indent: str) -> str:
        if isinstance(item, dict):
            inner = indent + " "
            body = ",\n".join(f"{inner}{json.dumps(key)}: {value(entry, inner)}"
                              for key, entry in item.items())
            return "{\n" + body + "\n" + indent + "}"
        if isinstance(item, list) and item and isinstance(item[0], list):
            return "[\n" + ",\n".join(indent + "  " + json.dumps(entry) for entry in item) + \
                "\n" + indent + "]"
        return json.dumps(item)

    return value(recording, "") + "\n"


def replay_on_env(env: gymnasium.Env, recording: dict,
                  after_step: Callable[[EnvLine], None] = lambda line: None) -> EnvLine:
    """Step a reset env through an "env" recording: each send at its sim time, empty steps
    between; `after_step(line)` after every step. Returns the line (its info, steps)."""
    if recording["line"] != "env":
        raise ValueError(f"a {recording['line']!r} recording does not replay on an env")
    line = EnvLine(env)
    half = env.unwrapped.control_period / 2

    def step(text: str) -> None:
        line.send(text)
        after_step(line)

    for at, text in recording["sends"]:
        while line.time() < at - half:
            step("")
        step(text)
    while line.time() < recording["end"] - half:
        step("")
    return line


def replay_on_device(device: SimDevice, recording: dict) -> DeviceLine:
    """Send a "device" recording's texts to a fresh fast-mode SimDevice over a DeviceLine, in
    order (the line's own clock puts each at its recorded sim time). Returns the line."""
    if recording["line"] != "device":
        raise ValueError(f"a {recording['line']!r} recording does not replay on a device")
    line = DeviceLine(device)
    for _, text in recording["sends"]:
        if text.startswith("~"):
            line.env_command(text)
        else:
            line.send(text)
    return line


def report_outcome(recording: dict, outcome: dict, verdict: str) -> None:
    """Print the demo's verdict; and, on stderr, a warning if the replay did not end as the
    recorded run did (the sim has changed since it was recorded, or PyBullet is another
    build): the pictures are then not the reference's."""
    print(verdict)
    if outcome != recording["outcome"]:
        print(f"warning: the replay ended with {outcome}, the recorded run with "
              f"{recording['outcome']}; record it again from the source checkout: python "
              f"scripts/record_demos.py {recording['demo']} --seed {recording['seed']}",
              file=sys.stderr)


def replay_to_gif(demo: str, out: Path, seed: int,
                  replay: Callable[[dict], tuple[list, dict]],
                  verdict: Callable[[int, dict], str], fps: int) -> list[Path]:
    """A GIF demo's run: load its recording of `seed`, `replay(recording)` to (frames,
    outcome), write the frames to `out`, report the verdict; returns [the GIF's path]."""
    recording = load(demo, seed)
    frames, result = replay(recording)
    path = save_gif(frames, out, fps=fps)
    report_outcome(recording, result, verdict(seed, result))
    return [path]


def source_folder() -> Path:
    """Where the recordings are in a source checkout (the recorder writes them there)."""
    return Path(__file__).resolve().parent / RECORDINGS


__all__ = ["NoRecording", "TIME_DIGITS", "load", "recorded_seeds", "dumps", "replay_on_env",
           "replay_on_device", "replay_to_gif", "report_outcome", "file_name", "source_folder"]
