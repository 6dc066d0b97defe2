"""The checkers and helpers of notebook 13 (mocaptutor.lessons.nb13)."""
import numpy as np

from mocaptutor.lessons import nb13


def test_worst_marker_checker():
    assert nb13.check_worst_marker(None).ok is None
    assert nb13.check_worst_marker("rkne")
    assert not nb13.check_worst_marker("RANK")


def test_undefined_frames_checker():
    run_frames, fit_frames = nb13.straight_leg_undefined()
    assert run_frames > 50 and fit_frames == 0
    assert nb13.check_undefined_frames((run_frames, 0))
    assert not nb13.check_undefined_frames((0, run_frames))
    assert nb13.check_undefined_frames("x").ok is False
    assert nb13.check_undefined_frames(None).ok is None


def test_helpers_change_only_what_they_say():
    tr = nb13.trial("walk.c3d").trial
    lost = nb13.gap(tr, "RANK", 5, 10)
    assert np.isnan(lost.markers["RANK"][5:10]).all() and np.isfinite(lost.markers["RANK"][10]).all()
    shaken = nb13.noisy(tr, "RHIP", mm=5.0)
    d = (shaken.markers["RHIP"] - tr.markers["RHIP"]) * 25.4
    assert 4.0 < d.std() < 6.0
    assert all(np.array_equal(shaken.markers[k], tr.markers[k]) for k in tr.markers if k != "RHIP")
    assert "rknee" in nb13.table({"a": {j: 1.0 for j in nb13.JOINTS}})


def test_checkers_never_raise_on_garbage():
    for answer in ["", "abc", [], {}, object(), float("nan"), -1e300, True, (1, 2, 3)]:
        for check in (nb13.check_worst_marker, nb13.check_undefined_frames):
            fb = check(answer)
            assert fb.ok is False and fb.message
