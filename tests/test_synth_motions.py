"""Motions: ranges, smoothness, determinism."""
import numpy as np
import pytest

from mocaptutor.synth import perform
from mocaptutor.synth.motions import CALIBRATION_POSE, LIMITS, MOTIONS


@pytest.mark.parametrize("motion", sorted(MOTIONS))
def test_every_motion_is_seeded_finite_and_away_from_gimbal_lock(motion):
    a = perform(motion, seconds=1.0, rate=60, seed=4)
    b = perform(motion, seconds=1.0, rate=60, seed=4)
    for j in a.truth.names:
        x = a.truth.angles(j)
        assert np.isfinite(x).all()
        np.testing.assert_array_equal(x, b.truth.angles(j))
        assert np.abs(x[:, 1]).max() < 86  # the middle angle of ZXY
    for k in a.trial.markers:
        np.testing.assert_array_equal(a.trial[k], b.trial[k])


@pytest.mark.parametrize("motion", ["walk", "squat", "rom", "random"])
def test_motions_are_smooth(motion):
    p = perform(motion, seconds=2.0, rate=120, seed=1)
    for j in p.truth.names:
        step = np.abs(np.diff(p.truth.angles(j), axis=0)).max()
        assert step < 3.0, (j, step)  # degrees per frame at 120 Hz


def test_walk_ranges():
    p = perform("walk", seconds=2.2, rate=120, seed=0)
    knee = -p.truth.angles("rknee")[:, 1]
    hip = p.truth.angles("rhips")[:, 1]
    assert 4.5 <= knee.min() <= 8 and 55 <= knee.max() <= 66
    assert -25 <= hip.min() < -5 and 20 < hip.max() <= 30
    root = p.truth.position("root")
    assert root[-1, 2] < root[0, 2] - 80  # forward is -Z
    # left leg half a cycle behind the right
    assert np.corrcoef(p.truth.angles("rhips")[:, 1], p.truth.angles("lhips")[:, 1])[0, 1] < -0.8


def test_static_poses():
    f = perform("frankenstein", seconds=0.2, rate=50)
    for j in f.truth.names:
        assert np.all(f.truth.angles(j) == 0)
        np.testing.assert_allclose(f.truth.orientation(j), np.broadcast_to(np.eye(3), (10, 3, 3)))
    c = perform("calibration", seconds=0.2, rate=50)
    np.testing.assert_allclose(-c.truth.angles("rknee")[:, 1], CALIBRATION_POSE["knee_flex"])
    np.testing.assert_allclose(c.truth.angles("relbow")[:, 2], CALIBRATION_POSE["pronation"])
    np.testing.assert_allclose(c.truth.angles("lelbow")[:, 2], -CALIBRATION_POSE["pronation"])
    # legs in planes normal to the pelvis x axis (the planar-leg rules of 13.5.2 hold exactly)
    for j in ("rhips", "rknee", "lhips", "lknee"):
        np.testing.assert_allclose(c.truth.angles(j)[:, [0, 2]], 0, atol=1e-12)
    for S in "RL":
        xs = [c.trial[f"{S}{m}"][:, 0] for m in ("HIP", "KNE", "ANK")]
        np.testing.assert_allclose(xs[1], xs[0], atol=1e-12)
        np.testing.assert_allclose(xs[2], xs[0], atol=1e-12)
    # feet planted and flat
    np.testing.assert_allclose(c.truth.orientation("rankle")[0], np.eye(3), atol=1e-12)
    assert np.ptp(c.trial["RHEE"], axis=0).max() == 0


def test_squat_keeps_the_feet_flat_and_planted():
    p = perform("squat", seconds=3.0, rate=60)
    mid = 0.5 * (p.truth.position("rankle") + p.truth.position("lankle"))
    np.testing.assert_allclose(mid, np.broadcast_to([0, 3, 0], mid.shape), atol=1e-9)
    fy = p.truth.orientation("rankle")[:, :, 1]  # feet level: their y axis points up
    np.testing.assert_allclose(fy, np.broadcast_to([0, 1, 0], fy.shape), atol=1e-9)
    assert (-p.truth.angles("rknee")[:, 1]).max() > 75


def test_straight_leg_reaches_exact_extension():
    p = perform("straight_leg", seconds=2.0, rate=100)
    flex = -p.truth.angles("rknee")[:, 1]
    straight = flex == 0
    assert straight.sum() > 30
    run = np.flatnonzero(straight)
    assert np.all(np.diff(run) == 1)  # one contiguous stretch
    assert flex.max() == pytest.approx(25.0)


def test_random_stays_within_limits():
    p = perform("random", seconds=4.0, rate=50, seed=9)
    for name, lim in LIMITS.items():
        a = p.truth.angles(name)
        for c, (lo, hi) in enumerate(lim):
            assert a[:, c].min() >= lo - 1e-9 and a[:, c].max() <= hi + 1e-9
        if name not in ("root", "spine", "neck"):
            m = p.truth.angles("l" + name[1:])
            assert m[:, 0].max() <= -lim[0][0] + 1e-9 and m[:, 1].min() >= lim[1][0] - 1e-9


def test_unknown_motion():
    with pytest.raises(ValueError, match="unknown motion"):
        perform("moonwalk")
