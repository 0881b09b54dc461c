"""Grading: test results, scores and feedback, in Gradescope's results.json format."""
from rhino_gym.grading.report import Report, TestResult, load_submission

__all__ = ["Report", "TestResult", "load_submission"]
