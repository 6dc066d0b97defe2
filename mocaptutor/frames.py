"""A marker is a coordinate system, and the six building blocks that make them (section 13.5.1).

This is the one place where each building block is written over all frames at once;
:mod:`mocaptutor.runner` calls these functions as they stand, and
:mod:`mocaptutor.frame_runner` writes the same six again for one frame, to read
first and to check these against.

A :class:`Marker` holds, in every frame, a position of shape (F, 3), an
orientation of shape (F, 3, 3) whose **columns** are the marker's unit x, y and z
axes written in lab coordinates, and a singular flag of shape (F,): the frame,
or something it was built from, was undetermined (section 13.5.3). Captured
markers have the identity orientation; no block relies on it except
``position``, which hands the orientation of its second marker on.

Every block takes markers and returns a new one; it never changes its inputs
and shares an input's array where it does not change it (to save memory).

The chapter's axis tokens are ``x+ x- y+ y- z+ z-`` (any case). An
:class:`Axis` holds the letter's index (0, 1, 2) and the sign (+1 or -1).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .singular import DEFAULT_TOL
from .tokens import Axis, parse_axis

__all__ = [
    "Marker",
    "Axis",
    "parse_axis",
    "identity",
    "position",
    "move",
    "orient",
    "rotate",
    "copy",
    "chord",
    "frame_from_axes",
    "last_good_index",
    "matrix_from_axis_angle",
]

class Marker(NamedTuple):
    """A marker in every frame: where it is, how it is turned, and where that is undetermined.

    Attributes
    ----------
    position : array, shape (F, 3)
    orientation : array, shape (F, 3, 3)
        Columns = the marker's x, y, z axes in lab coordinates.
    singular : bool array, shape (F,)
        Frames where this marker, or anything it was built from, was singular.
    """

    position: np.ndarray
    orientation: np.ndarray
    singular: np.ndarray

    @classmethod
    def captured(cls, position) -> "Marker":
        """A captured marker: its positions (a read-only view), the identity orientation, never singular."""
        p = np.asarray(position, dtype=float).view()
        s = np.zeros(p.shape[0], bool)
        p.flags.writeable = s.flags.writeable = False
        return cls(p, identity(p.shape[0]), s)

    def take(self, frames) -> "Marker":
        """The marker in some frames only (an index or mask over axis 0)."""
        return Marker(self.position[frames], self.orientation[frames], self.singular[frames])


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


# --- the building blocks ------------------------------------------------------------------


def position(m2: Marker, m3: Marker, t: float) -> Marker:
    """``position m1 m2 m3 t``: put m1 on the line from m2 to m3.

    p1 = p2 + t (p3 - p2), and m1 takes m2's orientation (always, also when m1
    existed before; the second pass relies on it). m1 is singular where m2 is,
    and where m3 is unless t = 0.

    With t = 0 (or 1) the position *is* the array p2 (or p3): no block changes
    its inputs, so sharing is safe and saves a copy.
    """
    p2, p3 = m2.position, m3.position
    if t == 0.0:
        return Marker(p2, m2.orientation, m2.singular)
    if t == 1.0:
        p1 = p3
    else:
        p1 = p3 - p2
        p1 *= t
        p1 += p2
    return Marker(p1, m2.orientation, m2.singular | m3.singular)


def move(m: Marker, offset) -> Marker:
    """``move m x y z``: displace m by (x, y, z) measured along its own axes.

    p = p + R @ offset; the orientation and the singular frames do not change.
    A frame whose orientation is undefined (NaN) gets an undefined position,
    also for a move by zero.
    """
    p, R = m.position, m.orientation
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
        out = p
        if undefined.any():
            out = np.array(p, order="F", copy=True)
            out[undefined] = np.nan
    return Marker(out, R, m.singular)


def orient(m1: Marker, m2: Marker, a1: Axis, m3: Marker, a2: Axis, policy: str = "flag",
           tol: float = DEFAULT_TOL, fallback: Marker | None = None):
    """``orient m1 m2 a1 m3 a2``: aim axis a1 at m2, turn axis a2 towards m3 (13.5.1, 13.5.3).

    The signed axis ``a1`` of m1 points exactly at m2: e1 = unit(p2 - p1). The
    signed axis ``a2`` is the part of (p3 - p1) orthogonal to it, made unit
    (Gram-Schmidt: as close to m3 as it can be). The third axis completes a
    right-handed frame. The position does not change.

    A frame is *singular* when the sine of the angle between p2 - p1 and
    p3 - p1 is below ``tol``, or a point coincides with p1
    (:func:`mocaptutor.singular.singular_measure` is the same measure).

    Parameters
    ----------
    m1, m2, m3 : Marker
    a1, a2 : Axis
        Must name different letters.
    policy : {"flag", "hold", "fallback", "error"}
        What singular frames get (see :mod:`mocaptutor.singular`): NaN (``flag``
        and ``error``; the runner raises for ``error``), the last good frame's
        second direction (``hold``; a frame whose p2 coincides with p1 keeps the
        whole last good frame, frames before the first good one stay NaN), or
        the frame built with ``fallback`` as the third point (``fallback``).
    tol : float
    fallback : Marker, optional
        Needed with ``policy="fallback"``.

    Returns
    -------
    m1 : Marker
        NaN orientation in singular frames the policy did not resolve; flagged
        in every singular frame (resolved or not) and where an input is flagged.
    singular : bool array, shape (F,)
        The frames this orient itself found singular.
    """
    if a1.index == a2.index:
        raise ValueError(f"orient needs two different axes, got {a1} and {a2}")
    p1, p2, p3 = m1.position, m2.position, m3.position
    R = np.empty(p1.shape[:-1] + (3, 3), order="F")
    # Gram-Schmidt, written straight into R's columns a1 and a2, one coordinate at a time and in
    # place: the arrays are large, and every temporary costs memory traffic.
    e1, e2 = R[:, :, a1.index], R[:, :, a2.index]
    np.subtract(p2, p1, out=e1)
    np.subtract(p3, p1, out=e2)
    nu2 = _dot(e1, e1)
    nw2 = _dot(e2, e2)
    with np.errstate(invalid="ignore", divide="ignore"):
        scratch = np.sqrt(nu2)
        e1 /= scratch[:, None]  # e1 = unit(p2 - p1)
        d = _dot(e2, e1)
        for c in range(3):  # v = w - (w . e1) e1
            np.multiply(d, e1[:, c], out=scratch)
            e2[:, c] -= scratch
        nv2 = _dot(e2, e2)
        # the sine of the angle at p1 is |v| / |w|: below tol is singular
        np.multiply(nw2, tol * tol, out=d)
        singular = nv2 < d
        np.sqrt(nv2, out=nv2)
        e2 /= nv2[:, None]  # e2 = unit(v)
        # a point on top of p1 (relative to the other one's distance)
        np.minimum(nu2, nw2, out=d)
        np.maximum(nu2, nw2, out=scratch)
        scratch *= 1e-24
        degenerate = d <= scratch
    if degenerate.any() or singular.any():
        no_e1 = degenerate & (nu2 <= nw2)
        singular |= degenerate
        e1[no_e1] = np.nan
        e2[singular] = np.nan
        if policy == "hold":
            _hold(e1, e2, singular, no_e1, tol)
        e1[singular & np.isnan(e2).any(axis=1)] = np.nan  # undetermined: wholly NaN, not half a frame
    _complete(R, a1, a2)
    flags = m1.singular | m2.singular | m3.singular | singular
    if policy == "fallback" and singular.any():
        if fallback is None:
            raise ValueError("orient's fallback policy needs a fallback marker")
        idx = np.flatnonzero(singular)
        other, still = orient(m1.take(idx), m2.take(idx), a1, fallback.take(idx), a2, tol=tol)
        idx, ok = idx[~still], ~still
        R[idx] = other.orientation[ok]
        flags[idx] |= other.singular[ok]
    return Marker(p1, R, flags), singular


def rotate(m: Marker, axis: Axis, degrees: float) -> Marker:
    """``rotate m a deg``: turn m about its own axis a by deg (right-hand rule).

    ``x-`` turns the other way: R' = R @ Rot(axis letter, sign * deg). The axis
    itself stays; the other two columns turn in their plane.
    """
    R = m.orientation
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
    return Marker(m.position, out, m.singular)


def copy(m2: Marker) -> Marker:
    """``copy m1 m2``: m1 gets m2's position, orientation and singular frames (the same arrays)."""
    return Marker(*m2)


def chord(j: Marker, t: Marker, s: Marker, delta: float):
    """``chord NEW J T S DELTA``: Plug-in Gait's joint-centre construction, as a building block.

    Places a point at distance ``delta`` from J such that (point - J) is at a
    right angle to (T - point), in the plane of J, T and S, on the side away
    from S (for the knee: medial of the knee marker when S is the thigh wand):
    with X = T - J, P = X x (S - J), E = unit(X x P),
    point = J + (delta^2/|X|^2) X + delta sqrt(1 - delta^2/|X|^2) E.
    The new marker takes J's orientation.

    Parameters
    ----------
    j, t, s : Marker
        J (e.g. the knee marker), T (e.g. the hip joint centre), S (e.g. the thigh wand).
    delta : float
        Distance from J (knee width / 2 + marker radius).

    Returns
    -------
    new : Marker
        NaN (and flagged) in the bad frames.
    bad : bool array, shape (F,)
        Frames where |T - J| < delta or the three points are collinear.
    """
    pj = j.position
    X = t.position - pj
    P = _cross(X, s.position - pj)
    E = _cross(X, P)
    nE = np.sqrt(np.einsum("fi,fi->f", E, E))
    x2 = np.einsum("fi,fi->f", X, X)
    ratio = delta * delta / x2
    with np.errstate(invalid="ignore", divide="ignore"):
        bad = (ratio > 1.0) | (nE <= 1e-12 * np.maximum(x2, 1e-300))
        E = E / nE[:, None]
        p = pj + ratio[:, None] * X + (delta * np.sqrt(1.0 - ratio))[:, None] * E
    p[bad] = np.nan
    return Marker(p, j.orientation, j.singular | t.singular | s.singular | bad), bad


# --- the parts of orient --------------------------------------------------------------------


def frame_from_axes(e1: np.ndarray, a1: Axis, e2: np.ndarray, a2: Axis) -> np.ndarray:
    """The orientation whose signed axes a1, a2 are the orthonormal vectors e1, e2, shape (F, 3).

    Returns an (F, 3, 3) array, right-handed (see :func:`orient`, which builds its
    frames the same way).
    """
    R = np.empty(e1.shape[:-1] + (3, 3), order="F")
    R[..., :, a1.index] = e1
    R[..., :, a2.index] = e2
    return _complete(R, a1, a2)


def _complete(R: np.ndarray, a1: Axis, a2: Axis) -> np.ndarray:
    """The right-hand completion: finish in place a frame whose columns a1, a2 hold e1, e2.

    Applies the axes' signs and fills the third column: for axes (i, j, k) in
    cyclic order col_k = col_i x col_j, otherwise col_k = col_j x col_i.
    R is column-major, so that each entry R[:, r, c] is contiguous over frames.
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


def last_good_index(good: np.ndarray) -> np.ndarray:
    """For each frame, the index of the last good frame at or before it; -1 before the first."""
    n = good.shape[0]
    idx = np.where(good, np.arange(n), -1)
    np.maximum.accumulate(idx, out=idx)
    return idx


def _hold(e1, e2, singular, no_e1, tol):
    """``hold``: fill singular frames of e1, e2 in place from the last good frame (see :func:`orient`)."""
    good = ~singular & np.isfinite(e2).all(axis=1)
    if not good.any():
        return
    src = last_good_index(good)
    bad = np.flatnonzero(singular & (src >= 0))
    # no first axis: keep the whole last good frame
    gone = no_e1[bad]
    if gone.any():
        b = bad[gone]
        e1[b] = e1[src[b]]
        e2[b] = e2[src[b]]
    b = bad[~gone]
    if b.size:
        d = e2[src[b]]
        v = d - np.einsum("fi,fi->f", d, e1[b])[:, None] * e1[b]
        nv = np.sqrt(np.einsum("fi,fi->f", v, v))
        ok = nv >= tol
        with np.errstate(invalid="ignore", divide="ignore"):
            e2[b] = np.where(ok[:, None], v / nv[:, None], np.nan)


def _dot(a, b):
    """Row-wise dot product of (F, 3) arrays, written out (fast on column-major arrays)."""
    r = a[:, 0] * b[:, 0]
    t = a[:, 1] * b[:, 1]
    r += t
    np.multiply(a[:, 2], b[:, 2], out=t)
    r += t
    return r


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
