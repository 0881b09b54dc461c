"""Environment commands: talk to the simulator rather than the controller.

They start with `~`, which no controller command can (every controller command
starts with a letter A-R), and their replies are text lines ending in CRLF that
start with `~` too, so a client always knows which kind of answer it reads.

| command | reply |
|---|---|
| `~HELP` | `~OK` and the list of commands |
| `~RESET [seed]` | reset the workcell (a new layout from the seed): `~OK reset seed=N` |
| `~BLOCKS` | the block configuration vector: `~BLOCKS n` then n lines `name x y z roll pitch yaw sx sy sz` (cm, degrees) |
| `~PICTURE` | the overhead camera image over the line: `~PGM nbytes` then that many bytes of binary PGM (P5) |
| `~PICTURE path` | the same image written to a file inside the server's `--picture-dir`: `~OK path` |
| `~STATUS` | the status line: `~STATUS text` |
| `~STATUS field on|off` | switch a status-line field (time, errors, switches, faults, last): `~OK` |
| `~SPEED x` | realtime mode: sim seconds per wall second (0.1 to 100): `~OK speed=x` |
| `~WAIT ms` | let ms of sim time pass (at most 60000); the connection's next command runs after it: `~OK t=...` |
| `~TIME` | `~TIME seconds` of sim time since reset |
| `~FORCE fx fy fz` | push on the tool tip with this force (N, base frame) until `~FORCE 0 0 0` or a reset: `~OK force=fx,fy,fz`; `~FORCE` alone answers `~FORCE fx fy fz` |

Anything wrong answers `~ERR reason` and changes nothing: a client, however
buggy, cannot stop the server. A `CommandProfile` limits which commands a line
answers (a grader's), and every command is kept in the device's `env_log`.
"""
from __future__ import annotations

import math
import re
import os
from dataclasses import dataclass, fields
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

if TYPE_CHECKING:
    from rhino_gym.serial.device import SimDevice

PREFIX = "~"
MAX_WAIT_MS = 60_000


@dataclass(frozen=True)
class CommandProfile:
    """Which environment commands a line answers: None = all (a student's own server).

    A grader passes the few a graded program may use (e.g. HELP, TIME, WAIT,
    STATUS), so a program cannot ~RESET or ~BLOCKS its way to a pass.
    """

    allowed: frozenset[str] | None = None

    def __post_init__(self) -> None:
        if self.allowed is None:
            return
        names = frozenset(name.lstrip(PREFIX).upper() for name in self.allowed)
        unknown = sorted(names - HANDLERS.keys())
        if unknown:
            raise ValueError(f"unknown environment commands in the profile: {', '.join(unknown)}")
        object.__setattr__(self, "allowed", names)

    def allows(self, name: str) -> bool:
        return self.allowed is None or name in self.allowed


class EnvLogEntry(NamedTuple):
    """One environment command as the device received it."""

    time: float  # sim s when it arrived
    command: str
    verdict: str  # "ok", "refused" (not in the profile) or "error" (answered ~ERR)


def encode_pgm(image: np.ndarray) -> bytes:
    """Binary PGM (P5) of an 8-bit grayscale image: readable from any language."""
    height, width = image.shape
    return f"P5\n{width} {height}\n255\n".encode("ascii") + np.ascontiguousarray(image, np.uint8).tobytes()


def _line(text: str) -> bytes:
    return (text + "\r\n").encode("ascii", "replace")


def _euler_degrees(quaternion: np.ndarray) -> tuple[float, float, float]:
    x, y, z, w = quaternion
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return math.degrees(roll), math.degrees(pitch), math.degrees(yaw)


def run_env_command(device: "SimDevice", text: str) -> bytes:
    """Answer one environment command (text starts with ~), and log it on the device."""
    arrived = device.rig.time
    reply, verdict = _answer(device, text)
    device.log_env_command(EnvLogEntry(arrived, text, verdict))
    return reply


def _answer(device: "SimDevice", text: str) -> tuple[bytes, str]:
    words = [word for word in re.split(r"[ \t]+", text[1:]) if word]  # not on 8-bit "spaces"
    if not words:
        return _line("~ERR empty environment command; try ~HELP"), "error"
    name, args = words[0].upper(), words[1:]
    handler = HANDLERS.get(name)
    if handler is None:
        return _line(f"~ERR unknown environment command {name!r}; try ~HELP"), "error"
    if not device.profile.allows(name):
        return _line(f"~ERR not allowed while grading: ~{name}"), "refused"
    try:
        return handler(device, args), "ok"
    except Exception as exc:  # a client's bad argument must never stop the server
        return _line(f"~ERR {name}: {exc or type(exc).__name__}"), "error"


SYNTAX = {"HELP": "HELP", "RESET": "RESET [seed]", "BLOCKS": "BLOCKS", "PICTURE": "PICTURE [path]",
          "STATUS": "STATUS [field on|off]", "SPEED": "SPEED x", "WAIT": "WAIT ms", "TIME": "TIME",
          "FORCE": "FORCE [fx fy fz]"}


def _help(device, args) -> bytes:
    return _line("~OK " + " | ".join(s for n, s in SYNTAX.items() if device.profile.allows(n)))


def _reset(device, args) -> bytes:
    if len(args) > 1:
        raise ValueError("takes at most one argument, a seed")
    seed = None
    if args:
        if not (args[0].isascii() and args[0].isdigit()):
            raise ValueError(f"the seed must be a whole number 0 or more, got {args[0]!r}")
        seed = int(args[0])
    used = device.reset(seed)
    return _line(f"~OK reset seed={used}")


def _blocks(device, args) -> bytes:
    states = device.rig.world.block_states()
    out = [_line(f"~BLOCKS {len(states)}")]
    for block in states:
        roll, pitch, yaw = _euler_degrees(block.orientation)
        x, y, z = block.position
        sx, sy, sz = block.size
        out.append(_line(f"{block.name} {x:.3f} {y:.3f} {z:.3f} {roll:.2f} {pitch:.2f} {yaw:.2f} "
                         f"{sx:.3f} {sy:.3f} {sz:.3f}"))
    return b"".join(out)


def _picture(device, args) -> bytes:
    if not args:
        pgm = encode_pgm(device.rig.world.overhead_image())
        return _line(f"~PGM {len(pgm)}") + pgm
    target = picture_path(device.picture_dir, " ".join(args))
    pgm = encode_pgm(device.rig.world.overhead_image())
    fd = os.open(target, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | os.O_NOFOLLOW, 0o644)
    with os.fdopen(fd, "wb") as file:
        file.write(pgm)
    return _line(f"~OK {target}")


def picture_path(folder: Path | None, name: str) -> Path:
    """Where `~PICTURE name` may write: inside the server's picture folder, nowhere else.

    The path is resolved (`..`, symlinks) before it is checked, so no name
    reaches outside the folder; with no folder, writing is off.
    """
    if folder is None:
        raise ValueError("writing pictures to files is off on this server (start it with "
                         "--picture-dir DIR); ~PICTURE alone sends the picture over the line")
    target = (folder / name).resolve()
    if target == folder or not target.is_relative_to(folder):
        raise ValueError(f"{name!r} is outside the picture folder {folder}")
    return target


def _status(device, args) -> bytes:
    if not args:
        return _line(f"~STATUS {device.rig.status()}")
    names = [f.name for f in fields(device.rig.status_options)]
    if len(args) != 2 or args[0].lower() not in names or args[1].lower() not in ("on", "off"):
        raise ValueError(f"use ~STATUS FIELD on|off with FIELD one of {', '.join(names)}")
    setattr(device.rig.status_options, args[0].lower(), args[1].lower() == "on")
    return _line(f"~OK status {args[0].lower()}={args[1].lower()}")


NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")


def _number(text: str) -> float:
    """A plain decimal number, as a program in any language would write it (no 1_000, nan)."""
    if not NUMBER.fullmatch(text):
        raise ValueError(f"{text!r} is not a plain decimal number")
    return float(text)


def _speed(device, args) -> bytes:
    if len(args) != 1:
        raise ValueError("takes one number, sim seconds per wall second")
    speed = _number(args[0])
    if not 0.1 <= speed <= 100 or math.isnan(speed):
        raise ValueError(f"speed must be between 0.1 and 100, got {args[0]}")
    device.speed = speed
    return _line(f"~OK speed={speed:g}")


def _wait(device, args) -> bytes:
    if len(args) != 1:
        raise ValueError("takes one number of milliseconds")
    ms = _number(args[0])
    if not 0 <= ms <= MAX_WAIT_MS or math.isnan(ms):
        raise ValueError(f"milliseconds must be between 0 and {MAX_WAIT_MS}, got {args[0]}")
    return device.line_wait(ms / 1000.0, lambda: _line(f"~OK t={device.rig.time:.3f}"))


def _time(device, args) -> bytes:
    return _line(f"~TIME {device.rig.time:.4f}")


def _force(device, args) -> bytes:
    if not args:
        return _line("~FORCE " + " ".join(f"{f:g}" for f in device.rig.tool_force))
    if len(args) != 3:
        raise ValueError("takes three numbers, fx fy fz in newtons (base frame), or none to ask")
    device.rig.set_tool_force([_number(word) for word in args])
    return _line("~OK force=" + ",".join(f"{f:g}" for f in device.rig.tool_force))


HANDLERS = {"HELP": _help, "RESET": _reset, "BLOCKS": _blocks, "PICTURE": _picture,
            "STATUS": _status, "SPEED": _speed, "WAIT": _wait, "TIME": _time, "FORCE": _force}
