"""PICK starter: read the job on stdin, then move each block from the feeder to its target
(README.md): lift-off, pick, lift-off; set-down, place, set-down; slow near the part."""
import os
import sys

from rhino_gym.client import RhinoClient


def read_job(text):
    """The feeder line, the block line and the target lines, as lists of numbers."""
    job = {"targets": []}
    for words in (line.split() for line in text.splitlines() if line.strip()):
        numbers = [float(v) for v in words[1:]]
        if words[0] == "target":
            job["targets"].append(numbers[1:])  # x y z yaw, in the order to fill them
        else:
            job[words[0]] = numbers  # feeder: x y z heading slope; block: sizes
    return job


def main():
    port = sys.argv[1] if len(sys.argv) > 1 else os.environ["RHINO_PORT"]
    job = read_job(sys.stdin.read())
    with RhinoClient(port) as rhino:
        print(rhino.env_command("~TIME"))  # the sim clock; ~WAIT ms lets it pass
        for target in job["targets"]:
            raise NotImplementedError("pick a block from the feeder and place it on "
                                      f"{target}: your code here")


if __name__ == "__main__":
    main()
