"""The model a whole-skeleton fit needs: the script's skeleton and where each marker sits on it.

Section 13.5.6 lists the parameters as bone lengths, joint-centre offsets from the markers and
rotational offsets between marker and joint frames. A fit of the whole skeleton needs the same
facts in another form:

- **the skeleton**: the script's ``joint`` lines, each joint at the constant pass-2 bone vector
  in its parent's frame (:func:`mocaptutor.skeleton.bone_offsets`);
- **the marker offsets**: every marker at a constant position in the frame of one segment.

The segment a marker rides on is the one in whose two-pass frames it moves least over the
trial and the calibration trial together (ties, which only happen between segments that
keep one relative pose in both, go to the joint nearer the root). Its offset comes, by preference, from a
calibration trial whose pose is known (13.5.6): the skeleton is put in that pose (the root
where the processor, or the stored truth, puts it) and each marker is written in its
segment's frame, averaged over the calibration frames. Without a calibration trial the offset
is the median of the same quantity over the two-pass run of the trial itself.
"""
from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from ..angles import matrix_from_euler
from ..errors import DataError
from ..runner import run
from ..skeleton import bone_offsets, bone_vectors, build_tree, good_frames
from .kinematics import Chain

__all__ = ["Model", "build_model", "TIE", "MAX_SPREAD"]

#: Markers that move more than this fraction of the median bone length in their best segment
#: (RMS) ride on no segment of the skeleton (arms on a legs-only script) and are left out.
MAX_SPREAD = 0.05

#: A marker goes to the first segment (root first) whose movement is within this factor of the least.
TIE = 1.25


@dataclass
class Model:
    """A skeleton with markers, ready to fit.

    Attributes
    ----------
    chain : Chain
    free : bool array, shape (K, 3)
        Angles the fit may change (a joint with no marker on it or below it stays at zero;
        a hinge keeps one angle).
    lower, upper : array, shape (K, 3)
        Bounds in degrees (``-inf``/``inf`` when free of limits).
    source : dict of str to str
        For every marker, where its offset came from: ``'calibration'`` or ``'two-pass'``.
    spread : dict of str to float
        For every marker, how far it moves (RMS, script units) in its segment's two-pass frames.
    left_out : dict of str to float
        Markers not fitted because they move more than ``max_spread`` in every segment, with
        their least movement.
    twopass : Result
        The processor's run of the trial the model was built on.
    trial : Trial
        That trial, as given.
    """

    chain: Chain
    free: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    source: dict
    spread: dict
    twopass: object
    left_out: dict
    trial: object = None

    def segment_of(self, marker: str) -> str:
        """Name of the joint whose frame carries ``marker``."""
        return self.chain.names[int(self.chain.segment[self.chain.markers.index(marker)])]

    @property
    def segments(self) -> dict:
        """Marker -> the joint that carries it (to reuse a model's choice: ``solve(..., segments=)``)."""
        return {m: self.chain.names[int(s)] for m, s in zip(self.chain.markers, self.chain.segment)}

    def offset_of(self, marker: str) -> np.ndarray:
        """``marker`` in its segment's frame, shape (3,), script units."""
        return self.chain.marker_offset[self.chain.markers.index(marker)].copy()


def _calibration_inputs(calibration, known, script, params):
    """(trial, known pose) of a calibration given as a path, a Trial or a synthetic Performance."""
    from ..calibrate import known_pose

    path = None
    if isinstance(calibration, (str, os.PathLike)):
        path = os.fspath(calibration)
        if isinstance(known, str) and known == "truth" or known == ["truth"]:
            from ..synth import load

            perf = load(path, units=script.units or "in")
            return perf.trial, perf.truth
        from ..io import read_trial

        return read_trial(path), known_pose(known, path)
    if hasattr(calibration, "trial") and hasattr(calibration, "truth"):  # a synthetic Performance
        truth = calibration.truth.to_units(script.units) if script.units else calibration.truth
        pose = truth if (known == "truth" or known == ["truth"]) else known_pose(known)
        return calibration.trial, pose
    if known == "truth" or known == ["truth"]:
        raise DataError("known='truth' needs a synthetic calibration file or Performance, not a bare Trial")
    return calibration, known_pose(known)


def _local(result, tree, markers):
    """Every marker in every defined joint frame of a run: dict (marker, joint) -> (n, 3)."""
    out = {}
    for j in tree:
        ok = good_frames(result, j.name)
        if not ok.any():
            continue
        p, R = result.position(j.name), result.orientation(j.name)
        for m in markers:
            x = result.trial.markers.get(m)
            if x is None:
                continue
            use = ok & np.isfinite(x).all(axis=1)
            if use.any():
                out[m, j.name] = bone_vectors(p[use], R[use], x[use])
    return out


def _assign(runs, tree, markers, segments):
    """Segment of every marker (least movement in the runs' frames) and its median offset in the first run."""
    locals_ = [_local(r, tree, markers) for r in runs]
    if not locals_[0]:
        raise DataError("the two-pass run defines no joint in any frame: nothing to attach the markers to")
    out = {}
    for m in markers:
        best = []
        for j in tree:
            if segments and m in segments and segments[m] != j.name:
                continue
            if (m, j.name) not in locals_[0]:
                continue
            v = np.concatenate([loc[m, j.name] for loc in locals_ if (m, j.name) in loc])
            med = np.median(v, axis=0)
            spread = float(np.sqrt(np.mean(np.sum((v - med) ** 2, axis=1))))
            best.append((spread, j.name, np.median(locals_[0][m, j.name], axis=0)))
        if not best:
            raise DataError(f"marker {m!r} is never seen together with a defined segment frame"
                            if not segments or m not in segments else
                            f"marker {m!r}: segment {segments[m]!r} is not a joint that the run defines")
        low = min(b[0] for b in best)
        # the first joint (root first) that moves hardly more than the least: an end joint shares
        # its parent's frame, a marker on a hinge axis is as still in both segments, and two
        # segments that never turn against each other differ only by noise
        out[m] = next(b for b in best if b[0] <= TIE * low + 1e-9)
    return out


def _pose_offsets(chain, cal_result, pose):
    """Every marker in its segment's frame with the skeleton in a known pose, averaged over frames."""
    from ..calibrate import pose_angles

    trial = cal_result.trial
    F = trial.n_frames
    names = chain.names
    angles = pose_angles(pose, [n for n in names if pose is None or _has(pose, n)], F)
    root = names[0]
    if pose is not None and hasattr(pose, "orientation") and hasattr(pose, "position") and _has(pose, root):
        p0 = np.asarray(pose.position(root), float)
        R0 = np.asarray(pose.orientation(root), float)
    else:
        p0 = np.asarray(cal_result.position(root), float)
        R0 = np.asarray(cal_result.orientation(root), float)
    P = {root: p0}
    R = {root: R0}
    for k, n in enumerate(names[1:], start=1):
        par = names[chain.parent[k]]
        a = angles.get(n)
        L = np.broadcast_to(np.eye(3), (F, 3, 3)) if a is None else matrix_from_euler(chain.sequence[k], a)
        P[n] = P[par] + np.einsum("fij,j->fi", R[par], chain.offset[k])
        R[n] = R[par] @ L
    out = {}
    for m, s in zip(chain.markers, chain.segment):
        if m not in trial.markers:
            continue
        v = bone_vectors(P[names[s]], R[names[s]], trial.markers[m])
        v = v[np.isfinite(v).all(axis=1)]
        if len(v):
            out[m] = v.mean(axis=0)
    return out


def _has(pose, name) -> bool:
    if isinstance(pose, dict):
        return name in pose
    names = getattr(pose, "names", None)
    return names is None or name in names


def _joint_dofs(tree, carried, hinge, limits):
    K = len(tree)
    free = np.repeat(carried[:, None], 3, axis=1)
    lower = np.full((K, 3), -np.inf)
    upper = np.full((K, 3), np.inf)
    index = {j.name: k for k, j in enumerate(tree)}
    hinge = {h: "x" for h in hinge} if not isinstance(hinge, dict) else dict(hinge)
    for name, axis in hinge.items():
        if name not in index:
            raise DataError(f"hinge: {name!r} is not a joint of the script ({', '.join(index)})")
        k = index[name]
        seq = tree[k].sequence.upper()
        ax = str(axis).upper()
        if seq.count(ax) != 1:
            raise DataError(f"hinge {name}: its sequence {tree[k].sequence} has no single {ax} angle")
        if k == 0:
            raise DataError("hinge: the root turns freely against the lab")
        free[k] &= np.array([c == ax for c in seq])
    for name, lim in (limits or {}).items():
        if name not in index:
            raise DataError(f"limits: {name!r} is not a joint of the script ({', '.join(index)})")
        lim = np.asarray(lim, dtype=float)
        if lim.shape != (3, 2) or np.any(lim[:, 0] >= lim[:, 1]):
            raise DataError(f"limits of {name} must be three (low, high) pairs in degrees with low < high")
        lower[index[name]], upper[index[name]] = lim[:, 0], lim[:, 1]
    return free, lower, upper


def build_model(script, trial, *, calibration=None, known="zero", params=None, hinge=(), limits=None,
                markers=None, segments=None, max_spread=MAX_SPREAD, twopass=None) -> Model:
    """The skeleton of ``script`` with the markers of ``trial`` attached.

    Parameters
    ----------
    script : Script
    trial : Trial
    calibration : path, Trial or Performance, optional
        A trial of a known pose for the marker offsets; without it they come from the
        two-pass run of ``trial``.
    known : "zero", "truth", list of "JOINT=A,B,C" or dict
        The calibration's pose, as ``mocaptutor calibrate --known`` names it.
    params : dict, optional
        Script parameters (for both runs).
    hinge : iterable of str or dict of str to str
        Joints that turn about one axis only (default their ``x``), e.g. ``{"rknee": "x"}``.
    limits : dict of str to array (3, 2), optional
        Lowest and highest value of each angle, degrees.
    markers : list of str, optional
        Markers to fit (default: every marker of the trial that is ever seen).
    segments : dict of str to str, optional
        Segment (joint name) of some markers, instead of the least-movement choice.
    max_spread : float
        Markers that move more than this fraction of the median bone length in every segment
        are left out (:attr:`Model.left_out`); markers named in ``markers`` or ``segments`` are kept.
    twopass : Result, optional
        A run of ``script`` on ``trial`` already made.

    Returns
    -------
    Model
    """
    r2 = twopass if twopass is not None else run(script, trial, params=params)
    tree = build_tree(r2.joints)
    names = [j.name for j in tree]
    K = len(tree)
    offsets = np.zeros((K, 3))
    cal_result, pose = None, None
    if calibration is not None:
        cal_trial, pose = _calibration_inputs(calibration, known, script, params)
        cal_result = run(script, cal_trial, params=params)
    try:
        bones = bone_offsets(r2, tree)
    except DataError:
        if cal_result is None:
            raise
        bones = bone_offsets(cal_result, tree)
    for k, j in enumerate(tree[1:], start=1):
        offsets[k] = bones[j.name].offset
    all_markers = [m for m in r2.trial.markers if np.isfinite(r2.trial.markers[m]).all(axis=1).any()]
    explicit = list(markers or ())
    if markers is None:
        markers = all_markers
    else:
        unknown = [m for m in markers if m not in r2.trial.markers]
        if unknown:
            raise DataError(f"the trial has no marker {unknown[0]!r}")
        markers = [m for m in markers if m in all_markers]
    if not markers:
        raise DataError("no marker of the trial is ever seen: nothing to fit")
    assigned = _assign([r2] + ([cal_result] if cal_result is not None else []), tree, markers, segments)
    lengths = np.linalg.norm(offsets[1:], axis=1)
    limit = max_spread * float(np.median(lengths[lengths > 0])) if (lengths > 0).any() else np.inf
    chosen = set(explicit) | set(segments or ())
    left_out = {m: assigned[m][0] for m in markers if assigned[m][0] > limit and m not in chosen}
    markers = [m for m in markers if m not in left_out]
    if not markers:
        raise DataError(f"every marker moves more than {limit:.3g} {r2.trial.units} in every segment: "
                        "nothing rides on the skeleton (pass markers= or segments= to choose)")
    index = {n: k for k, n in enumerate(names)}
    seg = np.array([index[assigned[m][1]] for m in markers], dtype=int)
    moff = np.array([assigned[m][2] for m in markers], dtype=float)
    parent = np.array([-1 if j.parent is None else index[j.parent] for j in tree], dtype=int)
    chain = Chain(names, parent, [j.sequence for j in tree], offsets, list(markers), seg, moff)
    source = {m: "two-pass" for m in markers}
    if cal_result is not None:
        for m, off in _pose_offsets(chain, cal_result, pose).items():
            i = chain.markers.index(m)
            chain.marker_offset[i] = off
            source[m] = "calibration"
    carried = chain.carries.any(axis=0)
    free, lower, upper = _joint_dofs(tree, carried, hinge, limits)
    spread = {m: assigned[m][0] for m in markers}
    return Model(chain, free, lower, upper, source, spread, r2, left_out, trial)
