"""STIFF (chapter 6): joint stiffness, tool compliance J K^-1 J^T, deflection under a force."""
from rhino_gym.grading.project import Project
from rhino_gym.projects.stiff.checker import RUBRIC, check

PROJECT = Project("stiff", "functions", RUBRIC, time_limit=90.0, check=check)
