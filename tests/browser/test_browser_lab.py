"""The script lab in a real JupyterLab, typed into with the keyboard (headless Chromium).

``lab_demo.ipynb`` shows a lab whose script makes the root. The test clicks into the
CodeMirror editor and types, as a student would:

1. the hip's two lines: rhips's tripod appears in the 3D view (more tripod pixels, and the
   canvas changes where it is drawn);
2. the knee's first line with a typo (``RANKL``): the error with its line shows under the
   editor, the line is marked in the editor, and the scene stays as it was;
3. the fix: the error goes, and rknee's tripod appears.

Screenshots go to ``artifacts/browser/lab-*.png``.
"""
from __future__ import annotations

import time

import numpy as np
import pytest

from checks import assert_no_failure_text, colour_counts, image, shot_until
from conftest import open_notebook, run_all

pytestmark = pytest.mark.browser

NOTEBOOK = "lab_demo.ipynb"


def _tripod_pixels(png) -> int:
    c = colour_counts(image(png))
    return c["red"] + c["green"] + c["blue"]


def _status(page):
    return page.locator(".mt-script-lab").first.inner_text()


def test_typing_into_the_lab(lab_page, lab_server, artifacts):
    page = lab_page
    open_notebook(page, lab_server, NOTEBOOK)
    run_all(page, timeout=240_000)
    page.wait_for_selector(".mt-script-lab .cm-editor", timeout=60_000)
    assert_no_failure_text(page)
    # line numbers in the editor's gutter
    assert page.locator(".mt-script-lab .cm-lineNumbers .cm-gutterElement", has_text="4").count() >= 1

    canvas = page.locator(".mt-script-lab canvas").first
    canvas.scroll_into_view_if_needed()
    canvas.wait_for(state="visible", timeout=60_000)
    assert canvas.evaluate("c => !!(c.getContext('webgl2') || c.getContext('webgl'))")
    page.wait_for_function("() => document.querySelector('.mt-script-lab .mt-ok') !== null",
                           timeout=60_000)
    root_only = shot_until(canvas, lambda png: min(
        colour_counts(image(png))[k] for k in ("red", "green", "blue")) > 10)
    (artifacts / "lab-1-root.png").write_bytes(root_only)
    counts = colour_counts(image(root_only))
    assert min(counts["red"], counts["green"], counts["blue"]) > 10, counts
    n_root = _tripod_pixels(root_only)

    # 1. type the hip at the end of the script
    page.locator(".mt-script-lab .cm-content").click()
    page.keyboard.press("Control+End")
    page.keyboard.type("position rhips root RHIP 0\nmove rhips 6 0 0\n", delay=20)
    page.wait_for_function(
        "() => { const e = document.querySelector('.mt-script-lab .mt-ok');"
        " return !!e && e.textContent.includes('ran 5 commands'); }", timeout=30_000)

    def changed_from(ref, least=40):
        return lambda png: int(np.sum(np.abs(image(png) - image(ref)).sum(axis=2) > 60)) > least

    with_hip = shot_until(canvas, changed_from(root_only))
    (artifacts / "lab-2-hip.png").write_bytes(with_hip)
    page.screenshot(path=str(artifacts / "lab-page-2-hip.png"))
    assert changed_from(root_only)(with_hip), "the canvas did not change when rhips was made"
    n_hip = _tripod_pixels(with_hip)
    assert n_hip > n_root * 1.3, (n_root, n_hip)

    # 2. a typo: the error shows with its line, the line is marked, the scene stays
    page.keyboard.type("position rknee RKNE RANKL 0", delay=20)
    page.wait_for_function(
        "() => { const e = document.querySelector('.mt-script-lab .mt-error');"
        " return !!e && e.textContent.includes('RANKL'); }", timeout=30_000)
    err = page.locator(".mt-script-lab .mt-error").first.inner_text()
    assert "line 7, column" in err and "did you mean RANK" in err, err
    page.wait_for_selector(".mt-script-lab .cm-line.mt-error-line", timeout=10_000)
    marked = page.locator(".mt-script-lab .cm-line.mt-error-line").first.inner_text()
    assert "RANKL" in marked, marked
    assert page.locator(".mt-script-lab .cm-gutterElement.mt-error-gutter", has_text="7").count() == 1
    time.sleep(1.0)
    typo = canvas.screenshot()
    (artifacts / "lab-3-typo.png").write_bytes(typo)
    page.screenshot(path=str(artifacts / "lab-page-3-typo.png"))
    moved = int(np.sum(np.abs(image(typo) - image(with_hip)).sum(axis=2) > 60))
    assert moved < 40, f"the scene changed on a typo ({moved} pixels)"
    assert _tripod_pixels(typo) > n_root * 1.3

    # 3. the fix: RANKL -> RANK; the error goes and rknee's tripod appears
    for _ in range(3):
        page.keyboard.press("Backspace")
    page.keyboard.type(" 0", delay=20)
    page.wait_for_function(
        "() => { const e = document.querySelector('.mt-script-lab .mt-ok');"
        " return !!e && e.textContent.includes('ran 6 commands'); }", timeout=30_000)
    assert page.locator(".mt-script-lab .mt-error").count() == 0
    assert page.locator(".mt-script-lab .cm-line.mt-error-line").count() == 0
    fixed = shot_until(canvas, changed_from(typo))
    (artifacts / "lab-4-fixed.png").write_bytes(fixed)
    page.screenshot(path=str(artifacts / "lab-page-4-fixed.png"))
    assert changed_from(typo)(fixed), "the canvas did not change after the fix"
    assert _tripod_pixels(fixed) > n_hip, (n_hip, _tripod_pixels(fixed))
    assert "rknee" in _status(page)   # the truth table lists the new joint
    assert_no_failure_text(page)
