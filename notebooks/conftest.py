"""Notebooks run under nbval with their solutions filled in.

Notebook 12 (and any lesson with script-lab exercises) reads ``MOCAPTUTOR_SOLUTIONS``: set to
1, its check cells put the lesson's solution into the lab first, and a checker that does not
pass raises, so the run fails if a solution is wrong. A student's Jupyter does not set it.
"""
import os

os.environ.setdefault("MOCAPTUTOR_SOLUTIONS", "1")
