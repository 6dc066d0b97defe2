"""Finding a script's parameters (section 13.5.6).

The numbers in a script (bone lengths, joint-centre offsets from markers, rotational
offsets between marker frames and joint frames) belong to one performer and one
marker placement. Section 13.5.6 of the chapter says they cannot simply be measured
on the body, and suggests three ways to find them, all here:

1. **A known pose** (:func:`fit_pose`). Capture the performer in a pose whose joint
   angles are known (all zero, or a calibration pose), and adjust the parameters until
   the processed angles match it. The chapter describes this as manual slider work;
   :func:`fit_pose` does it by least squares and also says what the pose *cannot*
   tell (parameters with no effect on any angle) and how much an error in the pose
   itself (nobody holds exactly 12 degrees at the elbow) moves each fitted value.
2. **Self-calibration from motion**, using known details of unknown motions:

   - :func:`estimate_lengths`: bone lengths as robust statistics over time of the
     distances between pass-1 joint estimates (pass 1 places joints from markers and
     uses no bone length), written back as the pass-2 length parameters;
   - :func:`functional_centre`: best-fit centres of rotation of a distal segment's
     markers seen from the proximal segment (a sphere fit, and the symmetric SCoRE
     method of Ehrig et al. 2006, J Biomech 39:2798), turned into the script's
     offset parameters by :func:`centre_params`;
   - :func:`find_problems`: impossible situations (a foot below the floor, a bone
     whose pass-1 length jumps), each with the parameter most likely at fault;
   - :func:`self_calibrate` runs the first two and returns parameters for ``mt.run``.
3. **Sensitivity** (:func:`sensitivity`, :func:`sensitivity_table`): how much each
   joint angle changes per unit change of a parameter, so one can see which numbers
   matter for which angle.

Fits use :func:`scipy.optimize.least_squares` (bounds, robust losses, and a Jacobian
supplied here by central differences that reuse the unchanged part of a run through
``mt.run(..., previous=...)``). :func:`fitted_script` and :func:`write_fitted_script`
put fitted values back into a script's ``param`` lines.

Example
-------
>>> import mocaptutor as mt
>>> from mocaptutor import calibrate, synth
>>> script = mt.load_script("data/scripts/full_body.mcs")      # doctest: +SKIP
>>> cal = synth.perform("calibration", seconds=0.25, rate=60)   # doctest: +SKIP
>>> fit = calibrate.fit_pose(script, cal.trial, cal.truth, free=["root_tilt", "upper_arm"],
...                          start={"root_tilt": 36, "upper_arm": 13.2})   # doctest: +SKIP
>>> print(fit)                                                  # doctest: +SKIP
"""
from __future__ import annotations

import os
import re
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from .errors import DataError, ScriptError
from .runner import run
from .script import load_script, parse_script
from .script.commands import Move, Position, Script
from .trial import unit_scale

__all__ = [
    "fit_pose", "PoseFit",
    "sensitivity", "sensitivity_table", "Sensitivity",
    "length_params", "LengthParam", "estimate_lengths", "LengthEstimate",
    "sphere_fit", "score_fit", "segment_frames", "functional_centre", "FunctionalCentre",
    "offset_params", "centre_params",
    "find_problems", "Problem",
    "self_calibrate", "SelfCalibration",
    "fitted_script", "write_fitted_script",
]

#: Names of the joints :func:`find_problems` checks against the floor (substrings).
FOOT_WORDS = ("toe", "heel", "foot", "ankle")
#: Robust spread: MAD times this estimates a Gaussian standard deviation.
MAD_TO_SD = 1.4826


# --------------------------------------------------------------------------- small helpers


def _script(script) -> Script:
    if isinstance(script, Script):
        return script
    if isinstance(script, (str, os.PathLike)) and os.path.isfile(script):
        return load_script(script)
    if isinstance(script, str):
        return parse_script(script)
    raise TypeError("script must be a Script, a script file or a script's text")


def _wrap(d):
    """Angle differences folded into [-180, 180) degrees."""
    return (np.asarray(d, dtype=float) + 180.0) % 360.0 - 180.0


def _fmt(v: float) -> str:
    """A parameter value as written back into a script: 6 decimals, trailing zeros dropped."""
    s = f"{float(v):.6f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def _check_free(script, names):
    unknown = [n for n in names if n not in script.param_defs]
    if unknown:
        raise ScriptError(f"the script has no parameter {unknown[0]!r} (parameters: "
                          f"{', '.join(script.param_defs) or 'none'})", source=script.source)


def _linear(expr, values, name):
    """(coefficient, constant) of ``expr`` as a function of parameter ``name``, or None if not linear."""
    v0 = dict(values)
    v0[name] = 0.0
    c = expr.evaluate(v0)
    v0[name] = 1.0
    a = expr.evaluate(v0) - c
    v0[name] = 2.0
    if abs(expr.evaluate(v0) - (c + 2 * a)) > 1e-9 * max(1.0, abs(a)):
        return None
    return a, c


def _vec(v) -> str:
    """A 3-vector as ``(x, y, z)`` with 4 decimals."""
    return "(" + ", ".join(f"{float(c):.4f}" for c in v) + ")"


def _runs(mask):
    """Contiguous runs of True in a (F,) bool array: list of (start, stop)."""
    m = np.concatenate([[False], np.asarray(mask, bool), [False]])
    d = np.flatnonzero(np.diff(m.astype(np.int8)))
    return list(zip(d[0::2].tolist(), d[1::2].tolist()))


def _robust(x):
    """(median, MAD as a standard deviation, IQR, n) of the finite values of x."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return np.nan, np.nan, np.nan, 0
    med = float(np.median(x))
    mad = float(np.median(np.abs(x - med))) * MAD_TO_SD
    q1, q3 = np.percentile(x, [25, 75])
    return med, mad, float(q3 - q1), int(x.size)


# =========================================================================== 1. known pose


def _known_angles(known, joints, n_frames):
    """Known angles per joint, (F, 3) degrees."""
    out = {}
    if known is None or (np.isscalar(known) and float(known) == 0.0):
        return {j: np.zeros((n_frames, 3)) for j in joints}
    if hasattr(known, "angles") and callable(known.angles):  # a synthetic Truth
        for j in joints:
            a = np.asarray(known.angles(j), dtype=float)
            if a.shape != (n_frames, 3):
                raise DataError(f"the known angles of {j} have shape {a.shape}, the trial has {n_frames} frames")
            out[j] = a
        return out
    for j in joints:
        a = np.asarray(known[j], dtype=float)
        try:
            out[j] = np.broadcast_to(a, (n_frames, 3)).astype(float)
        except ValueError:
            raise DataError(f"the known angles of {j} must have shape (3,) or ({n_frames}, 3), "
                            f"got {a.shape}") from None
    return out


def _default_joints(known, result):
    made = [j.name for j in result.joints]
    if isinstance(known, dict):
        missing = [j for j in known if j not in made and j not in result.angle_names]
        if missing:
            raise DataError(f"known angles for {missing[0]!r}, which the script does not make")
        return list(known)
    if hasattr(known, "angles") and callable(known.angles):
        names = getattr(known, "names", made)
        ends = {j.name for j in getattr(known, "joints", []) if getattr(j, "end", False)}
        return [j for j in made if j in names and j not in ends]
    return made


class _Runner:
    """Runs one script on one trial for changing parameter values, reusing what did not change."""

    def __init__(self, script, trial, base, names):
        self.script, self.trial, self.base, self.names = script, trial, dict(base), list(names)
        self.last = None
        self.cache = {}

    def params(self, x):
        p = dict(self.base)
        p.update(zip(self.names, (float(v) for v in x)))
        return p

    def __call__(self, x, previous=None):
        key = np.asarray(x, dtype=float).tobytes()
        r = self.cache.get(key)
        if r is None:
            r = run(self.script, self.trial, params=self.params(x), previous=previous or self.last)
            if len(self.cache) > 4:
                self.cache.pop(next(iter(self.cache)))
            self.cache[key] = r
        if previous is None:
            self.last = r
        return r


#: Residual (degrees) of an angle that is NaN because a frame became singular during a fit:
#: large, so that a fit cannot lower its cost by making frames singular.
SINGULAR_PENALTY = 90.0


def _angles_vector(result, joints, known, fill=SINGULAR_PENALTY):
    parts = []
    for j in joints:
        d = _wrap(result.angles(j) - known[j])
        parts.append(np.where(np.isfinite(d), d, fill).ravel())
    return np.concatenate(parts) if parts else np.zeros(0)


def _central_jacobian(runner, x, fun_of_result, steps):
    base = runner(x)
    cols = []
    for i, h in enumerate(steps):
        xp, xm = np.array(x, float), np.array(x, float)
        xp[i] += h
        xm[i] -= h
        fp = fun_of_result(runner(xp, previous=base))
        fm = fun_of_result(runner(xm, previous=base))
        cols.append((fp - fm) / (2 * h))
    return np.stack(cols, axis=1) if cols else np.zeros((0, 0))


@dataclass
class PoseFit:
    """What :func:`fit_pose` found.

    Attributes
    ----------
    values : dict of str to float
        Fitted value of every free parameter (undetermined ones keep their start).
    start : dict of str to float
    params : dict of str to float
        Every parameter of the script, with the fitted values: ``mt.run(script, trial, params=fit.params)``.
    joints : list of str
        Joints whose angles were matched.
    residual : dict of str to array, shape (3,)
        RMS angle error per joint and component after the fit, degrees.
    rms : float
        Overall RMS angle error, degrees.
    undetermined : list of str
        Free parameters that change no matched angle in this pose (left at their start).
    singular_values : array, shape (n,)
        Of the Jacobian with unit-norm columns (1 = independent, 0 = not separable),
        largest first, over the determined parameters.
    null_space : list of dict
        For each singular value below ``rank_tol``: the combination of parameters
        (name -> weight) the pose cannot tell apart.
    column_rms : dict of str to float
        RMS change of the matched angles per unit change of each parameter, degrees per unit.
    pose_error : dict of str to dict
        Linearised change of each fitted parameter when one known angle component (all
        frames) is off by ``pose_error_deg``: ``pose_error[param][(joint, component)]``.
    pose_error_worst : dict of str to (float, (str, int))
        Largest such change per parameter and which angle causes it.
    pose_error_rss : dict of str to float
        Root-sum-square over all angle components (every component independently off).
    pose_error_deg : float
    frames : int
        Frames of the trial; ``singular_frames`` of them had a NaN angle (left out).
    success : bool
    message : str
    nfev : int
    units : str or None
    """

    values: dict
    start: dict
    params: dict
    joints: list
    residual: dict
    rms: float
    undetermined: list
    singular_values: np.ndarray
    null_space: list
    column_rms: dict
    pose_error: dict
    pose_error_worst: dict
    pose_error_rss: dict
    pose_error_deg: float
    frames: int
    singular_frames: int
    success: bool
    message: str
    nfev: int
    units: str | None = None
    jacobian: np.ndarray = field(default=None, repr=False)

    def __str__(self) -> str:
        u = self.units or "units"
        lines = [f"calibration pose fit: {len(self.values)} parameters, {len(self.joints)} joints, "
                 f"{self.frames} frames; RMS angle error {self.rms:.4f} deg"
                 + ("" if self.success else f" (not converged: {self.message})")]
        lines.append(f"  {'parameter':16s} {'start':>10s} {'fitted':>10s}  "
                     f"{'deg per unit':>12s}  {'change for ' + format(self.pose_error_deg, 'g') + ' deg pose error':>30s}")
        for n, v in self.values.items():
            if n in self.undetermined:
                lines.append(f"  {n:16s} {self.start[n]:10.4f} {v:10.4f}  {0.0:12.2g}  "
                             f"{'undetermined by this pose':>30s}")
                continue
            worst, (j, c) = self.pose_error_worst[n]
            lines.append(f"  {n:16s} {self.start[n]:10.4f} {v:10.4f}  {self.column_rms[n]:12.4g}  "
                         f"{worst:+10.4f} ({j}[{c}], rss {self.pose_error_rss[n]:.4f})")
        for comb in self.null_space:
            terms = " ".join(f"{w:+.2f}*{k}" for k, w in comb.items() if abs(w) > 0.05)
            lines.append(f"  not separable by this pose: {terms}")
        worst = sorted(self.residual.items(), key=lambda kv: -float(np.max(kv[1])))[:5]
        lines.append("  largest residuals (RMS deg, 3 components): "
                     + "; ".join(f"{j} {_vec(r)}" for j, r in worst))
        if self.singular_frames:
            lines.append(f"  {self.singular_frames} frame(s) with a singular angle left out")
        lines.append(f"  ({u}; [k] = k-th angle of the joint's Euler sequence)")
        return "\n".join(lines)


def fit_pose(script, trial, known_angles=None, free=None, start=None, bounds=None, *, joints=None,
             params=None, loss: str = "linear", f_scale: float = 1.0, pose_error_deg: float = 2.0,
             rank_tol: float = 1e-3, effect_tol: float = 1e-4, steps=None, max_nfev: int = 200) -> PoseFit:
    """Fit script parameters so that a trial of a known pose gives the known angles.

    Least squares over every frame, joint and angle component of
    ``angles(params) - known`` (differences folded into +-180 degrees; frames where
    an angle is NaN because of a singular frame contribute nothing).

    Parameters
    ----------
    script : Script, path or text
    trial : Trial
        A capture of the known pose (static, a short trial is enough).
    known_angles : None, 0, dict or Truth
        None or 0: every joint angle is zero (the Frankenstein pose). A dict
        ``joint -> (3,) or (F, 3)`` degrees in each joint's sequence. An object with
        ``.angles(joint) -> (F, 3)`` such as :attr:`mocaptutor.synth.Performance.truth`.
    free : list of str
        Parameters to fit. Default: every parameter of the script.
    start : dict, optional
        Start values (default: ``params``, then the script's values).
    bounds : dict of str to (float, float), optional
        Lower and upper bound per parameter (default: none).
    joints : list of str, optional
        Joints (or named angle outputs) to match. Default: the keys of a dict, the
        truth's moving joints, or every joint of the script.
    params : dict, optional
        Values of the parameters that are not fitted.
    loss, f_scale : str, float
        Passed to :func:`scipy.optimize.least_squares` (``'soft_l1'`` or ``'huber'``
        make the fit robust to a few bad frames; ``f_scale`` in degrees).
    pose_error_deg : float
        Size of the pose error whose effect on the parameters is reported.
    rank_tol : float
        Singular values (of the column-normalised Jacobian) below this count as "not separable".
    effect_tol : float
        A parameter whose RMS effect is below this (degrees per unit) is undetermined.
    steps : dict, optional
        Finite-difference step per parameter (default ``1e-4 * max(1, |value|)``).
    max_nfev : int

    Returns
    -------
    PoseFit

    Notes
    -----
    The effect of a pose error is linearised: with J the Jacobian of the angles
    (m residuals x n parameters) at the solution, an error dk in the known angles
    moves the least-squares solution by ``dp = pinv(J) @ dk``. Each angle component
    of each joint is taken in turn as off by ``pose_error_deg`` in every frame.
    """
    script = _script(script)
    free = list(free) if free is not None else list(script.param_defs)
    _check_free(script, free)
    base = script.resolve_params(params, trial.subject)
    x0 = np.array([float((start or {}).get(n, base[n])) for n in free])
    lo = np.full(len(free), -np.inf)
    hi = np.full(len(free), np.inf)
    for i, n in enumerate(free):
        if bounds and n in bounds:
            lo[i], hi[i] = bounds[n]
            if not lo[i] < hi[i]:
                raise ValueError(f"bounds of {n}: lower {lo[i]} must be below upper {hi[i]}")
            x0[i] = np.clip(x0[i], lo[i], hi[i])
    runner = _Runner(script, trial, base, free)
    r0 = runner(x0)
    joints = list(joints) if joints is not None else _default_joints(known_angles, r0)
    if not joints:
        raise DataError("no joint angles to match: the script makes no joints")
    known = _known_angles(known_angles, joints, r0.n_frames)
    F = r0.n_frames

    # frames already singular at the start are left out; frames that become singular later are penalised
    fill = {j: ~np.isfinite(_wrap(r0.angles(j) - known[j])) for j in joints}

    def f_of(result):
        v = _angles_vector(result, joints, known)
        return np.where(np.concatenate([fill[j].ravel() for j in joints]), 0.0, v)

    steps_v = np.array([float((steps or {}).get(n, 1e-4 * max(1.0, abs(v)))) for n, v in zip(free, x0)])
    J0 = _central_jacobian(runner, x0, f_of, steps_v)
    m = max(J0.shape[0], 1)
    col0 = np.sqrt((J0 ** 2).sum(axis=0) / m)
    active = [i for i in range(len(free)) if col0[i] > effect_tol]
    undetermined = [free[i] for i in range(len(free)) if i not in active]

    def full(xa):
        x = x0.copy()
        x[active] = xa
        return x

    def fun(xa):
        return f_of(runner(full(xa)))

    def jac(xa):
        return _central_jacobian(runner, full(xa), f_of, steps_v)[:, active]

    if active:
        sol = least_squares(fun, x0[active], jac=jac, bounds=(lo[active], hi[active]), loss=loss,
                            f_scale=f_scale, x_scale="jac", max_nfev=max_nfev, xtol=1e-10, ftol=1e-12,
                            gtol=1e-10)
        x = full(sol.x)
        success, message, nfev = bool(sol.success), str(sol.message), int(sol.nfev)
    else:
        x, success, message, nfev = x0.copy(), True, "nothing to fit", 0

    result = runner(x)
    J = _central_jacobian(runner, x, f_of, steps_v)
    col = np.sqrt((J ** 2).sum(axis=0) / m)
    # a parameter may lose its effect on the way (e.g. a bone that ends up along a marker line)
    undetermined += [free[i] for i in active if col[i] <= effect_tol]
    Ja = J[:, active]
    norms = np.linalg.norm(Ja, axis=0)
    norms = np.where(norms > 0, norms, 1.0)
    if active:
        _, sv, vt = np.linalg.svd(Ja / norms, full_matrices=False)
    else:
        sv, vt = np.zeros(0), np.zeros((0, 0))
    null = [{free[active[k]]: float(vt[i, k]) for k in range(len(active))}
            for i in range(len(sv)) if sv[i] < rank_tol]
    # linearised effect of a pose error: dp = pinv(J) dk
    pose_err = {n: {} for n in free if n not in undetermined}
    if active:
        P = np.linalg.pinv(Ja, rcond=1e-10)  # (n_active, m)
        for jj, jn in enumerate(joints):
            for c in range(3):
                idx = jj * F * 3 + np.arange(F) * 3 + c
                dp = P[:, idx].sum(axis=1) * pose_error_deg
                for k, i in enumerate(active):
                    if free[i] in pose_err:  # not one that lost its effect on the way
                        pose_err[free[i]][(jn, c)] = float(dp[k])
    worst = {n: max(((abs(v), key) for key, v in d.items()), default=(0.0, ("", 0))) for n, d in pose_err.items()}
    worst = {n: (pose_err[n][k] if k in pose_err[n] else 0.0, k) for n, (_, k) in worst.items()}
    rss = {n: float(np.sqrt(sum(v * v for v in d.values()))) for n, d in pose_err.items()}

    residual, sing = {}, np.zeros(F, bool)
    for j in joints:
        d = _wrap(result.angles(j) - known[j])
        ok = np.isfinite(d).all(axis=1)
        sing |= ~ok
        residual[j] = np.sqrt(np.mean(d[ok] ** 2, axis=0)) if ok.any() else np.full(3, np.nan)
    v = f_of(result)
    values = dict(zip(free, (float(t) for t in x)))
    return PoseFit(values=values, start=dict(zip(free, (float(t) for t in x0))),
                   params={**base, **values}, joints=joints, residual=residual,
                   rms=float(np.sqrt(np.mean(v ** 2))) if v.size else 0.0, undetermined=undetermined,
                   singular_values=sv, null_space=null, column_rms=dict(zip(free, (float(c) for c in col))),
                   pose_error=pose_err, pose_error_worst=worst, pose_error_rss=rss,
                   pose_error_deg=float(pose_error_deg), frames=F, singular_frames=int(sing.sum()),
                   success=success, message=message, nfev=nfev, units=script.units, jacobian=J)


# =========================================================================== 3. sensitivity


@dataclass
class Sensitivity:
    """Change of every joint angle per unit change of one parameter.

    Attributes
    ----------
    param : str
    value : float
        The parameter's value where the derivative was taken.
    step : float
        Central-difference step.
    derivative : dict of str to array, shape (F, 3)
        d(angle)/d(param), degrees per unit, per joint and component (NaN at singular frames).
    rms : dict of str to array, shape (3,)
        RMS over frames of ``derivative``.
    units : str or None
    """

    param: str
    value: float
    step: float
    derivative: dict
    rms: dict
    units: str | None = None

    def largest(self, n: int = 5) -> list:
        """The n (joint, component, rms) with the largest RMS sensitivity."""
        rows = [(j, c, float(r[c])) for j, r in self.rms.items() for c in range(3) if np.isfinite(r[c])]
        return sorted(rows, key=lambda t: -t[2])[:n]

    def __str__(self) -> str:
        u = self.units or "unit"
        lines = [f"sensitivity of the joint angles to {self.param} = {self.value:g} "
                 f"(degrees per {u}, RMS over frames, step {self.step:g})",
                 f"  {'joint':12s} {'1st':>9s} {'2nd':>9s} {'3rd':>9s}"]
        for j, r in self.rms.items():
            lines.append(f"  {j:12s} " + " ".join(f"{v:9.4f}" for v in r))
        return "\n".join(lines)


def sensitivity(script, trial, param: str, step: float | None = None, *, params=None, joints=None,
                previous=None) -> Sensitivity:
    """How much each joint angle changes per unit change of ``param`` over a trial.

    Central differences: ``(angles(p + h) - angles(p - h)) / 2h``. The two runs reuse
    every command upstream of ``param`` from a base run (``mt.run(..., previous=)``).

    Parameters
    ----------
    script : Script, path or text
    trial : Trial
    param : str
    step : float, optional
        h, in the parameter's unit (default ``1e-3 * max(1, |value|)``).
    params : dict, optional
        Values of the other parameters.
    joints : list of str, optional
        Default: every joint of the script that has a parent, and named angle outputs.
    previous : Result, optional
        A run of ``script`` on ``trial`` at ``params`` (made if not given).

    Returns
    -------
    Sensitivity
    """
    script = _script(script)
    _check_free(script, [param])
    base = script.resolve_params(params, trial.subject)
    if previous is None or previous.script is not script:
        previous = run(script, trial, params=base)
    v = base[param]
    h = float(step) if step is not None else 1e-3 * max(1.0, abs(v))
    rp = run(script, trial, params={**base, param: v + h}, previous=previous)
    rm = run(script, trial, params={**base, param: v - h}, previous=previous)
    names = list(joints) if joints is not None else previous.angle_names
    der, rms = {}, {}
    for j in names:
        d = _wrap(rp.angles(j) - rm.angles(j)) / (2 * h)
        der[j] = d
        ok = np.isfinite(d).all(axis=1)
        rms[j] = np.sqrt(np.mean(d[ok] ** 2, axis=0)) if ok.any() else np.full(3, np.nan)
    return Sensitivity(param, float(v), h, der, rms, script.units)


def sensitivity_table(script, trial, params=None, *, values=None, joints=None, component=None):
    """RMS sensitivity of every joint angle to each of several parameters.

    Parameters
    ----------
    script : Script, path or text
    trial : Trial
    params : list of str, optional
        Parameters to vary (default: all of the script's).
    values : dict, optional
        Parameter values to take the derivatives at.
    joints : list of str, optional
    component : int, optional
        Only this angle component (0, 1, 2); else the largest of the three.

    Returns
    -------
    dict of str to dict of str to float
        ``table[param][joint]``: RMS degrees per unit.
    """
    script = _script(script)
    names = list(params) if params is not None else list(script.param_defs)
    base = run(script, trial, params=values)
    out = {}
    for n in names:
        s = sensitivity(script, trial, n, params=values, joints=joints, previous=base)
        out[n] = {j: float(r[component]) if component is not None else float(np.nanmax(r)) if np.isfinite(r).any()
                  else float("nan") for j, r in s.rms.items()}
    return out


# =========================================================================== 2a. bone lengths


@dataclass(frozen=True)
class LengthParam:
    """A pass-2 bone: ``position CHILD PARENT CHILD 0`` then ``move CHILD`` by ``coef * param`` along one axis.

    Attributes
    ----------
    param : str
    parent, child : str
        Markers whose pass-1 distance the length is.
    coef : float
        The bone length is ``abs(coef) * param`` (1 for ``move x 0 -thigh 0``).
    axis : int
        0, 1, 2: the move's axis.
    line : int
        Script line of the ``move``.
    circular : bool
        The pass-1 estimate of parent or child itself uses ``param`` (then the
        distance measures nothing new, e.g. a toe placed ``foot`` in front of the heel).
    """

    param: str
    parent: str
    child: str
    coef: float
    axis: int
    line: int
    circular: bool = False


def length_params(script, params=None) -> list:
    """The bone-length parameters of a script, found from its text.

    In every pass after the first, a ``position X P X 0`` immediately followed by
    ``move X a b c`` with two components 0 and one a multiple of a single parameter
    (``0 -thigh 0``, ``0 0 (-foot)``, ``0 torso 0``) places X at that distance from P:
    that parameter is the length of bone P-X.

    Parameters
    ----------
    script : Script, path or text
    params : dict, optional
        Parameter values (only to test that the move is linear in the parameter).

    Returns
    -------
    list of LengthParam
    """
    script = _script(script)
    if len(script.passes) < 2:
        return []
    first = script.passes[0]
    values = script.resolve_params(params)
    cmds = script.commands
    pass1 = [c for c in cmds if c.pass_name == first]
    made1 = {c.target for c in pass1}
    out = []
    for i in range(len(cmds) - 1):
        c, m = cmds[i], cmds[i + 1]
        if c.pass_name == first or not isinstance(c, Position) or not isinstance(m, Move):
            continue
        if c.m3 != c.target or m.target != c.target or not c.t.is_constant or c.t.evaluate({}) != 0.0:
            continue
        comps = [k for k, e in enumerate(m.offset) if not (e.is_constant and e.evaluate({}) == 0.0)]
        if len(comps) != 1 or len(m.offset[comps[0]].names) != 1:
            continue
        e = m.offset[comps[0]]
        (name,) = e.names
        lin = _linear(e, values, name)
        if lin is None or lin[1] != 0.0 or lin[0] == 0.0:
            continue
        if c.m2 not in made1 or c.target not in made1:
            continue
        circular = any(name in q.param_names() for q in pass1 if q.target in (c.m2, c.target))
        out.append(LengthParam(name, c.m2, c.target, float(lin[0]), comps[0], m.line, circular))
    return out


@dataclass
class LengthEstimate:
    """A bone length from pass-1 joint distances over time.

    Attributes
    ----------
    param : str
    value : float
        Robust estimate of the parameter (median distance / |coef|, pooled over every
        bone that uses the parameter, e.g. left and right thighs).
    median, spread, iqr : float
        Median, MAD scaled to a standard deviation, inter-quartile range of the distances.
    n : int
        Frames (times bones) used.
    bones : list of LengthParam
    per_bone : dict of str to (float, float)
        ``"parent-child" -> (median, spread)``.
    current : float
        The parameter's value in the script (or ``params``).
    circular : bool
    """

    param: str
    value: float
    median: float
    spread: float
    iqr: float
    n: int
    bones: list
    per_bone: dict
    current: float
    circular: bool = False

    def __str__(self) -> str:
        sides = ", ".join(f"{k} {m:.4f}" for k, (m, s) in self.per_bone.items())
        return (f"{self.param:14s} {self.value:9.4f} (now {self.current:g}; spread {self.spread:.4f}, "
                f"IQR {self.iqr:.4f}, {self.n} values; {sides})" + (" circular" if self.circular else ""))


def _pass1(script, trial, params):
    return run(script, trial, params=params, passes=script.passes[0])


def estimate_lengths(script, trial, lengths=None, *, params=None, result=None) -> dict:
    """Bone lengths from the statistics of pass-1 joint distances (self-calibration, 13.5.6).

    Pass 1 of a two-pass script puts every joint where the markers say, without any
    bone length, so the distance between two of its joint estimates varies from frame
    to frame (noise, soft tissue, the approximations of the rules). Its median over
    the trial is a robust estimate of the bone length, and the spread (MAD) says how
    much to trust it.

    Parameters
    ----------
    script : Script, path or text
    trial : Trial
    lengths : dict of str to list of (str, str), optional
        ``param -> [(parent, child), ...]``: which pass-1 distances give which parameter.
        Default: inferred by :func:`length_params` (circular ones left out).
    params : dict, optional
        Values of the parameters used by pass 1 (offsets).
    result : Result, optional
        A run of pass 1 (or of the whole script) to reuse.

    Returns
    -------
    dict of str to LengthEstimate
    """
    script = _script(script)
    values = script.resolve_params(params, trial.subject)
    if lengths is None:
        bones = [b for b in length_params(script, values) if not b.circular]
    else:
        inferred = {(b.param, b.parent, b.child): b for b in length_params(script, values)}
        bones = []
        for name, pairs in lengths.items():
            _check_free(script, [name])
            for parent, child in pairs:
                bones.append(inferred.get((name, parent, child), LengthParam(name, parent, child, 1.0, 1, 0)))
    res = result if result is not None else _pass1(script, trial, values)
    st = res.state(script.passes[0]) if res.trace is not None else None

    def pos(name):
        if st is not None and name in st:
            return st[name][0]
        return res.position(name)

    out = {}
    for name in dict.fromkeys(b.param for b in bones):
        group = [b for b in bones if b.param == name]
        all_d, per = [], {}
        for b in group:
            try:
                d = np.linalg.norm(pos(b.child) - pos(b.parent), axis=1) / abs(b.coef)
            except KeyError as exc:
                raise DataError(f"cannot measure {name}: {exc.args[0]}") from None
            med, sd, _, _ = _robust(d)
            per[f"{b.parent}-{b.child}"] = (med, sd)
            all_d.append(d)
        med, sd, iqr, n = _robust(np.concatenate(all_d))
        out[name] = LengthEstimate(name, med, med, sd, iqr, n, group, per, float(values[name]),
                                   any(b.circular for b in group))
    return out


# =========================================================================== 2b. joint centres


def _as_points(trial_or_result, markers):
    pts = []
    for m in markers:
        if isinstance(m, str):
            try:
                pts.append(np.asarray(trial_or_result.position(m) if hasattr(trial_or_result, "position")
                                      else trial_or_result.markers[m], dtype=float))
            except KeyError:
                raise DataError(f"no marker {m!r}") from None
        else:
            pts.append(np.asarray(m, dtype=float))
    return np.stack(pts)  # (K, F, 3)


def segment_frames(points):
    """A rigid frame per time frame from three or more markers on one segment (Kabsch).

    Parameters
    ----------
    points : array, shape (K, F, 3)
        K >= 3 markers, not collinear.

    Returns
    -------
    origin : array, shape (F, 3)
        The markers' centroid.
    R : array, shape (F, 3, 3)
        Rotation (columns = axes in lab coordinates) that best maps the reference
        shape (the markers about their centroid, averaged over the trial after a first
        alignment) to each frame; NaN where a marker is missing.
    """
    P = np.asarray(points, dtype=float)
    if P.shape[0] < 3:
        raise ValueError("a segment frame needs at least three markers")
    good = np.isfinite(P).all(axis=(0, 2))
    if not good.any():
        raise DataError("no frame has all the segment's markers")
    cen = P.mean(axis=0)                                   # (F, 3)
    Q = np.transpose(P - cen, (1, 0, 2))                   # (F, K, 3)
    ref = Q[np.flatnonzero(good)[0]]

    def fit(ref):
        H = np.einsum("ki,fkj->fij", ref, np.where(np.isfinite(Q), Q, 0.0))
        U, _, Vt = np.linalg.svd(H)
        d = np.sign(np.linalg.det(np.swapaxes(Vt, 1, 2) @ np.swapaxes(U, 1, 2)))
        D = np.zeros_like(H)
        D[:, 0, 0] = D[:, 1, 1] = 1.0
        D[:, 2, 2] = d
        return np.swapaxes(Vt, 1, 2) @ D @ np.swapaxes(U, 1, 2)  # R with R @ ref_k ~ Q_k

    R = fit(ref)
    ref = np.einsum("fji,fkj->fki", R[good], Q[good]).mean(axis=0)   # mean shape in the segment frame
    R = fit(ref)
    R[~good] = np.nan
    cen[~good] = np.nan
    return cen, R


def _to_local(p, R, X):
    """Points X (..., F, 3) in the frame (p (F, 3), R (F, 3, 3)): R^T (X - p)."""
    return np.einsum("fji,...fj->...fi", R, X - p)


def sphere_fit(points):
    """Common centre of spheres traced by K points, each with its own radius (least squares).

    Parameters
    ----------
    points : array, shape (K, F, 3)
        Positions in the frame of the segment the centre is fixed in; NaN frames are left out.

    Returns
    -------
    centre : array, shape (3,)
    radii : array, shape (K,)
    rms : float
        RMS of the distance residuals ``|x - c| - r_k``.

    Notes
    -----
    A linear (algebraic) fit, ``|x|^2 = 2 c.x + (r_k^2 - |c|^2)``, gives the start;
    :func:`scipy.optimize.least_squares` then minimises the geometric residuals.
    """
    P = np.asarray(points, dtype=float)
    K = P.shape[0]
    rows, rhs, which = [], [], []
    for k in range(K):
        x = P[k][np.isfinite(P[k]).all(axis=1)]
        if len(x) < 4:
            raise DataError(f"point {k} of the sphere fit has fewer than 4 frames")
        A = np.zeros((len(x), 3 + K))
        A[:, :3] = 2 * x
        A[:, 3 + k] = 1.0
        rows.append(A)
        rhs.append((x ** 2).sum(axis=1))
        which.append(x)
    sol = np.linalg.lstsq(np.vstack(rows), np.concatenate(rhs), rcond=None)[0]
    c0 = sol[:3]
    r0 = np.sqrt(np.maximum(sol[3:] + c0 @ c0, 1e-12))

    def res(z):
        c, r = z[:3], z[3:]
        return np.concatenate([np.linalg.norm(x - c, axis=1) - r[k] for k, x in enumerate(which)])

    fit = least_squares(res, np.concatenate([c0, r0]), method="lm", xtol=1e-12, ftol=1e-12)
    return fit.x[:3], fit.x[3:], float(np.sqrt(np.mean(fit.fun ** 2)))


def score_fit(p_prox, R_prox, p_dist, R_dist):
    """Symmetric centre of rotation, SCoRE (Ehrig et al. 2006, J Biomech 39:2798).

    The joint centre is a point fixed in both segments: ``c_p`` in the proximal frame
    and ``c_d`` in the distal frame, with ``p_p + R_p c_p = p_d + R_d c_d`` in every
    frame. Both are found together by linear least squares over the frames.

    Parameters
    ----------
    p_prox, p_dist : array, shape (F, 3)
    R_prox, R_dist : array, shape (F, 3, 3)
        Segment frames (columns = axes in the lab).

    Returns
    -------
    c_prox : array, shape (3,)
        The centre in the proximal frame (mean of the two segments' estimates).
    c_dist : array, shape (3,)
        The centre in the distal frame.
    rms : float
        RMS lab distance between the two segments' estimates of the centre (a
        measure of how well the joint behaves as a ball joint).
    """
    ok = (np.isfinite(p_prox).all(1) & np.isfinite(p_dist).all(1)
          & np.isfinite(R_prox).all((1, 2)) & np.isfinite(R_dist).all((1, 2)))
    if ok.sum() < 3:
        raise DataError("SCoRE needs at least three frames with both segments")
    A = np.concatenate([R_prox[ok], -R_dist[ok]], axis=2).reshape(-1, 6)
    b = (p_dist[ok] - p_prox[ok]).reshape(-1)
    z = np.linalg.lstsq(A, b, rcond=None)[0]
    cp, cd = z[:3], z[3:]
    gp = p_prox[ok] + R_prox[ok] @ cp
    gd = p_dist[ok] + R_dist[ok] @ cd
    mid_local = _to_local(p_prox[ok], R_prox[ok], 0.5 * (gp + gd)).mean(axis=0)
    return mid_local, cd, float(np.sqrt(np.mean(((gp - gd) ** 2).sum(axis=1))))


@dataclass
class FunctionalCentre:
    """A joint's functional centre in the frame of the marker it is placed from.

    Attributes
    ----------
    joint : str
    proximal : str
        The virtual marker whose frame the centre is expressed in (``root`` for ``rhips``).
    sphere : array, shape (3,)
        Sphere-fit centre in that frame, script units.
    score : array, shape (3,) or None
        SCoRE centre (needs three or more distal markers).
    sphere_rms, score_rms : float
    radii : array, shape (K,)
    markers : list of str
    frames : int
    """

    joint: str
    proximal: str
    sphere: np.ndarray
    score: np.ndarray | None
    sphere_rms: float
    score_rms: float | None
    radii: np.ndarray
    markers: list
    frames: int
    units: str | None = None

    def centre(self, method: str = "score") -> np.ndarray:
        """The centre from ``method`` (``'score'`` if available, else ``'sphere'``)."""
        if method == "score" and self.score is not None:
            return self.score
        return self.sphere

    def __str__(self) -> str:
        s = (f"{self.joint} functional centre in the {self.proximal} frame ({self.units or 'units'}), "
             f"{len(self.markers)} markers, {self.frames} frames:\n"
             f"  sphere fit {_vec(self.sphere)} (residual RMS {self.sphere_rms:.4f})")
        if self.score is not None:
            s += f"\n  SCoRE      {_vec(self.score)} (residual RMS {self.score_rms:.4f})"
        return s


def offset_params(script, joint: str):
    """How a script places ``joint`` in pass 1: its base marker and the offset expressions.

    The pattern is ``position J P ... 0`` (J at P, with P's orientation) followed by
    ``move J x y z``: J = P + R_P (x, y, z).

    Returns
    -------
    index : int
        Script index of the ``position`` command (P's state just before it is the frame).
    base : str
        P.
    offset : tuple of 3 Expr
    """
    script = _script(script)
    first = script.passes[0] if script.passes else None
    cmds = script.commands
    for i, c in enumerate(cmds):
        if c.pass_name != first or c.target != joint:
            continue
        if (isinstance(c, Position) and c.t.is_constant and c.t.evaluate({}) == 0.0
                and i + 1 < len(cmds) and isinstance(cmds[i + 1], Move) and cmds[i + 1].target == joint):
            return i, c.m2, tuple(cmds[i + 1].offset)
        break
    raise ScriptError(f"pass {first} does not place {joint!r} as `position {joint} BASE ... 0` then "
                      f"`move {joint} x y z`, so its centre cannot be turned into parameters", source=script.source)


def functional_centre(script, trial, joint: str, markers, *, params=None, result=None,
                      frames=None) -> FunctionalCentre:
    """Best-fit centre of rotation of ``joint`` from the motion of the distal segment's markers.

    The distal markers (on the segment that turns about the joint, e.g. the thigh for
    a hip) are expressed in the frame of the marker the script places the joint from
    (pass 1, e.g. ``root`` for ``position rhips root RHIP 0``). In that frame they move on
    spheres about the joint centre: :func:`sphere_fit`. With three or more markers the
    distal segment also has a frame of its own (:func:`segment_frames`) and
    :func:`score_fit` gives the symmetric SCoRE estimate. A range-of-motion trial (hip
    circles) gives the best-conditioned fit.

    Parameters
    ----------
    script : Script, path or text
    trial : Trial
    joint : str
        A virtual marker placed by ``position J P ... 0`` + ``move J ...`` in pass 1.
    markers : list of str
        Distal segment markers (e.g. ``["RKNE", "RTHI"]``; three or more for SCoRE).
    params : dict, optional
    result : Result, optional
        A run with trace (of at least pass 1) to reuse.
    frames : slice or array, optional
        Frames to use.

    Returns
    -------
    FunctionalCentre
    """
    script = _script(script)
    idx, base, _ = offset_params(script, joint)
    res = result if result is not None else _pass1(script, trial, params)
    st = res.state(idx)
    if base not in st:
        raise DataError(f"{base} is not made before {joint}")
    p, R, _ = st[base]
    X = _as_points(res.trial, markers)  # in the script's units
    if frames is not None:
        p, R, X = p[frames], R[frames], X[:, frames]
    Xl = _to_local(p, R, X)
    c, radii, rms = sphere_fit(Xl)
    sc, sc_rms = None, None
    if len(markers) >= 3:
        pd, Rd = segment_frames(X)
        sc, _, sc_rms = score_fit(p, R, pd, Rd)
    return FunctionalCentre(joint, base, c, sc, rms, sc_rms, radii, list(markers), int(p.shape[0]), script.units)


def centre_params(script, centres: dict, *, params=None, method: str = "score"):
    """Parameter values that put joints at given centres (least squares over every coordinate).

    Parameters
    ----------
    script : Script, path or text
    centres : dict of str to FunctionalCentre or array (3,)
        Joint -> centre in its base marker's frame (see :func:`offset_params`).
    params : dict, optional
        Values of the parameters that are not solved for.
    method : {'score', 'sphere'}
        Which estimate of a FunctionalCentre to use.

    Returns
    -------
    values : dict of str to float
        The parameters appearing in the joints' ``move`` offsets (linearly).
    residual : dict of str to array, shape (3,)
        Per joint: centre minus where the script puts it with ``values`` (what the
        script's offsets cannot represent, e.g. a hip centre below the root's x axis
        when the script only has ``hip_width``).
    """
    script = _script(script)
    values = script.resolve_params(params)
    rows, rhs, names, placed = [], [], [], []
    for joint, cen in centres.items():
        c = np.asarray(cen.centre(method) if isinstance(cen, FunctionalCentre) else cen, dtype=float)
        _, _, off = offset_params(script, joint)
        placed.append((joint, c, off))
        for e in off:
            for n in e.names:
                if n not in names:
                    names.append(n)
    for joint, c, off in placed:
        for k, e in enumerate(off):
            row = np.zeros(len(names))
            v0 = dict(values)
            for n in names:
                v0[n] = 0.0
            const = e.evaluate(v0)
            for n in e.names:
                lin = _linear(e, {**values, **{m: 0.0 for m in names}}, n)
                if lin is None:
                    raise ScriptError(f"{joint}: the offset {e.text!r} is not linear in {n}", source=script.source)
                row[names.index(n)] = lin[0]
            rows.append(row)
            rhs.append(c[k] - const)
    if not names:
        return {}, {j: c for j, c, _ in placed}
    A, b = np.array(rows), np.array(rhs)
    sol = np.linalg.lstsq(A, b, rcond=None)[0]
    out = dict(zip(names, (float(v) for v in sol)))
    vals = {**values, **out}
    residual = {j: c - np.array([e.evaluate(vals) for e in off]) for j, c, off in placed}
    return out, residual


# =========================================================================== 2c. impossible situations


@dataclass
class Problem:
    """An impossible situation found in a processed trial.

    Attributes
    ----------
    kind : {'floor', 'length'}
        A foot joint below the floor, or a bone whose pass-1 length jumps away from its median.
    joint : str
    frames : list of (int, int)
        Runs of frames (start, stop), 0-based, stop excluded.
    worst : float
        Depth below the floor, or largest distance from the median length (script units).
    suspect : str or None
        The parameter most likely at fault.
    why : str
    """

    kind: str
    joint: str
    frames: list
    worst: float
    suspect: str | None
    why: str

    @property
    def n_frames(self) -> int:
        return sum(b - a for a, b in self.frames)

    def __str__(self) -> str:
        runs = ", ".join(f"{a}-{b - 1}" if b - a > 1 else f"{a}" for a, b in self.frames[:6])
        more = " ..." if len(self.frames) > 6 else ""
        what = "below the floor by up to" if self.kind == "floor" else "pass-1 length off its median by up to"
        return (f"{self.joint}: {what} {self.worst:.3f} in {self.n_frames} frame(s) [{runs}{more}]; "
                f"suspect {self.suspect or '?'}: {self.why}")


def _chain(script, joint):
    out, j = [], script.joint(joint)
    while j is not None and j.parent is not None:
        out.append((j.parent, j.name))
        j = script.joint(j.parent)
    return out


def find_problems(script, trial, *, params=None, floor: float = 0.0, up: str = "y", feet=None,
                  jump: float = 6.0, min_jump: float | None = None, floor_margin: float = 0.0) -> list:
    """Impossible situations of section 13.5.6: feet through the floor, bone lengths that jump.

    - **floor**: a foot joint (name containing toe, heel, foot or ankle, or ``feet``)
      lower than ``floor`` along ``up`` after the last pass. The suspect is the bone
      length on the way from the root whose value exceeds its pass-1 estimate
      (:func:`estimate_lengths`) by the most (in units of its spread).
    - **length**: a pass-1 bone distance further than ``max(jump * spread, min_jump)``
      from its median. The suspect is the pass-1 parameter used to build the bone's
      ends whose change best explains the deviation (largest share of the deviation
      over the trial explained by a change of that one parameter); a jump no
      parameter explains is probably a marker problem (swap, bad reconstruction).

    Parameters
    ----------
    script : Script, path or text
    trial : Trial
    params : dict, optional
    floor : float
        Floor height in the script's units (the lab's 0 by default).
    up : {'x', 'y', 'z'}
        Vertical axis of the lab (chapter axes: y).
    feet : list of str, optional
    jump : float
        Threshold in robust standard deviations.
    min_jump : float, optional
        Smallest deviation that counts (default 10 mm in the script's units).
    floor_margin : float
        Tolerance below the floor.

    Returns
    -------
    list of Problem
    """
    script = _script(script)
    values = script.resolve_params(params, trial.subject)
    res = run(script, trial, params=values)
    units = res.units
    if min_jump is None:
        min_jump = 10.0 * unit_scale("mm", units)
    ax = "xyz".index(up.lower())
    bones = length_params(script, values)
    estimates = {e.param: e for e in estimate_lengths(script, trial, params=values, result=res).values()}
    problems = []
    if feet is None:
        feet = [n for n in res.names if any(w in n.lower() for w in FOOT_WORDS)]
    for f in feet:
        h = res.position(f)[:, ax] - floor
        below = np.isfinite(h) & (h < -floor_margin)
        if not below.any():
            continue
        chain = _chain(script, f)
        cands = [b.param for b in bones if (b.parent, b.child) in chain]
        best, why = None, "no bone length on the way from the root"
        scores = {}
        for n in dict.fromkeys(cands):
            e = estimates.get(n)
            if e is not None and np.isfinite(e.value):
                scores[n] = (values[n] - e.value) / max(e.spread, 1e-9 + 1e-6 * abs(e.value))
        if scores:
            best = max(scores, key=lambda n: scores[n])
            e = estimates[best]
            why = (f"{best} = {values[best]:g} but the pass-1 distances say {e.value:.3f} "
                   f"(spread {e.spread:.3f}); a bone too long puts the foot low")
        elif cands:
            best, why = cands[0], "the nearest bone length above the joint"
        problems.append(Problem("floor", f, _runs(below), float(-np.nanmin(h)), best, why))
    st = res.state(script.passes[0]) if script.passes else {}
    pass1 = [c for c in script.commands if c.pass_name == (script.passes[0] if script.passes else None)]
    seen = set()
    for b in bones:
        if (b.parent, b.child) in seen or b.parent not in st or b.child not in st:
            continue
        seen.add((b.parent, b.child))
        d = np.linalg.norm(st[b.child][0] - st[b.parent][0], axis=1)
        med, sd, _, _ = _robust(d)
        dev = d - med
        bad = np.isfinite(dev) & (np.abs(dev) > max(jump * sd, min_jump))
        if not bad.any():
            continue
        cands = []
        for q in pass1:
            if q.target in (b.parent, b.child):
                cands += [n for n in q.param_names() if n not in cands]
        best, why, share = None, "no parameter explains it: look at the markers", 0.0
        ok = np.isfinite(dev)
        for n in cands:
            h = 1e-3 * max(1.0, abs(values[n]))
            rp = run(script, trial, params={**values, n: values[n] + h}, passes=script.passes[0], previous=res)
            s1 = rp.state(script.passes[0])
            dp = np.linalg.norm(s1[b.child][0] - s1[b.parent][0], axis=1)
            s = (dp - d) / h
            good = ok & np.isfinite(s)
            ss, dd = float(s[good] @ s[good]), float(dev[good] @ dev[good])
            if ss > 0 and dd > 0:
                frac = float(s[good] @ dev[good]) ** 2 / (ss * dd)
                if frac > share:
                    share, best = frac, n
        if best is not None and share > 0.1:
            why = f"a change of {best} alone explains {100 * share:.0f}% of the length's variation"
        else:
            best = None
        problems.append(Problem("length", b.child, _runs(bad), float(np.nanmax(np.abs(dev[bad]))), best,
                                f"{b.parent}-{b.child} median {med:.3f}, spread {sd:.3f}; " + why))
    return problems


# =========================================================================== 2. self-calibration


@dataclass
class SelfCalibration:
    """Parameters found from motion by :func:`self_calibrate`.

    Attributes
    ----------
    values : dict of str to float
        The parameters found (lengths, and offsets from joint centres).
    params : dict of str to float
        Every parameter of the script with ``values`` applied: ``mt.run(script, trial, params=...)``.
    lengths : dict of str to LengthEstimate
    centres : dict of str to FunctionalCentre
    centre_residual : dict of str to array, shape (3,)
    method : str
        ``'score'`` or ``'sphere'``: which centre estimate set the offsets.
    """

    values: dict
    params: dict
    lengths: dict
    centres: dict
    centre_residual: dict
    method: str
    units: str | None = None

    def __str__(self) -> str:
        lines = [f"self-calibration ({self.units or 'units'}):"]
        if self.lengths:
            lines.append("  bone lengths (median of pass-1 distances):")
            lines += [f"    {e}" for e in self.lengths.values()]
        for c in self.centres.values():
            lines += ["  " + s for s in str(c).splitlines()]
        offs = {k: v for k, v in self.values.items() if k not in self.lengths}
        if offs:
            lines.append(f"  offsets from the {self.method} centres: "
                         + ", ".join(f"{k} = {v:.4f}" for k, v in offs.items()))
            for j, r in self.centre_residual.items():
                lines.append(f"    {j}: centre not representable by the script's offsets "
                             f"{_vec(r)}")
        return "\n".join(lines)


def self_calibrate(script, trial, *, centres=None, lengths=True, params=None, method: str = "score",
                   free=None) -> SelfCalibration:
    """Self-calibration from an unknown motion (13.5.6): joint centres first, then bone lengths.

    Parameters
    ----------
    script : Script, path or text
    trial : Trial
        A motion that moves the joints well (a range-of-motion trial).
    centres : dict of str to list of str, optional
        ``joint -> distal markers`` for :func:`functional_centre`, e.g.
        ``{"rhips": ["RKNE", "RTHI", ...], "lhips": [...]}``; the joints' offset
        parameters are set from the centres by :func:`centre_params`.
    lengths : bool or dict
        True: every inferred length parameter (:func:`length_params`); a dict as in
        :func:`estimate_lengths`; False: none. Lengths are measured after the offsets
        were updated (pass 1 depends on them).
    params : dict, optional
        Start values.
    method : {'score', 'sphere'}
    free : list of str, optional
        Keep only these parameters in ``values``.

    Returns
    -------
    SelfCalibration
    """
    script = _script(script)
    values = script.resolve_params(params, trial.subject)
    found, fc, resid = {}, {}, {}
    if centres:
        res = _pass1(script, trial, values)
        for joint, markers in centres.items():
            fc[joint] = functional_centre(script, trial, joint, markers, result=res)
        found, resid = centre_params(script, fc, params=values, method=method)
        values = {**values, **found}
    est = {}
    if lengths:
        est = estimate_lengths(script, trial, None if lengths is True else lengths, params=values)
        for n, e in est.items():
            if np.isfinite(e.value):
                found[n] = e.value
    if free is not None:
        found = {k: v for k, v in found.items() if k in free}
        est = {k: v for k, v in est.items() if k in free}
    params_out = {**script.resolve_params(params, trial.subject), **found}
    return SelfCalibration(found, params_out, est, fc, resid, method, script.units)


# =========================================================================== writing scripts

_BEGIN = "# --- calibration (mocaptutor, section 13.5.6) ---"
_END = "# --- end of calibration ---"


def fitted_script(script, values: dict, notes=()) -> str:
    """The script's text with new values in its ``param`` lines and a comment block at the top.

    Parameters
    ----------
    script : Script, path or text
    values : dict of str to float
        New values (other parameters keep their text).
    notes : iterable of str
        Lines for the comment block (how the values were found); a block written by an
        earlier calibration is replaced.

    Returns
    -------
    str
    """
    script = _script(script)
    _check_free(script, list(values))
    lines = script.text.splitlines()
    for name, v in values.items():
        p = script.param_defs[name]
        line = lines[p.line - 1]
        m = re.match(rf"^(\s*param\s+{re.escape(name)}\s+)(.*?)(\s*#.*)?$", line)
        if m is None:
            raise ScriptError(f"cannot rewrite the param line of {name}", p.line, p.column, script.source)
        old, new = m.group(2), _fmt(v)
        comment = m.group(3) or ""
        if comment and len(new) < len(old):
            new = new.ljust(len(old))
        lines[p.line - 1] = m.group(1) + new + comment
    if lines and lines[0].strip() == _BEGIN:
        try:
            end = lines.index(_END)
            lines = lines[end + 1:]
        except ValueError:
            pass
    block = [_BEGIN] + [("# " + n).rstrip() for t in notes for n in str(t).splitlines()] + [_END]
    text = "\n".join(block + lines) + "\n"
    parse_script(text, source=script.source)  # the result must still be a valid script
    return text


def write_fitted_script(path, script, values: dict, notes=(), inputs=()) -> str:
    """Write :func:`fitted_script` atomically to ``path`` (never over the script or ``inputs``).

    Returns the text written.
    """
    from .io.safe import write_text

    script = _script(script)
    text = fitted_script(script, values, notes)
    protect = list(inputs) + ([script.source] if script.source and os.path.exists(script.source) else [])
    write_text(path, text, inputs=protect)
    return text
