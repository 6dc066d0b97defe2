"""Markers with coordinate frames and the five building blocks (section 13.5.1).

A *marker* here is a coordinate system: a position ``p`` of shape (F, 3) and an
orientation ``R`` of shape (F, 3, 3) whose **columns** are the marker's unit x, y
and z axes written in lab coordinates. Captured ("real") markers have no
orientation of their own; they get the identity, and no operation relies on it
except ``position``, which hands the orientation of its second marker on.

Every function works on all frames at once and never changes its inputs: it
returns new arrays (or the same orientation array, when the orientation does not
change, to save memory).

The chapter's axis tokens are ``x+ x- y+ y- z+ z-`` (any case). An
:class:`Axis` holds the letter's index (0, 1, 2) and the sign (+1 or -1).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .singular import orient_basis

__all__ = [
    "Axis",
    "parse_axis",
    "identity",
    "position",
    "move",
    "orient",
    "rotate",
    "copy",
    "chord",
    "matrix_from_axis_angle",
]

_LETTERS = "xyz"


class Axis(NamedTuple):
    """A signed axis of a marker's frame, as written in a script (``y-``)."""

    index: int  # 0 = x, 1 = y, 2 = z
    sign: int  # +1 or -1

    @property
    def letter(self) -> str:
        return _LETTERS[self.index]

    def __str__(self) -> str:
        return self.letter + ("+" if self.sign > 0 else "-")


def parse_axis(token: str) -> Axis:
    """Read an axis token such as ``'x+'`` or ``'Y-'``.

    Raises
    ------
    ValueError
        If the token is not one of ``x+ x- y+ y- z+ z-`` (any case).
    """
    t = token.strip().lower()
    if len(t) != 2 or t[0] not in _LETTERS or t[1] not in "+-":
        raise ValueError(f"{token!r} is not an axis; write one of x+ x- y+ y- z+ z-")
    return Axis(_LETTERS.index(t[0]), 1 if t[1] == "+" else -1)


def identity(n_frames: int) -> np.ndarray:
    """Identity orientations for ``n_frames`` frames, shape (F, 3, 3), read-only view."""
    return np.broadcast_to(np.eye(3), (n_frames, 3, 3))


def matrix_from_axis_angle(axis: int, degrees) -> np.ndarray:
    """Rotation matrix about a coordinate axis by ``degrees`` (right-hand rule).

    Parameters
    ----------
    axis : int
        0, 1 or 2 for x, y, z.
    degrees : float or array, shape (F,)

    Returns
    -------
    R : array, shape (3, 3) or (F, 3, 3)
    """
    a = np.radians(np.asarray(degrees, dtype=float))
    c, s = np.cos(a), np.sin(a)
    R = np.zeros(a.shape + (3, 3))
    i, j = (axis + 1) % 3, (axis + 2) % 3
    R[..., axis, axis] = 1.0
    R[..., i, i] = c
    R[..., j, j] = c
    R[..., i, j] = -s
    R[..., j, i] = s
    return R


# --- the five building blocks -------------------------------------------------------------


def position(p2: np.ndarray, R2: np.ndarray, p3: np.ndarray, t: float):
    """``position m1 m2 m3 t``: put m1 on the line from m2 to m3.

    p1 = p2 + t (p3 - p2), and m1 takes m2's orientation (always, also when m1
    existed before; the second pass relies on it).

    Parameters
    ----------
    p2, p3 : array, shape (F, 3)
    R2 : array, shape (F, 3, 3)
    t : float
        Portion of the way from m2 to m3 (0.5 = half way).

    Returns
    -------
    p1 : array, shape (F, 3)
    R1 : array, shape (F, 3, 3)
        ``R2`` itself (not a copy).

    With t = 0 (or 1) p1 *is* the array p2 (or p3): no operation changes its
    inputs, so sharing is safe and saves a copy.
    """
    if t == 0.0:
        p1 = p2
    elif t == 1.0:
        p1 = p3
    else:
        p1 = p3 - p2
        p1 *= t
        p1 += p2
    return p1, R2


def move(p: np.ndarray, R: np.ndarray, offset) -> np.ndarray:
    """``move m x y z``: displace m by (x, y, z) measured along its own axes.

    Parameters
    ----------
    p : array, shape (F, 3)
    R : array, shape (F, 3, 3)
    offset : sequence of 3 floats

    Returns
    -------
    p : array, shape (F, 3)
        p + R @ offset. The orientation does not change.
    """
    out = None
    for axis, d in enumerate(offset):
        d = float(d)
        if d:
            step = R[:, :, axis] * d
            if out is None:
                out = np.add(p, step, out=step)
            else:
                out += step
    if out is None:  # move by zero: the same position, except where the frame is undefined (NaN)
        undefined = np.isnan(R[:, 0, 0])
        if not undefined.any():
            return p
        out = np.array(p, order="F", copy=True)
        out[undefined] = np.nan
    return out


def orient(p1, p2, a1: Axis, p3, a2: Axis, tol: float = 1e-3, hold=None):
    """``orient m1 m2 a1 m3 a2``: aim axis a1 at m2, turn axis a2 towards m3.

    The signed axis ``a1`` of m1 points exactly at m2. The signed axis ``a2`` is
    the part of (p3 - p1) orthogonal to it, made unit (Gram-Schmidt: as close to
    m3 as it can be). The third axis completes a right-handed frame. The
    position does not change.

    Parameters
    ----------
    p1, p2, p3 : array, shape (F, 3)
    a1, a2 : Axis
        Must name different letters.
    tol : float
        Frames where the sine of the angle between p2 - p1 and p3 - p1 is below
        ``tol`` (or where a point coincides with p1) are singular.
    hold : None or "hold"
        With ``"hold"``, singular frames reuse the last good frame's second-axis
        direction (see :func:`mocaptutor.singular.orient_basis`).

    Returns
    -------
    R : array, shape (F, 3, 3)
        NaN in singular frames that could not be resolved.
    singular : array of bool, shape (F,)
        Frames where the three points did not determine the frame.
    """
    if a1.index == a2.index:
        raise ValueError(f"orient needs two different axes, got {a1} and {a2}")
    R = np.empty(np.shape(p1)[:-1] + (3, 3), order="F")
    e1, e2 = R[..., :, a1.index], R[..., :, a2.index]
    _, _, singular = orient_basis(p1, p2, p3, tol=tol, hold=hold, out=(e1, e2))
    complete_frame(R, a1, a2)
    return R, singular


def complete_frame(R: np.ndarray, a1: Axis, a2: Axis) -> np.ndarray:
    """Finish a frame in place whose columns a1, a2 hold the unit directions e1, e2.

    Applies the axes' signs and fills the third column by the right-hand rule
    (see :func:`frame_from_axes`). Returns R.
    """
    i, j = a1.index, a2.index
    ci, cj = R[..., :, i], R[..., :, j]
    if a1.sign < 0:
        np.negative(ci, out=ci)
    if a2.sign < 0:
        np.negative(cj, out=cj)
    k = 3 - i - j
    if (j - i) % 3 == 1:  # (i, j, k) cyclic: x y z, y z x, z x y
        _cross(ci, cj, out=R[..., :, k])
    else:
        _cross(cj, ci, out=R[..., :, k])
    return R


def frame_from_axes(e1: np.ndarray, a1: Axis, e2: np.ndarray, a2: Axis) -> np.ndarray:
    """Build the orientation whose signed axes a1, a2 are the unit vectors e1, e2.

    e1, e2 : array, shape (F, 3), orthonormal. The third column is the cross
    product that makes the frame right-handed: for axes (i, j, k) in cyclic order
    col_k = col_i x col_j, otherwise col_k = col_j x col_i.

    Returns an (F, 3, 3) array in column-major memory order, so that each
    entry R[:, r, c] is contiguous over frames (fast for the other operations).
    """
    i, j = a1.index, a2.index
    k = 3 - i - j
    R = np.empty(e1.shape[:-1] + (3, 3), order="F")
    ci = R[..., :, i]
    cj = R[..., :, j]
    np.multiply(e1, a1.sign, out=ci)
    np.multiply(e2, a2.sign, out=cj)
    if (j - i) % 3 == 1:  # (i, j, k) cyclic: x y z, y z x, z x y
        _cross(ci, cj, out=R[..., :, k])
    else:
        _cross(cj, ci, out=R[..., :, k])
    return R


def rotate(R: np.ndarray, axis: Axis, degrees: float) -> np.ndarray:
    """``rotate m a deg``: turn m about its own axis a by deg (right-hand rule).

    ``x-`` turns the other way: R' = R @ Rot(axis letter, sign * deg). The
    axis itself stays; the other two columns turn in their plane.

    Parameters
    ----------
    R : array, shape (F, 3, 3)

    Returns
    -------
    R : array, shape (F, 3, 3)
    """
    i = axis.index
    a = np.radians(axis.sign * float(degrees))
    c, s = np.cos(a), np.sin(a)
    j, k = (i + 1) % 3, (i + 2) % 3
    out = np.empty(R.shape, order="F")
    out[..., :, i] = R[..., :, i]
    # columns j and k of R @ Rot_i(a): ( c*Rj + s*Rk , -s*Rj + c*Rk )
    Rj, Rk = R[..., :, j], R[..., :, k]
    np.multiply(Rj, c, out=out[..., :, j])
    out[..., :, j] += s * Rk
    np.multiply(Rk, c, out=out[..., :, k])
    out[..., :, k] -= s * Rj
    return out


def copy(p2: np.ndarray, R2: np.ndarray):
    """``copy m1 m2``: m1 gets m2's position and orientation (returned as is)."""
    return p2, R2


def chord(pj, pt, ps, delta: float):
    """Plug-in Gait's joint-centre construction, as a building block.

    Places a point at distance ``delta`` from J such that (point - J) is at a
    right angle to (T - point), in the plane of J, T and S, on the side away
    from S (for the knee: medial of the knee marker when S is the thigh wand):
    with X = T - J, P = X x (S - J), E = unit(X x P),
    point = J + (delta^2/|X|^2) X + delta sqrt(1 - delta^2/|X|^2) E.

    Parameters
    ----------
    pj, pt, ps : array, shape (F, 3)
        J (e.g. the knee marker), T (e.g. the hip joint centre), S (e.g. the thigh wand).
    delta : float
        Distance from J (knee width / 2 + marker radius).

    Returns
    -------
    p : array, shape (F, 3)
    bad : array of bool, shape (F,)
        Frames where |T - J| < delta or the three points are collinear.
    """
    X = pt - pj
    P = _cross(X, ps - pj)
    E = _cross(X, P)
    nE = np.sqrt(np.einsum("fi,fi->f", E, E))
    x2 = np.einsum("fi,fi->f", X, X)
    ratio = delta * delta / x2
    with np.errstate(invalid="ignore", divide="ignore"):
        bad = (ratio > 1.0) | (nE <= 1e-12 * np.maximum(x2, 1e-300))
        E = E / nE[:, None]
        p = pj + ratio[:, None] * X + (delta * np.sqrt(1.0 - ratio))[:, None] * E
    p[bad] = np.nan
    return p, bad


def _cross(a: np.ndarray, b: np.ndarray, out=None) -> np.ndarray:
    """Cross product of (F, 3) arrays, written out (faster than np.cross on column-major rows)."""
    if out is None:
        out = np.empty(np.broadcast_shapes(a.shape, b.shape), order="F")
    tmp = np.empty(out.shape[:-1])
    for c in range(3):
        i, j = (c + 1) % 3, (c + 2) % 3
        np.multiply(a[..., i], b[..., j], out=out[..., c])
        np.multiply(a[..., j], b[..., i], out=tmp)
        out[..., c] -= tmp
    return out
