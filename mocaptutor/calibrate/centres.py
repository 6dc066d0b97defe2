"""Route 2 of section 13.5.6, joint centres: functional centres of rotation from motion.

Segment frames from markers (:func:`segment_frames`), a sphere fit and the symmetric
SCoRE fit (:func:`sphere_fit`, :func:`score_fit`), a joint's centre in the frame of the
marker the script places it from (:func:`functional_centre`), and the script's offset
parameters that put it there (:func:`offset_params`, :func:`centre_params`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from ..errors import DataError, ScriptError
from ..script.commands import Move, Position
from ..script import as_script
from ._common import linear, pass1, vec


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
             f"  sphere fit {vec(self.sphere)} (residual RMS {self.sphere_rms:.4f})")
        if self.score is not None:
            s += f"\n  SCoRE      {vec(self.score)} (residual RMS {self.score_rms:.4f})"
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
    script = as_script(script)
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
    script = as_script(script)
    idx, base, _ = offset_params(script, joint)
    res = result if result is not None else pass1(script, trial, params)
    st = res.state(idx)
    if base not in st:
        raise DataError(f"{base} is not made before {joint}")
    p, R = st[base].position, st[base].orientation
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
    script = as_script(script)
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
                lin = linear(e, {**values, **{m: 0.0 for m in names}}, n)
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
