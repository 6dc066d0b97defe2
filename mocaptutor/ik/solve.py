"""The fit itself: every frame, the root position and all joint angles that bring the model's
markers closest to the captured ones (least squares, scipy.optimize.least_squares).

Per frame the unknowns are the root's position (3), the root's orientation against the lab
and every joint's angles (3 each, in the joint's own Euler sequence; fewer for a hinge). The
residual is, for every marker seen in that frame, the model marker minus the captured one; a
missing marker simply has no rows. Two more terms are optional or tiny:

- ``smooth`` > 0 adds ``sqrt(smooth) · (model markers − the previous frame's model markers)``
  for every marker: a weight on how fast the skeleton's markers move, the "information from
  other times" of section 13.5.7 (frame at a time), in the markers' own units;
- a very small pull (``1e-6`` per radian, scaled by the bone lengths) towards the
  processor's angles of the same frame, so that an angle no seen marker can tell (a hand
  whose markers are all missing) keeps the processor's value, or the previous frame's,
  instead of wandering. Where the markers decide, its effect is far below 1e-6 degrees.

Each frame starts from the previous frame's answer; the first frame, and any frame whose fit
comes out clearly worse than its neighbours', starts (again) from the two-pass result.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares
from threadpoolctl import threadpool_limits

from ..errors import DataError
from ..script import as_script
from .fit import Fit
from .model import build_model

__all__ = ["solve"]

#: Weight of the pull towards the processor's angles, per radian, times the median bone length.
PRIOR = 1e-6

#: A frame is re-fitted from the two-pass start when its marker RMS exceeds this many times the
#: median of the last ten frames' (plus 1e-4 of the median bone length, so that round-off on
#: exact data never counts) and the start is defined.
RESTART = 3.0


def _run(script, trial, params):
    from ..runner import run

    return run(script, trial, params=params)


class _Frame:
    """Residual and Jacobian of one frame, sharing one evaluation of the kinematics."""

    def __init__(self, model, obs, q_ref, prev_markers, smooth, prior):
        self.ch = model.chain
        self.free = np.flatnonzero(model.free.ravel())
        self.cols = np.concatenate([np.arange(3), 3 + self.free])
        self.vis = np.isfinite(obs).all(axis=1)
        self.obs = obs[self.vis]
        self.q_ref = q_ref.ravel()[self.free]
        self.prev = prev_markers if smooth > 0 else None
        self.s = np.sqrt(smooth)
        self.prior = prior
        self._x = None

    def unpack(self, x):
        q = np.zeros(self.ch.offset.shape)
        q.flat[self.free] = x[3:]
        return x[:3], q

    def _eval(self, x):
        if self._x is None or not np.array_equal(x, self._x):
            root, q = self.unpack(x)
            p, R, axes = self.ch.pose(root, q)
            self._x = np.array(x)
            self._state = p, R, axes, self.ch.marker_positions(p, R)
        return self._state

    def residual(self, x):
        *_, xm = self._eval(x)
        parts = [(xm[self.vis] - self.obs).ravel()]
        if self.prev is not None:
            parts.append(self.s * (xm - self.prev).ravel())
        parts.append(self.prior * (x[3:] - self.q_ref))
        return np.concatenate(parts)

    def jacobian(self, x):
        p, R, axes, xm = self._eval(x)
        J = self.ch.jacobian(xm, p, axes)[:, self.cols]
        n = J.shape[1]
        Jm = J.reshape(-1, 3, n)[self.vis].reshape(-1, n)
        parts = [Jm]
        if self.prev is not None:
            parts.append(self.s * J)
        P = np.zeros((n - 3, n))
        P[:, 3:] = self.prior * np.eye(n - 3)
        parts.append(P)
        return np.concatenate(parts)


def _warm_start(model, r2):
    """Root position (F, 3) and angles (F, K, 3) radians of a two-pass run (NaN where undefined)."""
    ch = model.chain
    root = np.asarray(r2.position(ch.names[0]), float)
    q = np.stack([np.radians(r2.angles(n)) for n in ch.names], axis=1)
    q[:, ~model.free] = 0.0
    return root, q


def solve(script, trial, *, calibration=None, known="zero", smooth: float = 0.0, params=None, hinge=(),
          limits=None, markers=None, segments=None, max_spread=None, model=None, max_nfev: int = 50) -> Fit:
    """Inverse kinematics of the script's whole skeleton, frame by frame.

    Parameters
    ----------
    script : Script or path
        Its pass-2 ``joint`` lines give the skeleton, its bone vectors the offsets.
    trial : Trial
        The captured markers (converted to the script's units).
    calibration : path, Trial or Performance, optional
        A trial of a known pose (a C3D path, e.g. ``"data/synthetic/calibration.c3d"``) from
        which the marker offsets are taken; without it they come from the two-pass run of
        ``trial`` itself.
    known : "zero", "truth", list of "JOINT=A,B,C" or dict
        The calibration trial's pose as ``mocaptutor calibrate --known`` names it: every
        angle zero (a static trial taken as the script's zero pose, as in 13.5.6), the truth
        stored in a synthetic file, or angles per joint (degrees, the joint's sequence).
    smooth : float
        Weight of the temporal smoothness term (0: every frame on its own).
    params : dict, optional
        Script parameters.
    hinge : iterable of str or dict of str to str
        Joints that turn about one of their axes only (default ``x``): ``hinge=["rknee", "lknee"]``.
    limits : dict of str to array (3, 2), optional
        Per joint, the lowest and highest value of each angle (degrees).
    markers : list of str, optional
        Markers to use (default: all that are ever seen).
    segments : dict of str to str, optional
        The segment (joint) that carries a marker, where the automatic choice should not decide.
    max_spread : float, optional
        Leave out markers that move more than this fraction of the median bone length in every
        segment (default :data:`mocaptutor.ik.model.MAX_SPREAD`).
    model : Model, optional
        A model from :func:`mocaptutor.ik.build_model` (then the options above that build one
        are ignored): its skeleton and marker offsets are fitted to ``trial``, which may be
        another trial of the same performer.
    max_nfev : int
        Function evaluations allowed per frame.

    Returns
    -------
    Fit
        ``position``, ``orientation``, ``angles`` ... as a run's Result, plus ``residual`` (F,)
        and ``marker_residuals`` (F, M).

    Examples
    --------
    >>> import mocaptutor as mt
    >>> fit = mt.ik.solve("data/scripts/full_body.mcs", mt.synth.load("data/synthetic/walk.c3d").trial,
    ...                   calibration="data/synthetic/calibration.c3d", known="truth")  # doctest: +SKIP
    >>> fit.angles("rknee").shape, float(fit.residual.max()) < 1e-4                      # doctest: +SKIP
    ((220, 3), True)
    """
    script = as_script(script)
    if smooth < 0:
        raise ValueError(f"smooth must be 0 or more, got {smooth}")
    if model is None:
        extra = {} if max_spread is None else {"max_spread": max_spread}
        model = build_model(script, trial, calibration=calibration, known=known, params=params, hinge=hinge,
                            limits=limits, markers=markers, segments=segments, **extra)
    ch = model.chain
    r2 = model.twopass if trial is model.trial else _run(script, trial, model.twopass.params)
    tr = r2.trial
    absent = [m for m in ch.markers if m not in tr.markers]
    if absent:
        raise DataError(f"{tr.source or 'trial'}: no marker {absent[0]!r}, which the model fits")
    obs = np.stack([tr.markers[m] for m in ch.markers], axis=1)
    root_w, q_w = _warm_start(model, r2)
    bones = np.linalg.norm(ch.offset[1:], axis=1)
    prior = PRIOR * float(np.median(bones[bones > 0])) if (bones > 0).any() else PRIOR
    lo = np.concatenate([np.full(3, -np.inf), np.radians(model.lower.ravel()[model.free.ravel()])])
    hi = np.concatenate([np.full(3, np.inf), np.radians(model.upper.ravel()[model.free.ravel()])])
    bounded = bool(np.isfinite(lo).any() or np.isfinite(hi).any())

    # one BLAS thread: the matrices are small, and threads fighting over a busy machine make
    # each factorisation up to twenty times slower
    with threadpool_limits(limits=1, user_api="blas"):
        out = _fit_frames(model, obs, root_w, q_w, smooth, prior, lo, hi, bounded, max_nfev)
    root_out, q_out, rms, res_m, model_m, success, nfev, undetermined = out
    und = {n: undetermined[:, k] for k, n in enumerate(ch.names) if undetermined[:, k].any()}
    if not np.isfinite(rms).any():
        raise DataError(f"{tr.source or 'trial'}: no frame has a marker to fit")
    return Fit(script, tr, dict(r2.params), model, r2, root_out, q_out, rms, res_m, model_m, success, nfev, und)


def _fit_frames(model, obs, root_w, q_w, smooth, prior, lo, hi, bounded, max_nfev):
    """The frame loop of :func:`solve`; arrays over frames of everything it found."""
    ch = model.chain
    F, M = obs.shape[:2]
    K = len(ch.names)
    root_out = np.full((F, 3), np.nan)
    q_out = np.full((F, K, 3), np.nan)
    rms = np.full(F, np.nan)
    res_m = np.full((F, M), np.nan)
    model_m = np.full((F, M, 3), np.nan)
    success = np.zeros(F, bool)
    nfev = np.zeros(F, int)
    undetermined = np.zeros((F, K), bool)
    prev_x, prev_q, prev_markers = None, None, None
    for f in range(F):
        vis = np.isfinite(obs[f]).all(axis=1)
        if not vis.any():
            undetermined[f] = True
            continue
        warm_ok = np.isfinite(root_w[f]).all() and np.isfinite(q_w[f]).all()
        q_ref = np.where(np.isfinite(q_w[f]), q_w[f], prev_q if prev_q is not None else 0.0)
        fr = _Frame(model, obs[f], q_ref, prev_markers, smooth, prior)
        starts = []
        if prev_x is not None:
            starts.append(prev_x)
        if warm_ok and (prev_x is None):
            starts.append(np.concatenate([root_w[f], q_w[f].ravel()[fr.free]]))
        if not starts:
            p0 = root_w[f] if np.isfinite(root_w[f]).all() else np.nanmean(obs[f], axis=0)
            starts.append(np.concatenate([p0, q_ref.ravel()[fr.free]]))
        best = None
        for attempt in range(2):
            for x0 in starts:
                x0 = np.clip(x0, lo + 1e-12, hi - 1e-12) if bounded else x0
                sol = least_squares(fr.residual, x0, jac=fr.jacobian, method="trf" if bounded else "lm",
                                    bounds=(lo, hi) if bounded else (-np.inf, np.inf), x_scale="jac",
                                    max_nfev=max_nfev, xtol=1e-12, ftol=1e-12, gtol=1e-12)
                if best is None or sol.cost < best.cost:
                    best = sol
                nfev[f] += sol.nfev
            d = np.linalg.norm(fr.residual(best.x)[: 3 * vis.sum()].reshape(-1, 3), axis=1)
            recent = rms[max(0, f - 10):f]
            recent = recent[np.isfinite(recent)]
            worse = len(recent) and np.sqrt(np.mean(d ** 2)) > RESTART * np.median(recent) + 100 * prior
            if attempt == 0 and worse and warm_ok and prev_x is not None:
                starts = [np.concatenate([root_w[f], q_w[f].ravel()[fr.free]])]
                continue
            break
        x = best.x
        root, q = fr.unpack(x)
        p, R, _ = ch.pose(root, q)
        xm = ch.marker_positions(p, R)
        root_out[f], q_out[f] = root, np.degrees(q)
        model_m[f] = xm
        dist = np.linalg.norm(xm - obs[f], axis=1)
        res_m[f] = dist
        rms[f] = np.sqrt(np.mean(dist[vis] ** 2))
        success[f] = best.success
        undetermined[f] = model.free.any(axis=1) & ~ch.carries[vis].any(axis=0)
        prev_x, prev_q, prev_markers = x, q, xm
    return root_out, q_out, rms, res_m, model_m, success, nfev, undetermined
