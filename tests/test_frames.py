"""The five building blocks on hand-computed cases, and their invariants (section 13.5.1)."""
import itertools

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays

from mocaptutor import frames as fr
from mocaptutor.frames import Axis, parse_axis

AXES = [a + s for a in "xyz" for s in "+-"]
PAIRS = [(a, b) for a, b in itertools.product(AXES, AXES) if a[0] != b[0]]


def v(*rows):
    return np.array(rows, dtype=float)


def M(p, R=None):
    """A marker at positions p, shape (F, 3), turned by R (the identity if not given)."""
    p = np.asarray(p, float)
    return fr.Marker(p, fr.identity(len(p)) if R is None else R, np.zeros(len(p), bool))


def orient(p1, p2, a1, p3, a2, **options):
    """frames.orient on markers at these positions: (orientation, singular frames)."""
    m, s = fr.orient(M(p1), M(p2), a1, M(p3), a2, **options)
    return m.orientation, s


def rotate(R, axis, degrees):
    """frames.rotate on a marker turned by R: its new orientation."""
    return fr.rotate(M(np.zeros((len(R), 3)), R), axis, degrees).orientation


def test_parse_axis_any_case():
    assert parse_axis("Y-") == Axis(1, -1)
    assert parse_axis("x+") == Axis(0, 1)
    assert str(parse_axis("Z+")) == "z+"
    for bad in ["x", "w+", "x*", "+x", "xx", ""]:
        with pytest.raises(ValueError):
            parse_axis(bad)


def test_there_are_24_axis_pairs():
    assert len(PAIRS) == 24


def test_position_midpoint_takes_second_markers_orientation():
    R2 = fr.matrix_from_axis_angle(2, [30.0])
    p, R, _ = fr.position(M(v([2, 0, 0]), R2), M(v([0, 4, 0])), 0.5)
    np.testing.assert_allclose(p, [[1, 2, 0]])
    assert R is R2


def test_position_portion_zero_and_one():
    p2, p3 = v([1, 2, 3]), v([4, 5, 6])
    np.testing.assert_array_equal(fr.position(M(p2), M(p3), 0.0)[0], p2)
    np.testing.assert_allclose(fr.position(M(p2), M(p3), 1.0)[0], p3)


def test_move_is_measured_in_the_markers_own_frame():
    R = fr.matrix_from_axis_angle(2, [90.0])  # x -> y, y -> -x
    p = fr.move(M(v([1, 1, 1]), R), (6, 0, 0)).position
    np.testing.assert_allclose(p, [[1, 7, 1]], atol=1e-12)
    p = fr.move(M(v([0, 0, 0]), R), (0, -15, 0)).position
    np.testing.assert_allclose(p, [[15, 0, 0]], atol=1e-12)


def test_rotate_root_x_plus_45_turns_z_down_to_back():
    # orient root RHIP x+ LBAK z+ with LBAK up and back: z = (0, 1, 1)/sqrt 2
    R, s = orient(v([0, 0, 0]), v([8, 0, 0]), parse_axis("x+"), v([0, 1, 1]), parse_axis("z+"))
    assert not s.any()
    np.testing.assert_allclose(R[0][:, 2], [0, np.sqrt(0.5), np.sqrt(0.5)])
    R2 = rotate(R, parse_axis("x+"), 45)
    np.testing.assert_allclose(R2[0], np.eye(3), atol=1e-15)
    # x- turns the other way
    R3 = rotate(R2, parse_axis("x-"), 45)
    np.testing.assert_allclose(R3, R, atol=1e-15)


def test_copy_returns_both():
    m = M(v([1, 2, 3]))
    assert fr.copy(m) == m


def test_orient_knee_example_by_hand():
    # knee marker at (8,-12,-9), ankle marker straight below, hip marker up and back
    R, s = orient(v([8, -12, -9]), v([8, -26, -9]), parse_axis("Y-"), v([8, 0, 0]), parse_axis("Z+"))
    np.testing.assert_allclose(R[0], np.eye(3), atol=1e-15)
    # the second pass's Z- flips z and with it x
    R, s = orient(v([6, -12, -9]), v([6, -26, -9]), parse_axis("Y-"), v([6, 0, 0]), parse_axis("Z-"))
    np.testing.assert_allclose(R[0], np.diag([-1.0, 1.0, -1.0]), atol=1e-15)


@pytest.mark.parametrize("a1,a2", PAIRS)
def test_orient_all_24_pairs(a1, a2):
    rng = np.random.default_rng(hash((a1, a2)) % 2**32)
    p1, p2, p3 = (rng.normal(size=(50, 3)) for _ in range(3))
    A1, A2 = parse_axis(a1), parse_axis(a2)
    R, s = orient(p1, p2, A1, p3, A2)
    assert not s.any()
    _assert_rotation(R)
    e1 = (p2 - p1) / np.linalg.norm(p2 - p1, axis=1, keepdims=True)
    np.testing.assert_allclose(A1.sign * R[:, :, A1.index], e1, atol=1e-12)
    # a2 lies in the plane of the three points, on m3's side
    w = p3 - p1
    ax2 = A2.sign * R[:, :, A2.index]
    assert (np.einsum("fi,fi->f", ax2, w) > 0).all()
    third = 3 - A1.index - A2.index
    np.testing.assert_allclose(np.einsum("fi,fi->f", R[:, :, third], w), 0, atol=1e-12)


def test_orient_same_letter_is_an_error():
    with pytest.raises(ValueError):
        orient(v([0, 0, 0]), v([1, 0, 0]), parse_axis("x+"), v([0, 1, 0]), parse_axis("x-"))


def _assert_rotation(R):
    R = R.reshape(-1, 3, 3)
    np.testing.assert_allclose(np.swapaxes(R, 1, 2) @ R, np.broadcast_to(np.eye(3), R.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)


finite = st.floats(-100, 100, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(arrays(float, (3, 3), elements=finite), st.sampled_from(PAIRS))
def test_orient_gives_orthonormal_right_handed_frames(pts, pair):
    p1, p2, p3 = pts[None, 0], pts[None, 1], pts[None, 2]
    R, s = orient(p1, p2, parse_axis(pair[0]), p3, parse_axis(pair[1]))
    if s[0]:
        assert np.isnan(R).all()
    else:
        _assert_rotation(R)


@settings(max_examples=100, deadline=None)
@given(arrays(float, (4, 3), elements=finite), st.sampled_from(AXES), st.floats(-720, 720))
def test_rotate_keeps_frames_orthonormal(pts, axis, deg):
    R, s = orient(pts[None, 0], pts[None, 1], parse_axis("x+"), pts[None, 2], parse_axis("y+"))
    if s[0]:
        return
    R2 = rotate(R, parse_axis(axis), deg)
    _assert_rotation(R2)
    # rotating about an axis leaves that axis where it was
    i = "xyz".index(axis[0])
    np.testing.assert_allclose(R2[:, :, i], R[:, :, i], atol=1e-12)


def test_matrix_from_axis_angle_right_hand_rule():
    Rz = fr.matrix_from_axis_angle(2, 90.0)
    np.testing.assert_allclose(Rz @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    Rx = fr.matrix_from_axis_angle(0, 90.0)
    np.testing.assert_allclose(Rx @ [0, 1, 0], [0, 0, 1], atol=1e-15)
    Ry = fr.matrix_from_axis_angle(1, 90.0)
    np.testing.assert_allclose(Ry @ [0, 0, 1], [1, 0, 0], atol=1e-15)


def test_chord_by_hand():
    # J at the origin, T 10 up, S off to +x: delta 3 -> at right angles to T, on the side away from S
    m, bad = fr.chord(M(v([0, 0, 0])), M(v([0, 10, 0])), M(v([5, 5, 0])), 3.0)
    p = m.position
    assert not bad.any()
    d = p[0]
    np.testing.assert_allclose(np.linalg.norm(d), 3.0)
    np.testing.assert_allclose(d @ (np.array([0, 10, 0]) - d), 0, atol=1e-12)
    assert d[0] < 0 and abs(d[2]) < 1e-12
    # T closer than delta: undefined
    m, bad = fr.chord(M(v([0, 0, 0])), M(v([0, 1, 0])), M(v([5, 5, 0])), 3.0)
    p = m.position
    assert bad.all() and np.isnan(p).all()


def test_readme_shows_move_as_both_files_write_it():
    """The README's side-by-side `move` is the code that runs (docstrings left out)."""
    import inspect
    import re
    from pathlib import Path

    from mocaptutor import frame_runner

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    table = readme[readme.index("### One building block, twice"):]
    shown = re.findall(r"```python\n(.*?)```", table, re.S)[:2]

    def without_docstring(fn):
        lines = inspect.getsource(fn).splitlines(keepends=True)
        doc = fn.__code__.co_firstlineno
        start = next(i for i, ln in enumerate(lines) if ln.strip().startswith('"""'))
        end = next(i for i in range(start, len(lines)) if lines[i].rstrip().endswith('"""')
                   and (i > start or lines[i].count('"""') == 2))
        assert doc
        return "".join(lines[:start] + lines[end + 1:])

    assert shown == [without_docstring(fr.move), without_docstring(frame_runner.move)]
