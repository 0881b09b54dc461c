"""VPICK starter: read the job, take the picture, then calibrate, locate, pick and place (README.md)."""
import os
import sys

from rhino_gym.client import RhinoClient


def read_job(text):
    """The job as {key: [words]} ('size' and 'mark' lines as lists of them)."""
    job = {"size": [], "mark": []}
    for line in text.splitlines():
        words = line.split()
        if not words or words[0].startswith("#"):
            continue
        if words[0] in ("size", "mark"):
            job[words[0]].append(words[1:])
        else:
            job[words[0]] = words[1:]
    return job


def calibrate(image, job):
    """Pixels to table (x, y), from the marks in the picture."""
    raise NotImplementedError


def locate(image, calibration, job):
    """Where the named block is (x, y, cm) and the angle to close the fingers across."""
    raise NotImplementedError


def pick_and_place(rhino, where, job):
    """Over the block, down, close (detect the stall, AX), up; over the target, down, open, up."""
    raise NotImplementedError


def main():
    port = sys.argv[1] if len(sys.argv) > 1 else os.environ["RHINO_PORT"]
    job = read_job(sys.stdin.read())
    with RhinoClient(port) as rhino:
        image = rhino.picture()  # height x width uint8; row 0 at the top, up is +x
        calibration = calibrate(image, job)
        pick_and_place(rhino, locate(image, calibration, job), job)


if __name__ == "__main__":
    main()
