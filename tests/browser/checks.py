"""Checks shared by the browser tests of notebooks that show a mocaptutor explorer.

A test of a notebook is then three lines::

    def test_nb02(lab_page, lab_server, artifacts):
        page = open_and_run(lab_page, lab_server, "notebooks/02_root.ipynb")
        explorer_follows_slider(page, artifacts, "nb02", slider="tilt", joint="root", axis=1)
"""
from __future__ import annotations

import io
import time

import numpy as np

from conftest import open_notebook, run_all

FAILURE_TEXTS = ["Error displaying widget", "Failed to load model class",
                 "Click to show javascript error", "VBox(children=", "Traceback (most recent"]


def image(png: bytes) -> np.ndarray:
    """PNG bytes -> (H, W, 3) int array."""
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def colour_counts(img: np.ndarray) -> dict:
    """Pixels that are clearly red, green or blue, and the number of distinct colours.

    Antialiased one-pixel lines on a light background are pale, so channels are
    compared with each other rather than with fixed levels.
    """
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return {
        "red": int(np.sum(r - np.maximum(g, b) > 70)),
        "green": int(np.sum(g - np.maximum(r, b) > 50)),
        "blue": int(np.sum(b - np.maximum(r, g) > 70)),
        "distinct": int(len(np.unique(img.reshape(-1, 3) // 8, axis=0))),
    }


def assert_no_failure_text(page):
    """No widget error and no plain-text widget repr in any output."""
    text = "\n".join(page.locator(".jp-OutputArea-output").all_inner_texts())
    for bad in FAILURE_TEXTS:
        assert bad not in text, f"{bad!r} in the notebook outputs:\n{text[:2000]}"


def open_and_run(page, server, notebook):
    """Open ``notebook`` (path under the server root), run all cells, check the outputs."""
    open_notebook(page, server, notebook)
    run_all(page)
    assert_no_failure_text(page)
    return page


def webgl_canvas(page, index=0):
    """The ``index``-th explorer's canvas, once visible, and whether it has a WebGL context."""
    canvas = page.locator(".mt-explorer").nth(index).locator("canvas").first
    canvas.wait_for(state="visible", timeout=60_000)
    has_gl = canvas.evaluate(
        """c => {
            const gl = c.getContext('webgl2') || c.getContext('webgl')
                       || c.getContext('experimental-webgl');
            return gl !== null && gl !== undefined;
        }""")
    return canvas, has_gl


def wait_painted(canvas, timeout_s=30.0, least=20):
    """Screenshot the canvas until red, green and blue pixels show (first frames may be blank)."""
    deadline = time.monotonic() + timeout_s
    while True:
        shot = canvas.screenshot()
        counts = colour_counts(image(shot))
        if min(counts["red"], counts["green"], counts["blue"]) > least \
                or time.monotonic() > deadline:
            return shot, counts
        time.sleep(0.5)


def drag_slider(page, label, dx=90, index=0):
    """Drag the handle of the ``index``-th slider whose description is ``label``; return the
    readout text before the drag."""
    slider = page.locator(".mt-explorer .widget-slider").filter(
        has=page.locator("label", has_text=label)).nth(index)
    handle = slider.locator(".noUi-handle").first
    handle.scroll_into_view_if_needed()
    box = handle.bounding_box()
    assert box is not None, f"slider {label!r} has no handle on screen"
    before = slider.locator(".widget-readout").first.inner_text().strip()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    for step in range(1, 10):
        page.mouse.move(x + dx * step / 9, y)
    page.mouse.up()
    # the HTML widgets replace their DOM on every update: query afresh each time
    page.wait_for_function(
        """([label, old]) => [...document.querySelectorAll('.mt-explorer .widget-slider')]
               .filter(s => (s.querySelector('label') || {}).textContent === label)
               .some(s => s.querySelector('.widget-readout').textContent.trim() !== old)""",
        arg=[label, before], timeout=15_000)
    return before


def angle_text(page, joint, axis):
    """Text of the angle shown for ``joint``'s component ``axis`` (0, 1, 2)."""
    el = page.locator(f'.mt-angle[data-joint="{joint}"][data-axis="{axis}"]').first
    el.wait_for(timeout=30_000)
    return el.inner_text().strip()


def wait_angle_changes(page, joint, axis, old, timeout=30_000):
    page.wait_for_function(
        """([sel, old]) => { const el = document.querySelector(sel);
                             return !!el && el.textContent.trim() !== old; }""",
        arg=[f'.mt-angle[data-joint="{joint}"][data-axis="{axis}"]', old], timeout=timeout)


def wait_canvas_changes(canvas, before_png, timeout_s=20.0, least=30):
    """Screenshot until more than ``least`` pixels differ from ``before_png``."""
    before = image(before_png)
    deadline = time.monotonic() + timeout_s
    while True:
        after = canvas.screenshot()
        changed = int(np.sum(np.abs(image(after) - before).sum(axis=2) > 60))
        if changed > least or time.monotonic() > deadline:
            return after, changed
        time.sleep(0.5)


def explorer_follows_slider(page, artifacts, tag, slider, joint, axis, index=0):
    """The explorer renders with WebGL and tripod colours; dragging ``slider`` changes the
    canvas and the shown angle of ``joint``. Screenshots go to ``artifacts``."""
    canvas, before = first_explorer_painted(page, artifacts, tag, index)
    angle_before = angle_text(page, joint, axis)
    drag_slider(page, slider, index=index)
    wait_angle_changes(page, joint, axis, angle_before)
    canvas_changed(page, canvas, before, artifacts, tag)


def shot_until(canvas, ok, timeout_s=30.0, pause_s=0.4):
    """Screenshot the canvas until ``ok(png)`` holds or the time is up; return the last one."""
    deadline = time.monotonic() + timeout_s
    while True:
        shot = canvas.screenshot()
        if ok(shot) or time.monotonic() > deadline:
            return shot
        time.sleep(pause_s)


def text_of(page, selector):
    """The text of the first element matching ``selector`` (None when there is none)."""
    return page.evaluate("s => { const e = document.querySelector(s); "
                         "return e ? e.textContent.trim() : null; }", selector)


def wait_text_changes(page, selector, old, timeout=60_000):
    """Wait until the first element matching ``selector`` shows something other than ``old``;
    return the new text (the HTML widgets replace their DOM on every update)."""
    page.wait_for_function(
        """([sel, old]) => { const e = document.querySelector(sel);
                             return !!e && e.textContent.trim() !== old; }""",
        arg=[selector, old], timeout=timeout)
    return text_of(page, selector)


def number(text) -> float:
    """A number as the page shows it (sliders write a minus sign as U+2212)."""
    return float(str(text).replace("\u2212", "-"))


def first_explorer_painted(page, artifacts, tag, index=0):
    """The ``index``-th explorer's canvas once it shows red, green and blue tripod pixels with
    WebGL; returns ``(canvas, png)`` and saves ``{tag}-before.png`` and ``{tag}-page.png``."""
    page.wait_for_selector(".mt-explorer", timeout=60_000)
    canvas, has_gl = webgl_canvas(page, index)
    assert has_gl, "the 3D view's canvas has no WebGL context"
    canvas.scroll_into_view_if_needed()
    before, counts = wait_painted(canvas)
    (artifacts / f"{tag}-before.png").write_bytes(before)
    page.screenshot(path=str(artifacts / f"{tag}-page.png"))
    assert counts["distinct"] > 8, counts
    assert min(counts["red"], counts["green"], counts["blue"]) > 20, counts
    return canvas, before


def canvas_changed(page, canvas, before, artifacts, tag):
    """After a drag: the canvas differs from ``before`` (saves ``{tag}-after.png``)."""
    canvas.scroll_into_view_if_needed()
    after, changed = wait_canvas_changes(canvas, before)
    (artifacts / f"{tag}-after.png").write_bytes(after)
    page.screenshot(path=str(artifacts / f"{tag}-page-after.png"))
    assert changed > 30, f"the canvas did not change after the slider drag ({changed} pixels)"
    assert_no_failure_text(page)
