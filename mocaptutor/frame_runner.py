"""The chapter's "frame at a time" (section 13.5.7), written to be read.

Every frame goes through the whole script before the next one starts. A marker
is a 3-vector p and a 3x3 matrix R whose columns are its axes, and each
command is the few lines of arithmetic that section 13.5.1 describes. It is
slow on purpose: it is the reference that the vectorised engine in
:mod:`mocaptutor.runner` is tested against (both give the same numbers, to
round-off), and the place to read what each command does to one frame.
"""
from __future__ import annotations

import numpy as np

from . import frames as fr
from .result import SingularReport, Step, _Marker
from .script.commands import Chord, Copy, Move, Orient, Position, Rotate
from .singular import singular_error

# The same operations, written for one frame: p is a 3-vector, R a 3x3 matrix whose columns are
# the marker's axes. It is slow on purpose: it is the readable reference for the vector engine.


def _frame_orient(p1, p2, p3, tol):
    """One frame of orient's Gram-Schmidt: (e2 or None, singular?, e1 or None)."""
    u = p2 - p1
    w = p3 - p1
    nu = np.sqrt(u @ u)
    nw = np.sqrt(w @ w)
    scale = max(nu, nw)
    if not (np.isfinite(nu) and np.isfinite(nw)):
        return None, False, None  # a missing marker: NaN, not singular
    if nu <= 1e-12 * scale:
        return None, True, None  # the aim point is on top of the origin
    e1 = u / nu
    v = w - (w @ e1) * e1
    nv = np.sqrt(v @ v)
    if nw <= 1e-12 * scale or nv < tol * nw:
        return None, True, e1  # on one line (or the third point on top of the origin)
    return v / nv, False, e1


def _frame_axes(e1, a1, e2, a2):
    """Columns a1 = e1, a2 = e2 and the third by the right-hand rule."""
    R = np.zeros((3, 3))
    R[:, a1.index] = a1.sign * e1
    R[:, a2.index] = a2.sign * e2
    k = 3 - a1.index - a2.index
    if (a2.index - a1.index) % 3 == 1:
        R[:, k] = np.cross(R[:, a1.index], R[:, a2.index])
    else:
        R[:, k] = np.cross(R[:, a2.index], R[:, a1.index])
    return R


def run_frames(script, trial, plan):
    """Run a planned script one frame at a time; returns (steps, state, reports) like the vector engine."""
    F = trial.n_frames
    nan3 = np.full(3, np.nan)
    nan33 = np.full((3, 3), np.nan)
    outs = {i: (np.empty((F, 3)), np.empty((F, 3, 3)), np.zeros(F, bool), np.zeros(F, bool)) for i, *_ in plan}
    last_good = {}  # orient command index -> (e1, e2) of its last good frame (for hold)
    for f in range(F):
        pos = {n: trial.markers[n][f] for n in trial.markers}
        rot = {}
        flag = {}
        for i, c, nums, policy, tol in plan:
            def P(n):
                return pos[n]

            def Rm(n):
                return rot.get(n, np.eye(3))

            def S(n):
                return flag.get(n, False)

            new_s = False
            if isinstance(c, Position):
                t = nums[0]
                if t == 0.0:
                    p = P(c.m2).copy()
                elif t == 1.0:
                    p = P(c.m3).copy()
                else:
                    p = P(c.m2) + t * (P(c.m3) - P(c.m2))
                R = Rm(c.m2)
                s = S(c.m2) or (S(c.m3) and t != 0.0)
            elif isinstance(c, Move):
                p = P(c.target) + Rm(c.target) @ np.array(nums)
                R = Rm(c.target)
                s = S(c.target)
            elif isinstance(c, Rotate):
                p = P(c.target)
                R = Rm(c.target) @ fr.matrix_from_axis_angle(c.axis.index, c.axis.sign * nums[0])
                s = S(c.target)
            elif isinstance(c, Copy):
                p, R, s = P(c.source), Rm(c.source), S(c.source)
            elif isinstance(c, Chord):
                J, T, Sx = P(c.j), P(c.t), P(c.s)
                X = T - J
                E = np.cross(X, np.cross(X, Sx - J))
                ratio = nums[0] ** 2 / (X @ X)
                nE = np.sqrt(E @ E)
                if ratio > 1.0 or nE <= 1e-12 * (X @ X):  # hip closer than delta, or on one line
                    if policy == "error":
                        raise singular_error(script, trial, c, np.arange(F) == f)
                    p, new_s = nan3, True
                else:
                    p = J + ratio * X + nums[0] * np.sqrt(1.0 - ratio) * E / nE
                R = Rm(c.j)
                s = S(c.j) or S(c.t) or S(c.s) or new_s
            elif isinstance(c, Orient):
                p1, p2, p3 = P(c.target), P(c.m2), P(c.m3)
                e2, sing, e1 = _frame_orient(p1, p2, p3, tol)
                s = S(c.target) or S(c.m2) or S(c.m3) or sing
                new_s = sing
                if sing:
                    if policy == "error":
                        raise singular_error(script, trial, c, np.arange(F) == f)
                    if policy == "hold" and i in last_good:
                        g1, g2 = last_good[i]
                        if e1 is None:  # the aim point coincides: keep the whole last good frame
                            e1, e2 = g1, g2
                        else:
                            v = g2 - (g2 @ e1) * e1
                            nv = np.sqrt(v @ v)
                            e2 = v / nv if nv >= tol else None
                    elif policy == "fallback":
                        fe2, fsing, fe1 = _frame_orient(p1, p2, P(c.fallback), tol)
                        if not fsing and fe2 is not None:
                            e1, e2 = fe1, fe2
                            s = s or S(c.fallback)
                elif e2 is not None:
                    last_good[i] = (e1, e2)
                R = _frame_axes(e1, c.a1, e2, c.a2) if (e2 is not None and e1 is not None) else nan33
                p = p1
            pos[c.target], rot[c.target], flag[c.target] = p, R, s
            op, oR, os_, on = outs[i]
            op[f], oR[f], os_[f], on[f] = p, R, s, new_s
    steps, state, reports = [], {}, []
    for i, c, nums, policy, tol in plan:
        p, R, s, new_s = outs[i]
        steps.append(Step(i, c, p, R, s, new_s, ()))
        for a in (p, R, s, new_s):
            a.flags.writeable = False
        state[c.target] = _Marker(p, R, s, i)
        if new_s.any():
            resolved = int((new_s & np.isfinite(R).all(axis=(1, 2))).sum()) if policy in ("hold", "fallback") else 0
            if isinstance(c, Chord):
                resolved = 0
                policy = "flag"
            reports.append(SingularReport(c.line, c.text, c.target, np.flatnonzero(new_s), policy, resolved,
                                          trial.first_frame))
    return steps, state, reports
