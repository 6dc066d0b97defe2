"""When ``orient`` is undetermined (section 13.5.3).

Three points O, B, C fix a frame only when they span a plane. If B coincides
with O, or the three are (nearly) on one line, any direction around the line
would do and the frame is undetermined. We measure this in every frame by

    s = |(B - O) x (C - O)| / (|B - O| |C - O|),

the sine of the angle at O, and call the frame *singular* when s < tol (or when a
distance is zero). What then happens is a *policy*:

``flag`` (default)
    the frame is NaN and flagged; everything built from it is NaN and flagged too.
``hold``
    use the last good frame's second-axis direction (13.5.3 suggests looking
    beyond the current frame). Singular frames before the first good
    frame have nothing to hold and stay flagged (NaN), as they would when the
    frames are processed one at a time.
``fallback``
    use another marker as the third point in those frames (13.5.3 also
    suggests using more points).
``error``
    stop with a message naming the script line and the first singular frame.
"""
from __future__ import annotations

import numpy as np

POLICIES = ("flag", "hold", "fallback", "error")

#: Default threshold on the sine of the angle at the orient's origin (about 0.06 degrees).
DEFAULT_TOL = 1e-3


def _dot(a, b):
    """Row-wise dot product of (F, 3) arrays, written out (fast on column-major arrays)."""
    r = a[:, 0] * b[:, 0]
    t = a[:, 1] * b[:, 1]
    r += t
    np.multiply(a[:, 2], b[:, 2], out=t)
    r += t
    return r


def singular_measure(p1: np.ndarray, p2: np.ndarray, p3: np.ndarray) -> np.ndarray:
    """Sine of the angle between p2 - p1 and p3 - p1 in every frame.

    Parameters
    ----------
    p1, p2, p3 : array, shape (F, 3)

    Returns
    -------
    s : array, shape (F,)
        In [0, 1]; 0 where a point coincides with p1; NaN where an input is missing.
    """
    u = p2 - p1
    w = p3 - p1
    c = np.cross(u, w)
    num = np.sqrt(np.einsum("fi,fi->f", c, c))
    den = np.sqrt(np.einsum("fi,fi->f", u, u) * np.einsum("fi,fi->f", w, w))
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
    s[np.isnan(den)] = np.nan
    return s


def orient_basis(p1, p2, p3, tol: float = DEFAULT_TOL, hold=None, out=None):
    """The two unit directions of an ``orient``, frame by frame, and its singular frames.

    e1 = unit(p2 - p1); e2 = unit part of (p3 - p1) orthogonal to e1.

    Parameters
    ----------
    p1, p2, p3 : array, shape (F, 3)
    tol : float
        Sine threshold below which a frame is singular.
    hold : None or "hold"
        With ``"hold"``, a singular frame in which e1 is defined takes the last
        good frame's e2, made orthogonal to its own e1. Frames where p2
        coincides with p1 (no e1 at all) keep the whole last good frame. Frames
        before the first good frame stay NaN.
    out : (array, array), optional
        Two (F, 3) arrays to write e1 and e2 into (e.g. two columns of the
        orientation being built), so that no extra copy is made.

    Returns
    -------
    e1, e2 : array, shape (F, 3)
        NaN in singular frames that were not resolved.
    singular : array of bool, shape (F,)
        Every frame that was singular (resolved or not).
    """
    # Gram-Schmidt, one coordinate at a time and in place: the arrays are large, and every
    # temporary costs memory traffic.
    if out is None:
        e1, e2 = p2 - p1, p3 - p1
    else:
        e1, e2 = out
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
    if not degenerate.any() and not singular.any():
        return e1, e2, singular
    no_e1 = degenerate & (nu2 <= nw2)
    singular |= degenerate
    e1[no_e1] = np.nan
    e2[singular] = np.nan
    if hold == "hold":
        _hold(e1, e2, singular, no_e1, tol)
    # a frame that stays undetermined is wholly NaN, not half a frame
    e1[singular & np.isnan(e2).any(axis=1)] = np.nan
    return e1, e2, singular


def last_good_index(good: np.ndarray) -> np.ndarray:
    """For each frame, the index of the last good frame at or before it; -1 before the first."""
    n = good.shape[0]
    idx = np.where(good, np.arange(n), -1)
    np.maximum.accumulate(idx, out=idx)
    return idx


def _hold(e1, e2, singular, no_e1, tol):
    """Fill singular frames in place from the last good frame (see :func:`orient_basis`)."""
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


def check_tol(tol, what="tol") -> float:
    """``tol`` as a float, refused unless 0 < tol < 1 (a sine): NaN, 0 or less would switch detection off."""
    t = float(tol)
    if not 0.0 < t < 1.0:  # also False for NaN
        raise ValueError(f"{what} must be a sine between 0 and 1 (e.g. {DEFAULT_TOL:g}), got {t!r}; "
                         "0, a negative number or NaN would never flag a singular frame")
    return t


def runs(mask: np.ndarray):
    """Runs of True in a boolean series, as a list of (start, stop) index pairs (stop exclusive)."""
    m = np.concatenate(([False], np.asarray(mask, bool), [False]))
    d = np.flatnonzero(m[1:] != m[:-1])
    return list(zip(d[::2].tolist(), d[1::2].tolist()))


def describe_frames(frames, first_frame: int = 0, limit: int = 6) -> str:
    """Short text for a set of frame indices: ``'12-15, 40'`` (numbered from ``first_frame``)."""
    frames = np.asarray(frames)
    mask = np.zeros(int(frames.max()) + 1 if frames.size else 0, bool)
    mask[frames] = True
    parts = []
    for a, b in runs(mask):
        a, b = a + first_frame, b - 1 + first_frame
        parts.append(f"{a}" if a == b else f"{a}-{b}")
    more = "" if len(parts) <= limit else f", ... ({len(parts) - limit} more runs)"
    return ", ".join(parts[:limit]) + more


def singular_error(script, trial, c, mask):
    """The error a run raises under the ``error`` policy: it names the line and the first frame."""
    from .errors import SingularError

    idx = np.flatnonzero(mask)
    first = int(idx[0])
    return SingularError(
        f"{c.kind} is singular in {len(idx)} frame{'s' if len(idx) != 1 else ''}, first at frame "
        f"{first + trial.first_frame} (the points are on one line or coincide); choose policy=hold or "
        "a fallback marker, or check the markers there",
        c.line, c.column, script.source, frame=first + trial.first_frame)
