"""THREAD starter: read the job on stdin, then thread the rod through each opening (README.md)."""
import os
import sys

from rhino_gym.client import RhinoClient


def main():
    port = sys.argv[1] if len(sys.argv) > 1 else os.environ["RHINO_PORT"]
    job = [line.split() for line in sys.stdin.read().splitlines() if line.strip()]
    with RhinoClient(port) as rhino:
        print(rhino.env_command("~TIME"))  # the sim clock; ~WAIT ms lets it pass
        for words in job:
            pass  # rod, hole, standoff, depth, start, then each opening: straight lines here


if __name__ == "__main__":
    main()
