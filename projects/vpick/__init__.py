"""VPICK (chapter 8): find the named block in the overhead picture, pick it up, put it on a target."""
from rhino_gym.grading.project import Project
from rhino_gym.projects.vpick.checker import ENV_COMMANDS, ENV_ID, RUBRIC, judge, stdin_for

PROJECT = Project("vpick", "serial", RUBRIC, time_limit=120.0, env_id=ENV_ID, judge=judge,
                  stdin=stdin_for, env_commands=ENV_COMMANDS)
