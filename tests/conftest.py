"""Test settings shared by the suite.

Under CI (the environment variable ``CI`` set) hypothesis draws the same examples every run
(``derandomize``), so a run's result depends on the code alone; run the suite locally to explore
new random examples.
"""
import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")
