"""Notebook 04 (the knee) in a real JupyterLab, in headless Chromium.

Runs the whole notebook, then checks its first explorer: the tripods render with WebGL (red,
green and blue pixels), the leg plane is drawn as a translucent orange triangle, and dragging
the ``knee_shift`` slider with the mouse changes the canvas and the live distance from rknee
to the true knee joint. Screenshots go to ``artifacts/browser/nb04-*.png``.
"""
from __future__ import annotations

import numpy as np
import pytest

from checks import (assert_no_failure_text, drag_slider, image, open_and_run, wait_canvas_changes,
                    wait_painted, webgl_canvas)

pytestmark = pytest.mark.browser

NOTEBOOK = "notebooks/04_the_knee.ipynb"
DISTANCE = '.mt-distance[data-joint="rknee"]'
#: The leg plane: #f0a030 at opacity 0.35 over the scene's #fafafa background.
PLANE = 0.35 * np.array([240, 160, 48]) + 0.65 * np.array([250, 250, 250])


def _number(text) -> float:
    """A number as the page shows it (sliders write a minus sign as U+2212)."""
    return float(text.replace("\u2212", "-"))


def _text(page, selector):
    return page.evaluate("s => { const e = document.querySelector(s); "
                         "return e ? e.textContent.trim() : null; }", selector)


def test_nb04_knee_plane_and_the_distance_follow_the_slider(lab_page, lab_server, artifacts):
    page = open_and_run(lab_page, lab_server, NOTEBOOK)
    page.wait_for_selector(".mt-explorer", timeout=60_000)
    canvas, has_gl = webgl_canvas(page, 0)
    assert has_gl, "the 3D view's canvas has no WebGL context"
    canvas.scroll_into_view_if_needed()
    before, counts = wait_painted(canvas)
    (artifacts / "nb04-before.png").write_bytes(before)
    page.screenshot(path=str(artifacts / "nb04-page.png"))
    assert counts["distinct"] > 8, counts
    assert min(counts["red"], counts["green"], counts["blue"]) > 20, counts

    # the leg plane: a patch of translucent orange
    img = image(before)
    plane = int(np.sum(np.all(np.abs(img - PLANE) <= 14, axis=2)))
    assert plane > 200, f"no translucent leg plane in the canvas ({plane} pixels)"

    page.locator(DISTANCE).first.wait_for(timeout=30_000)
    distance_before = _text(page, DISTANCE)
    assert float(distance_before) < 0.01, distance_before   # the book's -2, the book's performer
    value_before = drag_slider(page, "knee_shift", dx=-90)
    page.wait_for_function(
        """([sel, old]) => { const e = document.querySelector(sel);
                             return !!e && e.textContent.trim() !== old; }""",
        arg=[DISTANCE, distance_before], timeout=60_000)
    distance_after = float(_text(page, DISTANCE))
    value_after = page.evaluate(
        """() => [...document.querySelectorAll('.mt-explorer .widget-slider')]
              .find(s => (s.querySelector('label') || {}).textContent === 'knee_shift')
              .querySelector('.widget-readout').textContent.trim()""")
    # the move is along the knee's own x: the distance is the change of the shift
    assert distance_after == pytest.approx(abs(_number(value_after) - _number(value_before)), abs=0.05), \
        (value_before, value_after, distance_after)

    canvas.scroll_into_view_if_needed()
    after, changed = wait_canvas_changes(canvas, before)
    (artifacts / "nb04-after.png").write_bytes(after)
    page.screenshot(path=str(artifacts / "nb04-page-after.png"))
    assert changed > 30, f"the canvas did not change after the slider drag ({changed} pixels)"
    assert_no_failure_text(page)
