"""Angle plots: in-place updates, shaded singular runs, cheap cursor redraws."""
import numpy as np
import pytest

pytest.importorskip("ipywidgets")

from mocaptutor.widgets import AnglePlots, runs


def test_runs():
    assert runs([]) == []
    assert runs([True, True, False, True]) == [(0, 2), (3, 4)]
    assert runs(np.zeros(4, bool)) == []
    assert runs(np.ones(3, bool)) == [(0, 3)]


def _plots():
    t = np.arange(200) / 100
    ang = {"rknee": np.c_[np.sin(t), np.cos(t), t] * 30}
    sing = {"rknee": (t > 0.5) & (t < 0.8)}
    return t, ang, sing, AnglePlots(["rknee"], t, ang, sequences={"rknee": "YXZ"},
                                    truth={"rknee": ang["rknee"] + 1}, singular=sing)


def test_plots_render_png_with_labels_and_shading():
    t, ang, sing, p = _plots()
    assert p.image.value[:8] == b"\x89PNG\r\n\x1a\n"
    assert [ln.get_label() for ln in p.lines["rknee"]] == ["Y", "X", "Z"]
    assert len(p._spans["rknee"]) == 1
    np.testing.assert_allclose(p.truth_lines["rknee"][0].get_ydata(), ang["rknee"][:, 0] + 1)


def test_update_changes_line_data_in_place():
    t, ang, sing, p = _plots()
    fig, line = p.figure, p.lines["rknee"][1]
    draws = p.counters["draws"]
    new = {"rknee": ang["rknee"] * 0.5}
    p.update(new, singular={"rknee": np.zeros_like(t, bool)})
    assert p.figure is fig and p.lines["rknee"][1] is line
    np.testing.assert_allclose(line.get_ydata(), new["rknee"][:, 1])
    assert p._spans["rknee"] == []
    assert p.counters["draws"] == draws + 1
    # truth was kept (None means "unchanged")
    np.testing.assert_allclose(p.truth_lines["rknee"][0].get_ydata(), ang["rknee"][:, 0] + 1)


def test_nan_angles_leave_gaps_and_do_not_crash():
    t, ang, sing, p = _plots()
    a = ang["rknee"].copy()
    a[50:80] = np.nan
    p.update({"rknee": a})
    a[:] = np.nan
    p.update({"rknee": a})
    assert p.image.value


def test_cursor_only_redraw_is_cheap_and_changes_the_image():
    t, ang, sing, p = _plots()
    before = p.image.value
    full = p.counters["full_draws"]
    p.set_frame(150)
    assert p.counters["cursor_draws"] == 1
    assert p.counters["full_draws"] == full
    assert p.image.value != before
    x = p.cursors["rknee"].get_xdata()
    assert x[0] == pytest.approx(t[150])
