"""Phase 2 (section 13.5.5): Euler angles for all 12 sequences, checked against scipy."""
import warnings

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.spatial.transform import Rotation

from mocaptutor.angles import (
    SEQUENCES, check_sequence, euler_from_matrix, joint_angles, matrix_from_euler, relative_orientation,
    unwrap_degrees,
)


def test_there_are_24_sequence_strings():
    assert len(SEQUENCES) == 24 and len(set(s.upper() for s in SEQUENCES)) == 12


@pytest.mark.parametrize("seq", SEQUENCES)
def test_matches_scipy_on_random_rotations(seq):
    rot = Rotation.random(500, random_state=7)
    ref = rot.as_euler(seq, degrees=True)
    mid = ref[:, 1]
    proper = seq[0].upper() == seq[2].upper()
    away = (np.abs(np.sin(np.radians(mid))) > 0.01) if proper else (np.abs(np.cos(np.radians(mid))) > 0.01)
    ang, gimbal = euler_from_matrix(rot.as_matrix(), seq, continuous=False)
    assert not gimbal[away].any()
    np.testing.assert_allclose(ang[away], ref[away], atol=1e-9)
    np.testing.assert_allclose(matrix_from_euler(seq, ref), rot.as_matrix(), atol=1e-12)


@pytest.mark.parametrize("seq", SEQUENCES)
def test_matrix_from_euler_matches_scipy(seq):
    a = np.random.default_rng(1).uniform(-170, 170, (100, 3))
    np.testing.assert_allclose(matrix_from_euler(seq, a), Rotation.from_euler(seq, a, degrees=True).as_matrix(),
                               atol=1e-12)


def test_upper_case_is_intrinsic():
    # ZXY intrinsic = Rz Rx Ry ; zxy extrinsic = Ry Rx Rz
    a = [30, 20, 10]
    Rz, Rx, Ry = (matrix_from_euler(c, [v, 0, 0] if c == "XYZ"[0] else [v, 0, 0]) for c, v in [("ZXY", 30), ("XYZ", 20), ("YXZ", 10)])
    np.testing.assert_allclose(matrix_from_euler("ZXY", a), Rz @ Rx @ Ry, atol=1e-15)
    np.testing.assert_allclose(matrix_from_euler("zxy", a), Ry @ Rx @ Rz, atol=1e-15)


@pytest.mark.parametrize("seq", SEQUENCES)
def test_gimbal_lock_is_flagged_not_a_crash(seq):
    proper = seq[0].upper() == seq[2].upper()
    for mid in ([0.0, 180.0] if proper else [90.0, -90.0]):
        R = matrix_from_euler(seq, [[25.0, mid, 15.0]])
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            ang, gimbal = euler_from_matrix(R, seq)
        assert gimbal.all()
        np.testing.assert_allclose(matrix_from_euler(seq, ang), R, atol=1e-9)


def test_continuous_through_180_degrees():
    t = np.linspace(0, 400, 801)
    R = matrix_from_euler("ZXY", np.stack([t, 10 + 0 * t, 5 + 0 * t], axis=1))
    ang, _ = euler_from_matrix(R, "ZXY")
    np.testing.assert_allclose(ang[:, 0], t, atol=1e-9)
    assert np.abs(np.diff(ang, axis=0)).max() < 1.0
    raw, _ = euler_from_matrix(R, "ZXY", continuous=False)
    assert np.abs(np.diff(raw[:, 0])).max() > 300  # the jump that continuity removes


def test_unwrap_skips_nan_frames():
    a = np.array([170.0, 179.0, np.nan, -175.0, -170.0])
    u = unwrap_degrees(a)
    np.testing.assert_allclose(u[[0, 1, 3, 4]], [170, 179, 185, 190])
    assert np.isnan(u[2])


def test_relative_orientation_is_parent_transpose_times_child():
    Rp = Rotation.random(20, random_state=2).as_matrix()
    Rl = Rotation.random(20, random_state=3).as_matrix()
    np.testing.assert_allclose(relative_orientation(Rp, Rp @ Rl), Rl, atol=1e-12)
    ang, _ = joint_angles(Rp @ Rl, "YXZ", Rp, continuous=False)
    np.testing.assert_allclose(ang, Rotation.from_matrix(Rl).as_euler("YXZ", degrees=True), atol=1e-9)


def test_nan_frames_give_nan_angles():
    R = np.full((2, 3, 3), np.nan)
    R[0] = np.eye(3)
    ang, gimbal = euler_from_matrix(R, "ZXY")
    assert np.isnan(ang[1]).all() and not gimbal[1]
    np.testing.assert_allclose(ang[0], 0)


@pytest.mark.parametrize("bad", ["ZZX", "XYW", "Zxy", "XY", 12])
def test_bad_sequences(bad):
    with pytest.raises(ValueError):
        check_sequence(bad)


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(SEQUENCES), st.lists(st.floats(-179, 179), min_size=3, max_size=3))
def test_round_trip_matrix(seq, a):
    R = matrix_from_euler(seq, a)
    ang, g = euler_from_matrix(R, seq)
    np.testing.assert_allclose(matrix_from_euler(seq, ang), R, atol=1e-9)


def test_angle_difference_folds_into_half_open_turn_and_keeps_nan():
    from mocaptutor.angles import angle_difference

    a = np.array([[350.0, 179.0, 10.0], [180.0, -180.0, 540.0]])
    b = np.array([[-10.0, -179.0, np.nan], [0.0, 0.0, 0.0]])
    d = angle_difference(a, b)
    assert d.shape == (2, 3)
    np.testing.assert_allclose(d[0, :2], [0.0, -2.0], atol=1e-12)
    assert np.isnan(d[0, 2])
    np.testing.assert_array_equal(d[1], [180.0, 180.0, 180.0])   # the half turn is +180
    assert angle_difference(-90.0, 90.0) == 180.0                  # scalars in, scalar out
    assert angle_difference(np.nextafter(180.0, 181.0), 0.0) <= 180.0
    x = np.random.default_rng(0).uniform(-2000, 2000, (1000, 3))
    y = np.random.default_rng(1).uniform(-2000, 2000, 3)          # broadcasts
    d = angle_difference(x, y)
    assert np.all((d > -180.0) & (d <= 180.0))
    turns = (x - y - d) / 360.0
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-9)
