"""Notebook 04 (the knee) in a real JupyterLab, in headless Chromium.

Runs the whole notebook, then checks its first explorer: the tripods render with WebGL (red,
green and blue pixels), the leg plane is drawn as a translucent orange triangle, and dragging
the ``knee_shift`` slider with the mouse changes the canvas and the live distance from rknee
to the true knee joint. Screenshots go to ``artifacts/browser/nb04-*.png``.
"""
from __future__ import annotations

import numpy as np
import pytest

from checks import (canvas_changed, drag_slider, first_explorer_painted, image, number,
                    open_and_run, text_of, wait_text_changes)

pytestmark = pytest.mark.browser

NOTEBOOK = "notebooks/04_the_knee.ipynb"
DISTANCE = '.mt-distance[data-joint="rknee"]'
#: The leg plane: #f0a030 at opacity 0.35 over the scene's #fafafa background.
PLANE = 0.35 * np.array([240, 160, 48]) + 0.65 * np.array([250, 250, 250])
SLIDER_VALUE = """() => [...document.querySelectorAll('.mt-explorer .widget-slider')]
    .find(s => (s.querySelector('label') || {}).textContent === 'knee_shift')
    .querySelector('.widget-readout').textContent.trim()"""


def test_nb04_knee_plane_and_the_distance_follow_the_slider(lab_page, lab_server, artifacts):
    page = open_and_run(lab_page, lab_server, NOTEBOOK)
    canvas, before = first_explorer_painted(page, artifacts, "nb04")

    # the leg plane: a patch of translucent orange
    plane = int(np.sum(np.all(np.abs(image(before) - PLANE) <= 14, axis=2)))
    assert plane > 200, f"no translucent leg plane in the canvas ({plane} pixels)"

    page.locator(DISTANCE).first.wait_for(timeout=30_000)
    distance_before = text_of(page, DISTANCE)
    assert float(distance_before) < 0.01, distance_before   # the book's -2, the book's performer
    value_before = drag_slider(page, "knee_shift", dx=-90)
    distance_after = float(wait_text_changes(page, DISTANCE, distance_before))
    value_after = page.evaluate(SLIDER_VALUE)
    # the move is along the knee's own x: the distance is the change of the shift
    assert distance_after == pytest.approx(abs(number(value_after) - number(value_before)),
                                           abs=0.05), (value_before, value_after, distance_after)
    canvas_changed(page, canvas, before, artifacts, "nb04")
