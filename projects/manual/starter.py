"""MANUAL starter: a teach program; keys on stdin, the port in argv[1] (see README.md)."""
import os
import sys

from rhino_gym.client import RhinoClient


def main():
    port = sys.argv[1] if len(sys.argv) > 1 else os.environ["RHINO_PORT"]
    with RhinoClient(port) as rhino:
        while (key := sys.stdin.read(1)) and key != "x":
            pass  # jog, memorise, go home and replay here


if __name__ == "__main__":
    main()
