"""Ground truth and the C3D round trip."""
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import mocaptutor as mt
from mocaptutor.io.c3d import read_c3d
from mocaptutor.synth import Body, load, perform, true_params


def test_truth_api():
    p = perform("walk", seconds=0.5, rate=60, seed=1)
    t = p.truth
    assert p.trial.units == "in" and p.trial.n_frames == 30 and p.trial.subject == {}
    assert t.position("rknee").shape == (30, 3)
    assert t.orientation("rknee").shape == (30, 3, 3)
    assert t.angles("rknee").shape == (30, 3)
    assert t.angles("rtoe").tolist() == np.zeros((30, 3)).tolist()
    assert t.joint("rknee").parent == "rhips" and t.joint("rknee").sequence == "ZXY"
    assert t.params["hip_width"] == 6 and t.params["thigh"] == 15 and t.params["shin"] == 14
    assert t.params["knee_offset"] == 2 and t.params["root_tilt"] == 45
    with pytest.raises(KeyError):
        t.angles("tail")
    # angles in another sequence describe the same rotation
    a = t.angles("rhips", "XYZ")
    from scipy.spatial.transform import Rotation
    R = np.swapaxes(t.orientation("root"), 1, 2) @ t.orientation("rhips")
    np.testing.assert_allclose(Rotation.from_euler("XYZ", a, degrees=True).as_matrix(), R, atol=1e-12)


def test_units():
    a = perform("walk", seconds=0.5, rate=60, seed=1)
    b = perform("walk", seconds=0.5, rate=60, seed=1, units="mm")
    assert b.trial.units == "mm" and b.truth.units == "mm"
    np.testing.assert_allclose(b.trial["RKNE"], a.trial["RKNE"] * 25.4)
    np.testing.assert_allclose(b.truth.position("rknee"), a.truth.position("rknee") * 25.4)
    assert b.truth.params["thigh"] == 15  # parameters stay in inches, as the scripts declare


def test_params_of_the_scripts_are_the_true_ones():
    truth = true_params(Body.default())
    for name in ("full_body", "chapter_leg"):
        s = mt.load_script(Path(__file__).resolve().parents[1] / "data" / "scripts" / f"{name}.mcs")
        for k, v in s.params.items():
            assert truth[k] == pytest.approx(v), (name, k)


def _roundtrip(p, tmp_path):
    path = tmp_path / "t.c3d"
    p.save(path)
    q = load(path)
    for k, a in p.trial.markers.items():
        b = q.trial.markers[k]
        np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
        np.testing.assert_allclose(b, a, rtol=1e-6, atol=1e-5)
    assert set(q.trial.markers) == set(p.trial.markers)
    for j in p.truth.names:
        np.testing.assert_allclose(q.truth.position(j), p.truth.position(j), rtol=1e-6, atol=1e-5)
        np.testing.assert_allclose(q.truth.angles(j), p.truth.angles(j), rtol=1e-6, atol=1e-4)
        np.testing.assert_allclose(q.truth.orientation(j), p.truth.orientation(j), atol=1e-6)
    assert q.truth.params == p.truth.params
    assert q.truth.joints == p.truth.joints
    assert q.settings == p.settings
    assert q.trial.rate == p.trial.rate
    return path, q


@pytest.mark.parametrize("motion", ["walk", "random", "straight_leg"])
def test_c3d_roundtrip_within_float32(motion, tmp_path):
    p = perform(motion, seconds=1.0, rate=100, markers="both", noise_mm=0.5, gaps=2, seed=2)
    path, q = _roundtrip(p, tmp_path)
    # the file is an ordinary C3D: a generic reader sees markers in mm, truth as points and angles
    t = read_c3d(path)
    assert t.units == "mm"
    assert "rkneeJC" in t.markers and "rkneeAngles" in t.outputs
    np.testing.assert_allclose(t.markers["rkneeJC"], p.truth.position("rknee") * 25.4, rtol=1e-6, atol=1e-3)


@settings(max_examples=5, deadline=None)
@given(st.sampled_from(["walk", "squat", "rom", "calibration"]), st.integers(0, 10_000))
def test_c3d_roundtrip_any_seed(tmp_path_factory, motion, seed):
    p = perform(motion, seconds=0.3, rate=50, seed=seed, markers="cluster")
    _roundtrip(p, tmp_path_factory.mktemp("rt"))


def test_load_refuses_other_files(tmp_path):
    from mocaptutor.io.c3d import write_trial

    path = tmp_path / "plain.c3d"
    write_trial(mt.Trial.from_arrays({"A": np.zeros((3, 3)) + 1}, rate=10, units="mm"), path)
    with pytest.raises(mt.DataError, match="SYNTH"):
        load(path)
