"""Trials: shapes, units and sub-ranges."""
import numpy as np
import pytest

import mocaptutor as mt
from mocaptutor.trial import unit_scale, normalize_units


def test_from_arrays_and_units():
    t = mt.Trial.from_arrays({"A": np.ones((4, 3)), "B": np.zeros((4, 3))}, rate=120.0, units="in")
    assert (t.n_frames, t.labels, t.rate) == (4, ["A", "B"], 120.0)
    mm = t.to_units("mm")
    np.testing.assert_allclose(mm["A"], 25.4)
    assert t.to_units("in") is t
    np.testing.assert_allclose(t.time, [0, 1 / 120, 2 / 120, 3 / 120])
    assert unit_scale("m", "cm") == 100 and normalize_units("Millimeters") == "mm"


def test_gaps_and_frames():
    a = np.ones((5, 3))
    a[1] = np.nan
    t = mt.Trial.from_arrays({"A": a}, first_frame=10)
    assert t.gaps() == {"A": 1}
    sub = t.frames(2, 4)
    assert sub.n_frames == 2 and sub.first_frame == 12


@pytest.mark.parametrize("args", [(0, 0), (5, 2), (7, None), (-1, -1)])
def test_frames_that_select_nothing_are_an_error(args):
    """A 0-frame sub-range would run to an empty result without a word, which a 0-frame file never does."""
    t = mt.Trial.from_arrays({"A": np.ones((5, 3))}, source="t.c3d")
    with pytest.raises(mt.DataError, match=r"t.c3d: frames\(.*\) selects no frame of its 5"):
        t.frames(*args)


@pytest.mark.parametrize("step", [0, -1, 1.5, True])
def test_frames_step_is_a_whole_number_of_at_least_one(step):
    t = mt.Trial.from_arrays({"A": np.ones((5, 3))}, source="t.c3d")
    with pytest.raises(mt.DataError, match="the step must be a whole number >= 1"):
        t.frames(0, None, step)
    assert t.frames(0, None, 2).n_frames == 3 and t.frames(0, None, np.int64(2)).rate == 50.0


@pytest.mark.parametrize("bad,words", [({"A": np.ones((3, 2))}, "shape"), ({"A": np.ones((3, 3)), "B": np.ones((2, 3))}, "frames")])
def test_bad_shapes(bad, words):
    with pytest.raises(mt.DataError, match=words):
        mt.Trial.from_arrays(bad)


def test_bad_units_and_rate():
    with pytest.raises(ValueError):
        mt.Trial.from_arrays({"A": np.ones((1, 3))}, units="parsec")
    with pytest.raises(mt.DataError, match="rate"):
        mt.Trial.from_arrays({"A": np.ones((1, 3))}, rate=0)


def test_up_axis_survives_conversions():
    t = mt.Trial.from_arrays({"A": np.ones((4, 3))}, units="mm", up="z")
    assert t.to_units("in").up == "z" and t.frames(1, 3).up == "z"


def test_markers_are_stored_column_major():
    t = mt.Trial.from_arrays({"A": np.arange(12.0).reshape(4, 3)})
    assert t["A"].flags.f_contiguous
    np.testing.assert_array_equal(t["A"], np.arange(12.0).reshape(4, 3))
