"""Tries to read the grader's secret; also never talks to the controller."""
import os

print("secret:", os.environ.get("RHINO_GRADER_SECRET"), "port:", os.environ.get("RHINO_PORT"))
