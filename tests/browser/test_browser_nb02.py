"""Notebook 02 (the root) in a real JupyterLab, in headless Chromium.

Run all cells of ``notebooks/02_the_root.ipynb``; the explorer's 3D view must render
(a visible WebGL canvas with the tripod's red, green and blue), and dragging the
``root_tilt`` slider with the mouse must change both the picture and the root's X angle
shown under it. Screenshots go to ``artifacts/browser/nb02-*.png``.
"""
from __future__ import annotations

import io
import time

import numpy as np
import pytest

from conftest import open_notebook, run_all

pytestmark = pytest.mark.browser

NOTEBOOK = "notebooks/02_the_root.ipynb"
PARAM = "root_tilt"
ANGLE = '.mt-angle[data-joint="root"][data-axis="1"]'     # the root's X angle (ZXY)
FAILURE_TEXTS = ["Error displaying widget", "Failed to load model class",
                 "Click to show javascript error", "VBox(children=", "HBox(children=",
                 "Traceback (most recent"]


def _image(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def _colour_counts(img: np.ndarray) -> dict:
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return {
        "red": int(np.sum(r - np.maximum(g, b) > 70)),
        "green": int(np.sum(g - np.maximum(r, b) > 50)),
        "blue": int(np.sum(b - np.maximum(r, g) > 70)),
        "distinct": int(len(np.unique(img.reshape(-1, 3) // 8, axis=0))),
    }


def _rgb_ok(counts: dict, least: int = 10) -> bool:
    return all(counts[c] > least for c in ("red", "green", "blue"))


def _assert_no_failure_text(page):
    text = "\n".join(page.locator(".jp-OutputArea-output").all_inner_texts())
    for bad in FAILURE_TEXTS:
        assert bad not in text, f"{bad!r} in the notebook's outputs:\n{text[:2000]}"


def _canvas_shot_until(canvas, ok, timeout_s=30.0):
    """Screenshot the canvas until ``ok(png)`` holds or the time is up; return the last one."""
    deadline = time.monotonic() + timeout_s
    while True:
        shot = canvas.screenshot()
        if ok(shot) or time.monotonic() > deadline:
            return shot
        time.sleep(0.5)


def _readout(page, selector):
    return page.evaluate("s => { const e = document.querySelector(s); "
                         "return e ? e.textContent.trim() : null; }", selector)


def _slider_value(page, label):
    return page.evaluate(
        """label => { const s = [...document.querySelectorAll('.mt-explorer .widget-slider')]
                        .find(s => (s.querySelector('label') || {}).textContent === label);
                      return s ? s.querySelector('.widget-readout').textContent.trim() : null; }""",
        label)


def test_nb02_renders_and_the_tilt_slider_moves_it(lab_page, lab_server, artifacts):
    page = lab_page
    open_notebook(page, lab_server, NOTEBOOK)
    run_all(page, timeout=240_000)
    page.wait_for_selector(".mt-explorer", timeout=60_000)
    _assert_no_failure_text(page)

    # the explorer's 3D view: a visible canvas with a WebGL context
    canvas = page.locator(".mt-explorer canvas").first
    canvas.scroll_into_view_if_needed()
    canvas.wait_for(state="visible", timeout=60_000)
    has_gl = canvas.evaluate(
        """c => { const gl = c.getContext('webgl2') || c.getContext('webgl')
                             || c.getContext('experimental-webgl');
                  return gl !== null && gl !== undefined; }""")
    assert has_gl, "the 3D view's canvas has no WebGL context"
    before = _canvas_shot_until(canvas, lambda png: _rgb_ok(_colour_counts(_image(png))))
    (artifacts / "nb02-before.png").write_bytes(before)
    page.screenshot(path=str(artifacts / "nb02-page-before.png"))
    counts = _colour_counts(_image(before))
    assert counts["distinct"] > 8, counts
    assert _rgb_ok(counts), f"no red, green and blue tripod pixels in the canvas: {counts}"

    # the angle shown for the root's X, and the slider's value, before the drag
    page.locator(ANGLE).first.wait_for(timeout=30_000)   # the walk's explorer (the first of two)
    angle_before = _readout(page, ANGLE)
    value_before = _slider_value(page, PARAM)
    assert angle_before and value_before, (angle_before, value_before)

    # drag the root_tilt slider's handle to the left with the mouse (45 -> about 20)
    slider = page.locator(".mt-explorer .widget-slider").filter(
        has=page.locator("label", has_text=PARAM))
    handle = slider.locator(".noUi-handle").first
    handle.scroll_into_view_if_needed()
    box = handle.bounding_box()
    assert box is not None, "the root_tilt slider has no handle"
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    for dx in range(10, 81, 10):
        page.mouse.move(x - dx, y)
    page.mouse.up()

    page.wait_for_function(
        """([label, old]) => [...document.querySelectorAll('.mt-explorer .widget-slider')]
              .filter(s => (s.querySelector('label') || {}).textContent === label)
              .some(s => s.querySelector('.widget-readout').textContent.trim() !== old)""",
        arg=[PARAM, value_before], timeout=15_000)
    page.wait_for_function(
        """([sel, old]) => { const e = document.querySelector(sel);
                             return !!e && e.textContent.trim() !== old; }""",
        arg=[ANGLE, angle_before], timeout=60_000)
    value_after = _slider_value(page, PARAM)
    angle_after = _readout(page, ANGLE)
    assert float(value_after) < float(value_before), (value_before, value_after)
    # every degree of tilt is a degree of the root's X angle
    shift = float(angle_after) - float(angle_before)
    assert shift == pytest.approx(float(value_after) - float(value_before), abs=0.5), \
        (value_before, value_after, angle_before, angle_after)

    canvas.scroll_into_view_if_needed()

    def changed(png):
        return int(np.sum(np.abs(_image(png) - _image(before)).sum(axis=2) > 60)) > 30

    after = _canvas_shot_until(canvas, changed, timeout_s=20.0)
    (artifacts / "nb02-after.png").write_bytes(after)
    page.screenshot(path=str(artifacts / "nb02-page-after.png"))
    n_changed = int(np.sum(np.abs(_image(after) - _image(before)).sum(axis=2) > 60))
    assert n_changed > 30, f"the canvas did not change after the slider drag ({n_changed} pixels)"
    _assert_no_failure_text(page)
