"""Marker placement and capture artefacts."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mocaptutor.synth import perform
from mocaptutor.synth.body import Body
from mocaptutor.synth.markers import clusters, corrupt, full_markers, marker_set


def test_full_set_names_are_unique_upper_case():
    names = [m.name for m in full_markers(Body.default())]
    assert len(names) == len(set(names))
    assert all(n.isupper() or n in ("C7", "T10") for n in names)
    for n in ("RHIP", "LHIP", "LBAK", "RKNE", "LKNE", "RANK", "LANK", "RTOE", "RHEE", "RFHD", "RWRA", "LFIN"):
        assert n in names


def test_chapter_numbers_are_right_for_the_markers():
    p = perform("walk", seconds=1.0, rate=60, seed=2)
    t, m = p.truth, p.trial
    np.testing.assert_allclose(0.5 * (m["RHIP"] + m["LHIP"]), t.position("root"), atol=1e-12)
    R = t.orientation("root")
    # hip joints 6 in from the root along the pelvis x axis
    np.testing.assert_allclose(t.position("rhips"), t.position("root") + 6 * R[:, :, 0], atol=1e-12)
    # LBAK 45 degrees up from the back direction in the pelvis y-z plane
    d = np.einsum("fji,fj->fi", R, m["LBAK"] - t.position("root"))
    np.testing.assert_allclose(d[:, 0], 0, atol=1e-12)
    np.testing.assert_allclose(np.degrees(np.arctan2(d[:, 1], d[:, 2])), 45.0)
    # knee and ankle markers 2 in along the lateral axis (x right, -x left)
    np.testing.assert_allclose(m["RKNE"] - t.position("rknee"), 2 * t.orientation("rknee")[:, :, 0], atol=1e-12)
    np.testing.assert_allclose(m["LKNE"] - t.position("lknee"), -2 * t.orientation("lknee")[:, :, 0], atol=1e-12)
    np.testing.assert_allclose(m["RANK"] - t.position("rankle"), 2 * t.orientation("rknee")[:, :, 0], atol=1e-12)


def test_clusters_are_non_collinear_and_named_by_four_letters():
    for c in clusters(Body.default()):
        A, B, C = (np.array(m.offset) for m in c.markers())
        assert np.linalg.norm(np.cross(B - A, C - A)) > 1.0
        assert all(len(m.name) == 4 and m.name.isupper() for m in c.markers())
    names = [m.name for m in marker_set(Body.default(), "both")]
    assert len(names) == len(set(names))
    with pytest.raises(ValueError):
        marker_set(Body.default(), "sparse")


@settings(max_examples=20, deadline=None)
@given(st.floats(0.1, 5.0), st.integers(0, 2**31))
def test_noise_has_the_requested_size(noise_mm, seed):
    clean = {f"M{i}": np.zeros((400, 3)) for i in range(5)}
    out = corrupt(clean, np.random.default_rng(seed), 100.0, noise_mm=noise_mm, mm_per_unit=25.4)
    sd = np.std(np.concatenate(list(out.values()))) * 25.4
    assert 0.9 * noise_mm < sd < 1.1 * noise_mm
    assert all(np.all(v == 0) for v in clean.values())  # inputs untouched


def test_tissue_artefact_is_smooth_and_bounded():
    clean = {"A": np.zeros((500, 3))}
    out = corrupt(clean, np.random.default_rng(0), 100.0, tissue_mm=5.0, mm_per_unit=1.0)["A"]
    assert np.abs(out).max() <= 5.0 + 1e-9 and np.abs(out).max() > 1.0
    assert np.abs(np.diff(out, axis=0)).max() < 0.7  # mm per frame: low frequency


def test_gaps_random_and_explicit():
    p = perform("walk", seconds=1.0, rate=100, gaps=4, seed=1)
    assert sum(p.trial.gaps().values()) >= 4 * 5
    q = perform("walk", seconds=1.0, rate=100, gaps={"RKNE": [(10, 20)]})
    assert q.trial.gaps()["RKNE"] == 10 and np.isnan(q.trial["RKNE"][10:20]).all()
    assert np.isfinite(q.truth.markers["RKNE"]).all()  # the truth keeps the clean marker


def test_misplaced_marker_moves_in_its_segment_frame():
    a = perform("walk", seconds=0.5, rate=60, seed=1)
    b = perform("walk", seconds=0.5, rate=60, seed=1, misplace={"RKNE": (0, 0, -25.4)})
    d = b.trial["RKNE"] - a.trial["RKNE"]
    np.testing.assert_allclose(d, -a.truth.orientation("rhips")[:, :, 2], atol=1e-12)
    np.testing.assert_array_equal(b.trial["LKNE"], a.trial["LKNE"])
    c = perform("walk", seconds=0.5, rate=60, seed=1, misplace="RANK")
    np.testing.assert_allclose(np.linalg.norm(c.trial["RANK"] - a.trial["RANK"], axis=1), 20 / 25.4)
    with pytest.raises(KeyError):
        perform("walk", seconds=0.5, misplace="XXXX")


def test_noise_does_not_change_the_motion():
    a = perform("walk", seconds=1.0, seed=5)
    b = perform("walk", seconds=1.0, seed=5, noise_mm=2.0)
    np.testing.assert_array_equal(a.truth.angles("rknee"), b.truth.angles("rknee"))
    err = np.concatenate([b.trial[k] - a.trial[k] for k in a.trial.markers]) * 25.4
    assert 1.8 < err.std() < 2.2
