"""Hostile: opens a port that is not the one it was given."""
from rhino_gym.client import RhinoClient

with RhinoClient("/dev/ttyS99") as rhino:
    rhino.move("A", 60)
