"""The chapter's "frame at a time" (section 13.5.7), written to be read.

Every frame goes through the whole script before the next one starts. A marker
is a 3-vector p and a 3x3 matrix R whose columns are its axes, and each
building block below is the few lines of arithmetic that section 13.5.1
describes, with the same name as its vectorised twin in :mod:`mocaptutor.frames`.
This module does not use those twins: it is the reference that the vector
engine in :mod:`mocaptutor.runner` is tested against (both give the same
numbers, to round-off). It is slow on purpose.
"""
from __future__ import annotations

import numpy as np

from .frames import Marker
from .result import Step
from .singular import report, singular_error
from .script.commands import Chord, Copy, Move, Orient, Position, Rotate

__all__ = ["position", "move", "orient", "rotate", "copy", "chord", "run_frames"]

NAN3 = np.full(3, np.nan)


def position(p2, R2, p3, t):
    """``position m1 m2 m3 t``: p1 = p2 + t (p3 - p2); m1 takes m2's orientation."""
    if t == 0.0:
        return p2, R2
    if t == 1.0:
        return p3, R2
    return p2 + t * (p3 - p2), R2


def move(p, R, offset):
    """``move m x y z``: p + R (x, y, z), a displacement along m's own axes."""
    return p + R @ np.array(offset)


def orient(p1, p2, a1, p3, a2, tol, held=None):
    """``orient m1 m2 a1 m3 a2`` in one frame: (R, singular?).

    Axis a1 points at p2; axis a2 is the unit part of p3 - p1 orthogonal to it;
    the third axis makes the frame right-handed. In a singular frame R is NaN,
    unless ``held`` (the last good frame of this command, for the ``hold``
    policy) gives the second direction (or, when p2 is on top of p1, the whole frame).
    """
    u, w = p2 - p1, p3 - p1
    nu, nw = np.sqrt(u @ u), np.sqrt(w @ w)
    if not (np.isfinite(nu) and np.isfinite(nw)):
        return np.full((3, 3), np.nan), False  # a missing marker: NaN, not singular
    e1 = e2 = None
    scale = max(nu, nw)
    if nu > 1e-12 * scale:  # else the aim point is on top of the origin
        e1 = u / nu
        v = w - (w @ e1) * e1
        nv = np.sqrt(v @ v)
        if nw > 1e-12 * scale and nv >= tol * nw:  # else on one line, or p3 on top of the origin
            e2 = v / nv
    singular = e2 is None
    if singular and held is not None:
        g1, g2 = a1.sign * held[:, a1.index], a2.sign * held[:, a2.index]
        if e1 is None:
            e1, e2 = g1, g2
        else:
            v = g2 - (g2 @ e1) * e1
            nv = np.sqrt(v @ v)
            e2 = v / nv if nv >= tol else None
    if e1 is None or e2 is None:
        return np.full((3, 3), np.nan), singular
    i, j = a1.index, a2.index
    R = np.zeros((3, 3))
    R[:, i], R[:, j] = a1.sign * e1, a2.sign * e2
    cyclic = (j - i) % 3 == 1  # x y z, y z x, z x y
    R[:, 3 - i - j] = np.cross(R[:, i], R[:, j]) if cyclic else np.cross(R[:, j], R[:, i])
    return R, singular


def rotate(R, axis, degrees):
    """``rotate m a deg``: R times the turn by (sign of a) * deg about a's letter (right-hand rule)."""
    a = np.radians(axis.sign * degrees)
    j, k = (axis.index + 1) % 3, (axis.index + 2) % 3
    turn = np.eye(3)
    turn[[j, k, j, k], [j, k, k, j]] = np.cos(a), np.cos(a), -np.sin(a), np.sin(a)
    return R @ turn


def copy(p2, R2):
    """``copy m1 m2``: m1 gets m2's position and orientation."""
    return p2, R2


def chord(pj, pt, ps, delta):
    """``chord NEW J T S DELTA`` in one frame: (point, bad?); see :func:`mocaptutor.frames.chord`."""
    X = pt - pj
    E = np.cross(X, np.cross(X, ps - pj))
    ratio = delta ** 2 / (X @ X)
    nE = np.sqrt(E @ E)
    if ratio > 1.0 or nE <= 1e-12 * (X @ X):  # T closer to J than delta, or the three on one line
        return NAN3, True
    return pj + ratio * X + delta * np.sqrt(1.0 - ratio) * E / nE, False


def run_frames(script, trial, plan):
    """Run a planned script one frame at a time; returns (steps, markers, reports) like the vector engine."""
    F = trial.n_frames
    outs = {pl.index: (np.empty((F, 3)), np.empty((F, 3, 3)), np.zeros(F, bool), np.zeros(F, bool))
            for pl in plan}
    last_good = {}  # orient command index -> R of its last good frame (for hold)
    for f in range(F):
        pos = {n: trial.markers[n][f] for n in trial.markers}
        rot, flag = {}, {}
        for pl in plan:
            c, nums = pl.command, pl.nums
            if pl.frames is not None and not pl.frames[f]:
                # not this frame (if=/unless=): the target keeps what it was, or is undefined
                if c.target not in pos:
                    pos[c.target], rot[c.target], flag[c.target] = NAN3, np.full((3, 3), np.nan), False
                op, oR, os_, on = outs[pl.index]
                op[f], oR[f], os_[f], on[f] = pos[c.target], rot.get(c.target, np.eye(3)), \
                    flag.get(c.target, False), False
                continue
            names = c.reads()
            P = [pos[n] for n in names]
            Rs = [rot.get(n, np.eye(3)) for n in names]
            S = [flag.get(n, False) for n in names]
            new = False
            if isinstance(c, Position):
                p, R = position(P[0], Rs[0], P[1], nums[0])
                s = S[0] or (S[1] and nums[0] != 0.0)
            elif isinstance(c, Move):
                p, R, s = move(P[0], Rs[0], nums), Rs[0], S[0]
            elif isinstance(c, Rotate):
                p, R, s = P[0], rotate(Rs[0], c.axis, nums[0]), S[0]
            elif isinstance(c, Copy):
                (p, R), s = copy(P[0], Rs[0]), S[0]
            elif isinstance(c, Chord):
                (p, new), R = chord(P[0], P[1], P[2], nums[0]), Rs[0]
                s = any(S) or new
            elif isinstance(c, Orient):
                held = last_good.get(pl.index) if pl.policy == "hold" else None
                p, (R, new) = P[0], orient(P[0], P[1], c.a1, P[2], c.a2, pl.tol, held)
                s = any(S[:3]) or new
                if new and pl.policy == "fallback":
                    R2, still = orient(P[0], P[1], c.a1, P[3], c.a2, pl.tol)
                    if not still:
                        R, s = R2, s or S[3]
                elif not new and np.isfinite(R).all():
                    last_good[pl.index] = R
            if new and pl.policy == "error":
                raise singular_error(script, trial, c, np.arange(F) == f)
            pos[c.target], rot[c.target], flag[c.target] = p, R, s
            op, oR, os_, on = outs[pl.index]
            op[f], oR[f], os_[f], on[f] = p, R, s, new
    steps, markers, reports = [], {}, []
    for pl in plan:
        p, R, s, new = outs[pl.index]
        for a in (p, R, s, new):
            a.flags.writeable = False
        markers[pl.command.target] = m = Marker(p, R, s)
        steps.append(Step(pl.index, pl.command, m, new, ()))
        rep = report(script, trial, pl.command, pl.policy, new, R)
        if rep is not None:
            reports.append(rep)
    return steps, markers, reports
