"""Notebook 06 (inside orient) in a real JupyterLab, in headless Chromium.

Runs the whole notebook, then checks the explorer at its end: the tripods render with WebGL,
dragging the ``knee_offset`` slider changes the canvas and the shown hip angle, and the
straight-knee frames are shaded in the angle plot. Screenshots go to ``artifacts/browser/``.
"""
from __future__ import annotations

import numpy as np
import pytest

from checks import assert_no_failure_text, explorer_follows_slider, image, open_and_run

pytestmark = pytest.mark.browser

NOTEBOOK = "notebooks/06_inside_orient.ipynb"

#: AnglePlots shades singular frames with #999999 at alpha 0.3 over white: about (224, 224, 224).
SHADE = np.array([224, 224, 224])


def longest_run(mask, gap=4) -> int:
    """Longest run of True, bridging gaps of up to ``gap`` False (the plot's grid lines)."""
    best = run = misses = 0
    for m in mask:
        if m:
            run += 1 + misses
            misses = 0
        elif run and misses < gap:
            misses += 1
        else:
            run = misses = 0
        best = max(best, run)
    return best


def test_nb06_explorer_renders_follows_slider_and_shades(lab_page, lab_server, artifacts):
    page = open_and_run(lab_page, lab_server, NOTEBOOK)
    # the hip's z angle moves tens of degrees per inch of knee_offset (notebook 09's table)
    explorer_follows_slider(page, artifacts, "nb06", slider="knee_offset", joint="rhips", axis=0)

    plot = page.locator(".mt-explorer img").last
    plot.scroll_into_view_if_needed()
    plot.wait_for(state="visible", timeout=30_000)
    png = plot.screenshot()
    (artifacts / "nb06-angle-plot.png").write_bytes(png)
    img = image(png)
    near = np.all(np.abs(img - SHADE) <= 6, axis=2)
    columns = near.mean(axis=0) >= 0.3
    width = img.shape[1]
    # the knee is straight for about 40 % of the trial: a wide grey band, not a grid line
    assert longest_run(columns) > 0.15 * width, (
        f"no shaded band of singular frames in the angle plot ({longest_run(columns)} of "
        f"{width} columns)")
    assert_no_failure_text(page)
