"""IMAGE (chapter 8): binary vision on the overhead camera: label regions, find the blocks and
their moments, calibrate a knocked camera from marks, and put the blocks on the table."""
from rhino_gym.grading.project import Project
from rhino_gym.projects.image.checker import RUBRIC, check

PROJECT = Project("image", "functions", RUBRIC, time_limit=60.0, check=check)
