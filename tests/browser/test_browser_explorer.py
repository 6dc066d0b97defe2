"""The explorer in a real JupyterLab, in headless Chromium.

Run with ``pytest -m browser tests/browser``. Screenshots are written to
``artifacts/browser/``.
"""
from __future__ import annotations

import io
import time

import numpy as np
import pytest

from conftest import open_notebook, read_json, run_all

pytestmark = pytest.mark.browser

NOTEBOOK = "explorer_demo.ipynb"
FAILURE_TEXTS = ["Error displaying widget", "Failed to load model class",
                 "Click to show javascript error", "VBox(children=", "Traceback (most recent"]


def _image(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def _colour_counts(img: np.ndarray) -> dict:
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    # antialiased 1-pixel lines on a light background: compare channels, not levels
    return {
        "red": int(np.sum(r - np.maximum(g, b) > 70)),
        "green": int(np.sum(g - np.maximum(r, b) > 50)),
        "blue": int(np.sum(b - np.maximum(r, g) > 70)),
        "distinct": int(len(np.unique(img.reshape(-1, 3) // 8, axis=0))),
    }


def _assert_no_failure_text(page):
    outputs = page.locator(".jp-OutputArea-output").all_inner_texts()
    text = "\n".join(outputs)
    for bad in FAILURE_TEXTS:
        assert bad not in text, f"{bad!r} in the notebook outputs:\n{text[:2000]}"


def _webgl_canvas(page):
    """The first visible canvas of the 3D view that has a WebGL context."""
    canvas = page.locator(".mt-explorer canvas").first
    canvas.wait_for(state="visible", timeout=60_000)
    has_gl = canvas.evaluate(
        """c => {
            const gl = c.getContext('webgl2') || c.getContext('webgl')
                       || c.getContext('experimental-webgl');
            return gl !== null && gl !== undefined;
        }""")
    return canvas, has_gl


def _wait_canvas_painted(canvas, timeout_s=30.0):
    """Screenshot the canvas until the tripods' colours show up (the first frames may be blank)."""
    deadline = time.monotonic() + timeout_s
    while True:
        shot = canvas.screenshot()
        counts = _colour_counts(_image(shot))
        if (counts["red"] > 20 and counts["green"] > 20 and counts["blue"] > 20) \
                or time.monotonic() > deadline:
            return shot, counts
        time.sleep(0.5)


@pytest.mark.parametrize("which", ["lab_server", "notebook_server"])
def test_settings_override_turns_off_news(which, request):
    """The shipped override is what the server serves as the default settings."""
    srv = request.getfixturevalue(which)
    doc = read_json(srv, "/lab/api/settings/@jupyterlab/apputils-extension:notification")
    props = doc["schema"]["properties"]
    assert props["fetchNews"]["default"] == "false"
    assert props["checkForUpdates"]["default"] is False


@pytest.fixture(params=["lab", "notebook"])
def server(request):
    """JupyterLab 4 and Notebook 7 (the latter skipped if not installed)."""
    return request.getfixturevalue("lab_server" if request.param == "lab"
                                   else "notebook_server")


def test_explorer_renders_and_slider_moves_it(lab_page, server, artifacts):
    page = lab_page
    app = server["app"]
    open_notebook(page, server, NOTEBOOK)
    run_all(page)
    page.wait_for_selector(".mt-explorer", timeout=60_000)
    _assert_no_failure_text(page)

    canvas, has_gl = _webgl_canvas(page)
    assert has_gl, "the 3D view's canvas has no WebGL context"
    canvas.scroll_into_view_if_needed()
    before, counts = _wait_canvas_painted(canvas)
    (artifacts / f"explorer-{app}-before.png").write_bytes(before)
    page.screenshot(path=str(artifacts / f"explorer-{app}-page.png"))
    assert counts["distinct"] > 8, counts
    assert counts["red"] > 20 and counts["green"] > 20 and counts["blue"] > 20, counts

    # the shown angle of the root (its X angle is set by `rotate root x+ tilt`)
    angle = page.locator('.mt-angle[data-joint="root"][data-axis="1"]')
    angle.wait_for(timeout=30_000)
    angle_before = angle.inner_text().strip()

    # drag the `tilt` slider's handle to the right with the mouse
    slider = page.locator(".widget-slider").filter(has=page.locator("label", has_text="tilt"))
    handle = slider.locator(".noUi-handle").first
    handle.scroll_into_view_if_needed()
    box = handle.bounding_box()
    assert box is not None
    readout = slider.locator(".widget-readout").first
    value_before = readout.inner_text().strip()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    for dx in range(10, 91, 10):
        page.mouse.move(x + dx, y)
    page.mouse.up()
    # the HTML widgets replace their DOM on every update: query afresh each time
    page.wait_for_function(
        """old => [...document.querySelectorAll('.mt-explorer .widget-slider')]
                   .filter(s => (s.querySelector('label') || {}).textContent === 'tilt')
                   .some(s => s.querySelector('.widget-readout').textContent.trim() !== old)""",
        arg=value_before, timeout=15_000)
    page.wait_for_function(
        """old => { const el = document.querySelector(
                        '.mt-angle[data-joint="root"][data-axis="1"]');
                    return !!el && el.textContent.trim() !== old; }""",
        arg=angle_before, timeout=30_000)
    assert angle.inner_text().strip() != angle_before

    canvas.scroll_into_view_if_needed()
    deadline = time.monotonic() + 20
    while True:
        after = canvas.screenshot()
        diff = np.abs(_image(after) - _image(before)).sum(axis=2)
        changed = int(np.sum(diff > 60))
        if changed > 30 or time.monotonic() > deadline:
            break
        time.sleep(0.5)
    (artifacts / f"explorer-{app}-after.png").write_bytes(after)
    page.screenshot(path=str(artifacts / f"explorer-{app}-page-after.png"))
    assert changed > 30, f"the canvas did not change after the slider drag ({changed} pixels)"
    _assert_no_failure_text(page)
