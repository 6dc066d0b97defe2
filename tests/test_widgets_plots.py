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


def _png_pixels(png):
    import io
    import zlib

    from PIL import Image

    # zlib checks the Adler-32 of the joined bands; PIL the chunk CRCs
    png = bytes(png)
    idat = png[png.index(b"IDAT") + 4:png.index(b"IEND") - 8]
    zlib.decompress(idat)
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def test_banded_png_round_trips_and_recompresses_only_changed_bands():
    from mocaptutor.widgets import BandedPNG

    rng = np.random.default_rng(0)
    img = np.full((100, 30, 4), 255, np.uint8)
    img[10:20, 5:9, :3] = rng.integers(0, 255, (10, 4, 3))
    enc = BandedPNG(band=16)
    np.testing.assert_array_equal(_png_pixels(enc.encode(img)), img[..., :3])
    assert enc.counters["bands"] == 7
    img[90:95, 1:3, 0] = 7                                    # only the last band
    np.testing.assert_array_equal(_png_pixels(enc.encode(img)), img[..., :3])
    assert enc.counters["bands"] == 8 and enc.counters["bands_kept"] == 6


def _many():
    t = np.arange(1000) / 100
    joints = [f"j{i}" for i in range(5)]
    ang = {j: np.c_[np.sin(t + i), np.cos(2 * t + i), t] * (10 + 5 * i) for i, j in enumerate(joints)}
    sing = {j: (t > 2 + i) & (t < 3 + i) for i, j in enumerate(joints)}
    p = AnglePlots(joints, t, ang, truth={j: a + 3 for j, a in ang.items()}, singular=sing)
    return t, ang, sing, p


def test_partial_redraws_match_a_full_redraw_pixel_for_pixel():
    t, ang, sing, p = _many()
    for step in range(4):
        new = dict(ang, j1=ang["j1"] * (1 + step % 2), j3=ang["j3"] + 60 * (step % 2))
        p.update(new, singular=dict(sing, j4=(t > step) & (t < step + 1)))
        p.set_frame(100 * step)
        np.testing.assert_array_equal(_png_pixels(p.image.value),
                                      np.asarray(p.figure.canvas.buffer_rgba())[..., :3])
    shown = np.asarray(p.figure.canvas.buffer_rgba()).copy()
    p.redraw()
    np.testing.assert_array_equal(np.asarray(p.figure.canvas.buffer_rgba()), shown)


def test_only_changed_axes_are_redrawn():
    t, ang, sing, p = _many()
    before = p.counters["line_draws"]
    p.update(dict(ang, j2=ang["j2"] + 1.0), singular=sing)
    assert p.counters["line_draws"] == before + 1
    p.update(dict(ang, j2=ang["j2"] + 1.0), singular=sing)     # nothing new
    assert p.counters["line_draws"] == before + 1
    assert p.counters["full_draws"] == 1


def test_y_limits_grow_at_once_and_do_not_flip_back_and_forth():
    t, ang, sing, p = _many()
    ax = p.axes["j0"]
    lo, hi = ax.get_ylim()
    assert lo % 10 == 0 and hi % 10 == 0
    big = dict(ang, j0=ang["j0"] * 4)
    p.update(big, singular=sing)
    grown = ax.get_ylim()
    assert grown[0] < lo and grown[1] > hi
    for _ in range(6):                      # a slider moved back and forth
        p.update(ang, singular=sing)
        assert ax.get_ylim() == grown
        p.update(big, singular=sing)
        assert ax.get_ylim() == grown
    for k in range(AnglePlots.SHRINK_AFTER):   # moved among small values: shrinks in the end
        p.update(dict(ang, j0=ang["j0"] + 0.01 * k), singular=sing)
    assert ax.get_ylim() == (lo, hi)


def test_axes_redrawn_with_wider_tick_labels_leave_nothing_behind():
    t, ang, sing, p = _many()
    p.update(dict(ang, j1=ang["j1"] * 30), singular=sing)   # "-1000" instead of "-20"
    p.update(dict(ang, j1=ang["j1"] * 30 + 0.5), singular=sing)
    for k in range(AnglePlots.SHRINK_AFTER):                # and back to narrow labels
        p.update(dict(ang, j1=ang["j1"] + 0.01 * k), singular=sing)
    assert p.counters["axes_draws"] >= 2
    shown = np.asarray(p.figure.canvas.buffer_rgba()).copy()
    p.redraw()
    np.testing.assert_array_equal(np.asarray(p.figure.canvas.buffer_rgba()), shown)


def test_angle_colours_follow_the_axis_like_the_tripods():
    from mocaptutor.widgets.plots import _colours

    red, green, blue = "#d62728", "#2ca02c", "#1f5fd4"
    assert _colours("ZXY") == [blue, red, green]
    assert _colours("xyz") == [red, green, blue]
    assert len(set(_colours("ZXZ"))) == 3


# --- colours follow the axis letters -------------------------------------------------------
from matplotlib.colors import to_hex  # noqa: E402

from mocaptutor.angles import SEQUENCES  # noqa: E402
from mocaptutor.widgets.plots import AXIS_COLOURS, axis_colours  # noqa: E402

RED, GREEN, BLUE = "#d62728", "#2ca02c", "#1f5fd4"


def test_the_course_colours_are_x_red_y_green_z_blue():
    assert AXIS_COLOURS == {"X": RED, "Y": GREEN, "Z": BLUE}


@pytest.mark.parametrize("seq", SEQUENCES)
def test_every_sequence_colours_each_angle_by_its_axis(seq):
    t = np.arange(20) / 10
    p = AnglePlots(["j"], t, {"j": np.c_[t, t, t]}, sequences={"j": seq})
    got = [to_hex(ln.get_color()) for ln in p.lines["j"]]
    letters = seq.upper()
    for k, c in enumerate(letters):
        if c in letters[:k]:                 # a proper Euler sequence's repeated axis: grey
            assert got[k] == "#7f7f7f"
        else:
            assert got[k] == AXIS_COLOURS[c], (seq, k, got)
    assert [ln.get_label() for ln in p.lines["j"]] == list(seq)


NAMED = """\
units in
position root A B 0
orient root B y+ C z+
position knee B C 0
orient knee C y- A z+
joint root
joint knee root
angles KneeFlexion root knee ZXY sign=-++ order=213
angles KneeYXZ root knee YXZ order=132
angles KneeZXZ root knee ZXZ order=321
"""


@pytest.mark.parametrize("name,letters,labels", [
    ("KneeFlexion", "XZY", ["flexion (-X)", "abduction (Z)", "rotation (Y)"]),
    ("KneeYXZ", "YZX", ["flexion (Y)", "abduction (Z)", "rotation (X)"]),
    ("KneeZXZ", "ZXZ", ["flexion (Z)", "abduction (X)", "rotation (Z)"]),
    ("knee", "ZXY", ["Z", "X", "Y"]),
])
def test_named_outputs_carry_their_names_and_the_colours_of_their_axes(name, letters, labels):
    import mocaptutor as mt
    from mocaptutor.widgets import angle_plots
    from mocaptutor.widgets.data import angle_axes

    script = mt.parse_script(NAMED)
    assert angle_axes(script, name) == (letters, labels)
    f = 6
    rng = np.random.default_rng(0)
    trial = mt.Trial.from_arrays({"A": rng.normal(size=(f, 3)) + [0, 30, 0],
                                  "B": rng.normal(size=(f, 3)) + [0, 15, 0],
                                  "C": rng.normal(size=(f, 3)) + [1, 0, 3]}, rate=10.0)
    p = angle_plots(mt.run(script, trial), joints=[name])
    got = [to_hex(ln.get_color()) for ln in p.lines[name]]
    assert got == axis_colours(letters)
    for k, c in enumerate(letters):
        if c not in letters[:k]:
            assert got[k] == AXIS_COLOURS[c]
    assert [ln.get_label() for ln in p.lines[name]] == labels
