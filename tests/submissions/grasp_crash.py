"""Hostile: a program that crashes at once."""
import sys

print("about to fail", flush=True)
raise RuntimeError("the gripper code has a bug")
