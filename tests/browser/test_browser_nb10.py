"""Notebook 10 (real data) in a real JupyterLab, in headless Chromium.

Runs the whole notebook, then checks its explorer of the Vicon walk: the tripods render with
WebGL (red, green and blue pixels), and dragging the ``rkneeoff`` slider (the chapter script's
knee offset) changes the canvas, the distance from the chapter's knee to Plug-in Gait's, and
the knee flexion shown. Screenshots go to ``artifacts/browser/nb10-*.png``.
"""
from __future__ import annotations

import pytest

from checks import (angle_text, assert_no_failure_text, drag_slider, open_and_run,
                    wait_angle_changes, wait_canvas_changes, wait_painted, webgl_canvas)

pytestmark = pytest.mark.browser

NOTEBOOK = "notebooks/10_real_data.ipynb"
DISTANCE = '.mt-distance[data-joint="rknee"]'


def _text(page, selector):
    return page.evaluate("s => { const e = document.querySelector(s); "
                         "return e ? e.textContent.trim() : null; }", selector)


def test_nb10_real_walk_beside_plug_in_gait_follows_the_knee_offset(lab_page, lab_server, artifacts):
    page = open_and_run(lab_page, lab_server, NOTEBOOK)
    page.wait_for_selector(".mt-explorer", timeout=60_000)
    canvas, has_gl = webgl_canvas(page, 0)
    assert has_gl, "the 3D view's canvas has no WebGL context"
    canvas.scroll_into_view_if_needed()
    before, counts = wait_painted(canvas)
    (artifacts / "nb10-before.png").write_bytes(before)
    page.screenshot(path=str(artifacts / "nb10-page.png"))
    assert counts["distinct"] > 8, counts
    assert min(counts["red"], counts["green"], counts["blue"]) > 20, counts

    # the named output carries its own names, not the sequence's letters
    labels = page.evaluate("() => document.querySelector('.mt-angle-readout').textContent")
    assert "flexion" in labels and "abduction" in labels and "rotation" in labels, labels
    assert "Plug-in Gait" in page.locator(".mt-distance-readout").first.inner_text()

    distance_before = _text(page, DISTANCE)
    angle_before = angle_text(page, "RKneeFlexion", 0)
    drag_slider(page, "rkneeoff", dx=90)
    page.wait_for_function(
        """([sel, old]) => { const e = document.querySelector(sel);
                             return !!e && e.textContent.trim() !== old; }""",
        arg=[DISTANCE, distance_before], timeout=60_000)
    wait_angle_changes(page, "RKneeFlexion", 0, angle_before)
    assert float(_text(page, DISTANCE)) != float(distance_before)

    canvas.scroll_into_view_if_needed()
    after, changed = wait_canvas_changes(canvas, before)
    (artifacts / "nb10-after.png").write_bytes(after)
    page.screenshot(path=str(artifacts / "nb10-page-after.png"))
    assert changed > 30, f"the canvas did not change after the slider drag ({changed} pixels)"
    assert_no_failure_text(page)
