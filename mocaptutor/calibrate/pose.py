"""Route 1 of section 13.5.6: a known pose (calibration pose) fitted by least squares.

:func:`fit_pose` adjusts the free parameters until the processed angles of a trial of a
known pose match the known angles, and says what the pose cannot tell (parameters with
no effect, combinations it cannot separate) and how much an error in the pose itself
moves each fitted value (:class:`PoseFit`).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from ..errors import DataError
from ..runner import run
from ..script import as_script
from ..angles import angle_difference
from ._common import check_free, rms_frames, vec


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
        d = angle_difference(result.angles(j), known[j])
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
                     + "; ".join(f"{j} {vec(r)}" for j, r in worst))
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
    script = as_script(script)
    free = list(free) if free is not None else list(script.param_defs)
    check_free(script, free)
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
    fill = {j: ~np.isfinite(angle_difference(r0.angles(j), known[j])) for j in joints}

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
        d = angle_difference(result.angles(j), known[j])
        sing |= ~np.isfinite(d).all(axis=1)
        residual[j] = rms_frames(d)
    v = f_of(result)
    values = dict(zip(free, (float(t) for t in x)))
    return PoseFit(values=values, start=dict(zip(free, (float(t) for t in x0))),
                   params={**base, **values}, joints=joints, residual=residual,
                   rms=float(np.sqrt(np.mean(v ** 2))) if v.size else 0.0, undetermined=undetermined,
                   singular_values=sv, null_space=null, column_rms=dict(zip(free, (float(c) for c in col))),
                   pose_error=pose_err, pose_error_worst=worst, pose_error_rss=rss,
                   pose_error_deg=float(pose_error_deg), frames=F, singular_frames=int(sing.sum()),
                   success=success, message=message, nfev=nfev, units=script.units, jacobian=J)
