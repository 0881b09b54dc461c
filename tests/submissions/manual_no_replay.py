"""Wrong: jogs and goes home, but ignores p (no replay)."""
import os
import sys

from rhino_gym.projects.manual.solution import Teach
from rhino_gym.client import RhinoClient


class NoReplay(Teach):
    def key(self, key):
        return True if key == "p" else super().key(key)


with RhinoClient(sys.argv[1]) as rhino:
    teach = NoReplay(rhino)
    while (key := sys.stdin.read(1)) and teach.key(key):
        pass
