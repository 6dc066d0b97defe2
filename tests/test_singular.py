"""orient's singular cases (section 13.5.3): exactly the degenerate frames, under each policy."""
import numpy as np

from mocaptutor.frames import Marker, last_good_index, orient, parse_axis
from mocaptutor.singular import runs, singular_measure, describe_frames


def orient_basis(p1, p2, p3, **options):
    """frames.orient with x+ at p2 and y+ towards p3: its x and y columns are e1 and e2."""
    m, sing = orient(Marker.captured(p1), Marker.captured(p2), parse_axis("x+"), Marker.captured(p3),
                     parse_axis("y+"), **options)
    return m.orientation[:, :, 0], m.orientation[:, :, 1], sing


def straightening(n=11):
    """p1 at the origin, p2 straight down; p3 swings through the line p1-p2 at frame 5."""
    ang = np.radians(np.linspace(-10, 10, n))
    p1 = np.zeros((n, 3))
    p2 = np.tile([0.0, -1.0, 0.0], (n, 1))
    p3 = np.stack([np.zeros(n), np.cos(ang), np.sin(ang)], axis=1)  # up, tilting in z
    return p1, p2, p3


def test_measure_is_sine_of_the_angle():
    p1, p2, p3 = straightening()
    s = singular_measure(p1, p2, p3)
    np.testing.assert_allclose(s, np.abs(np.sin(np.radians(np.linspace(-10, 10, 11)))), atol=1e-15)


def test_collinear_frame_is_found_and_only_it():
    p1, p2, p3 = straightening()
    e1, e2, sing = orient_basis(p1, p2, p3, tol=1e-3)
    assert np.flatnonzero(sing).tolist() == [5]
    assert np.isnan(e2[5]).all() and np.isfinite(e2[np.arange(11) != 5]).all()


def test_tolerance_widens_the_band():
    p1, p2, p3 = straightening()
    # frames at -2, 0, +2 degrees have sine < sin(3 deg)
    _, _, sing = orient_basis(p1, p2, p3, tol=np.sin(np.radians(3)))
    assert np.flatnonzero(sing).tolist() == [4, 5, 6]


def test_coincident_points():
    p1, p2, p3 = straightening()
    p2[3] = p1[3]
    p3[7] = p1[7]
    e1, e2, sing = orient_basis(p1, p2, p3)
    assert np.flatnonzero(sing).tolist() == [3, 5, 7]
    assert np.isnan(e1[3]).all()


def test_hold_uses_last_good_second_axis():
    p1, p2, p3 = straightening()
    e1, e2, sing = orient_basis(p1, p2, p3, policy="hold")
    assert sing[5]
    np.testing.assert_allclose(e2[5], e2[4])


def test_hold_with_no_good_frame_before_stays_nan():
    p1, p2, p3 = straightening()
    p3[0] = [0, 1, 0]
    e1, e2, sing = orient_basis(p1, p2, p3, policy="hold")
    assert sing[0] and np.isnan(e2[0]).all()


def test_hold_coincident_keeps_whole_frame():
    p1, p2, p3 = straightening()
    p2[6] = p1[6]
    e1, e2, sing = orient_basis(p1, p2, p3, policy="hold")
    np.testing.assert_allclose(e1[6], e1[4])
    np.testing.assert_allclose(e2[6], e2[4])


def test_missing_data_is_nan_not_singular():
    p1, p2, p3 = straightening()
    p3[2] = np.nan
    e1, e2, sing = orient_basis(p1, p2, p3)
    assert not sing[2] and np.isnan(e2[2]).all()


def test_runs_and_describe():
    m = np.array([0, 1, 1, 0, 1, 0, 0, 1], bool)
    assert runs(m) == [(1, 3), (4, 5), (7, 8)]
    assert describe_frames(np.flatnonzero(m), first_frame=1) == "2-3, 5, 8"
    assert last_good_index(np.array([0, 1, 0, 0, 1], bool)).tolist() == [-1, 1, 1, 1, 4]
