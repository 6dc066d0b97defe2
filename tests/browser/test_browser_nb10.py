"""Notebook 10 (real data) in a real JupyterLab, in headless Chromium.

Runs the whole notebook, then checks its explorer of the Vicon walk: the tripods render with
WebGL (red, green and blue pixels), the named outputs carry their own names, and dragging the
``rkneeoff`` slider (the chapter script's knee offset) changes the canvas, the distance from
the chapter's knee to Plug-in Gait's, and the knee flexion shown. Screenshots go to
``artifacts/browser/nb10-*.png``.
"""
from __future__ import annotations

import pytest

from checks import (angle_text, canvas_changed, drag_slider, first_explorer_painted, open_and_run,
                    text_of, wait_angle_changes, wait_text_changes)

pytestmark = pytest.mark.browser

NOTEBOOK = "notebooks/10_real_data.ipynb"
DISTANCE = '.mt-distance[data-joint="rknee"]'


def test_nb10_real_walk_beside_plug_in_gait_follows_the_knee_offset(lab_page, lab_server, artifacts):
    page = open_and_run(lab_page, lab_server, NOTEBOOK)
    canvas, before = first_explorer_painted(page, artifacts, "nb10")

    # the named output carries its own names, not the sequence's letters
    labels = text_of(page, ".mt-angle-readout")
    assert "flexion" in labels and "abduction" in labels and "rotation" in labels, labels
    assert "Plug-in Gait" in page.locator(".mt-distance-readout").first.inner_text()

    distance_before = text_of(page, DISTANCE)
    angle_before = angle_text(page, "RKneeFlexion", 0)
    drag_slider(page, "rkneeoff", dx=90)
    assert float(wait_text_changes(page, DISTANCE, distance_before)) != float(distance_before)
    wait_angle_changes(page, "RKneeFlexion", 0, angle_before)
    canvas_changed(page, canvas, before, artifacts, "nb10")
