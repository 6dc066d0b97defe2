"""The explorer in a real JupyterLab and Notebook 7, in headless Chromium.

Run with ``pytest -m browser tests/browser``. Screenshots are written to
``artifacts/browser/``.
"""
from __future__ import annotations

import pytest

from checks import explorer_follows_slider, open_and_run
from conftest import read_json

pytestmark = pytest.mark.browser

NOTEBOOK = "explorer_demo.ipynb"


@pytest.fixture(params=["lab", "notebook"])
def server(request):
    """JupyterLab 4 and Notebook 7."""
    return request.getfixturevalue("lab_server" if request.param == "lab"
                                   else "notebook_server")


@pytest.mark.parametrize("which", ["lab_server", "notebook_server"])
def test_settings_override_turns_off_news(which, request):
    """The shipped override is what the server serves as the default settings."""
    srv = request.getfixturevalue(which)
    doc = read_json(srv, "/lab/api/settings/@jupyterlab/apputils-extension:notification")
    props = doc["schema"]["properties"]
    assert props["fetchNews"]["default"] == "false"
    assert props["checkForUpdates"]["default"] is False


def test_explorer_renders_and_slider_moves_it(lab_page, server, artifacts):
    """`rotate root x+ tilt`: dragging tilt turns the root tripod and changes its X angle."""
    page = open_and_run(lab_page, server, NOTEBOOK)
    explorer_follows_slider(page, artifacts, f"explorer-{server['app']}",
                            slider="tilt", joint="root", axis=1)
