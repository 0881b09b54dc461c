"""The `rhino-gym` command line: `rhino-gym demo`, `rhino-gym status`."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import gymnasium

import rhino_gym  # noqa: F401  (registers the envs)
from rhino_gym.render import save_gif


class RecordingLine:
    """An EnvLine that prints the status line and keeps a frame every few steps."""

    def __init__(self, env: gymnasium.Env, every: int, quiet: bool = False) -> None:
        from rhino_gym.envs.line import EnvLine

        self.line = EnvLine(env)
        self.env = env
        self.every = every
        self.quiet = quiet
        self.frames = [env.render()]

    @property
    def info(self) -> dict:
        return self.line.info

    def send(self, commands: str) -> bytes:
        reply = self.line.send(commands)
        if self.line.steps % self.every == 0:
            self.frames.append(self.env.render())
            if not self.quiet:
                print(self.line.info["status"], flush=True)
        return reply

    def wait(self, seconds: float) -> None:
        period = self.env.unwrapped.control_period
        for _ in range(max(1, round(seconds / period))):
            if self.line.done:
                return
            self.send("")


def demo(seed: int, out: Path, every: int, quiet: bool = False) -> Path:
    """Run the HOME reference solution headless and save a GIF of it."""
    from rhino_gym.projects.home.solution import home

    env = gymnasium.make("RhinoGym/Home-v0", render_mode="rgb_array")
    env.reset(seed=seed)
    line = RecordingLine(env, every, quiet)
    home(line)
    line.frames.append(env.render())
    info = line.info
    env.close()
    path = save_gif(line.frames, out, fps=10)
    verdict = "homed" if info.get("is_success") else "NOT homed"
    print(f"HOME seed {seed}: {verdict} in {info.get('time', 0):.2f} s of sim time "
          f"({line.line.steps} steps)")
    print(f"GIF of the run: {path.resolve()}")
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="rhino-gym", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    d = sub.add_parser("demo", help="run the HOME reference solution and save a GIF")
    d.add_argument("--seed", type=int, default=7)
    d.add_argument("--out", type=Path, default=Path("out/home_demo.gif"))
    d.add_argument("--every", type=int, default=4, help="keep a frame every N steps")
    d.add_argument("--quiet", action="store_true", help="do not print the status line")
    args = parser.parse_args(argv)
    if args.command == "demo":
        path = demo(args.seed, args.out, args.every, args.quiet)
        return 0 if path.exists() else 1
    return 2


if __name__ == "__main__":
    sys.exit(main())
