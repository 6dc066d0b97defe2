"""What a whole-skeleton fit produced, with the same reading interface as a processor run.

:class:`Fit` answers ``position``, ``orientation``, ``singular``, ``angles``, ``gimbal``,
``angle_singular``, ``angle_names``, ``bone_lengths``, ``joints``, ``names``, ``n_frames``,
``time`` and ``units`` as :class:`mocaptutor.Result` does, so the widgets, the writers and the
comparisons take either. It adds how well the skeleton fits the markers: ``residual`` (F,),
the RMS distance between the seen markers and the model's, and
:meth:`Fit.marker_residual` per marker.
"""
from __future__ import annotations

import difflib

import numpy as np

from ..angles import joint_angles, unwrap_degrees

__all__ = ["Fit"]


class Fit:
    """A fitted skeleton over all frames.

    Attributes
    ----------
    script : Script
    trial : Trial
        The input, in the script's units.
    params : dict
        Parameter values of the script (for the skeleton and the warm start).
    model : Model
        Skeleton and marker offsets (:func:`mocaptutor.ik.build_model`).
    twopass : Result
        The processor's own run of the trial, the warm start.
    residual : array, shape (F,)
        RMS over the seen markers of the distance between marker and model marker, script units.
    markers : list of str
        The fitted markers, in the order of :attr:`marker_residuals`.
    marker_residuals : array, shape (F, M)
        Distance of every marker from its model marker (NaN where the marker is not seen).
    model_markers : array, shape (F, M, 3)
        Where the fitted skeleton puts every marker, also where it was not seen.
    success : bool array, shape (F,)
    nfev : int array, shape (F,)
        Function evaluations of each frame's least-squares fit.
    reports : list
        Always empty: a fit has no singular commands (see :meth:`singular`).
    engine : str
        ``'ik'``.
    """

    engine = "ik"

    def __init__(self, script, trial, params, model, twopass, root, q, residual, marker_residuals, model_markers,
                 success, nfev, undetermined):
        self.script, self.trial, self.params, self.model = script, trial, params, model
        self.twopass = twopass
        self.residual = residual
        self.markers = list(model.chain.markers)
        self.marker_residuals = marker_residuals
        self.model_markers = model_markers
        self.success, self.nfev = success, nfev
        self.reports = []
        self._undetermined = undetermined
        self._q = q                      # (F, K, 3) degrees
        self._root = root                # (F, 3)
        self._p, self._R = self._poses()
        self._angles = {}

    def _poses(self):
        ch = self.model.chain
        F, K = self._q.shape[:2]
        p = np.full((F, K, 3), np.nan)
        R = np.full((F, K, 3, 3), np.nan)
        q = np.radians(self._q)
        for f in range(F):
            if np.isfinite(self._root[f]).all():
                p[f], R[f], _ = ch.pose(self._root[f], q[f])
        return ({n: np.ascontiguousarray(p[:, k]) for k, n in enumerate(ch.names)},
                {n: np.ascontiguousarray(R[:, k]) for k, n in enumerate(ch.names)})

    # --- the Result interface ---------------------------------------------------------------
    @property
    def units(self) -> str:
        return self.trial.units

    @property
    def n_frames(self) -> int:
        return self.trial.n_frames

    @property
    def time(self) -> np.ndarray:
        return self.trial.time

    @property
    def names(self) -> list:
        """The skeleton's joints, root first."""
        return list(self.model.chain.names)

    @property
    def joints(self) -> list:
        """The script's joint lines for the fitted joints."""
        return [j for j in self.script.joints if j.name in self._p]

    def _lookup(self, table, name):
        if name in table:
            return table[name]
        if name in self.trial.markers:
            return None
        close = difflib.get_close_matches(name, self.names + self.trial.labels, n=3)
        hint = f"; did you mean {' or '.join(close)}?" if close else ""
        raise KeyError(f"no joint or marker {name!r} in this fit{hint}")

    def position(self, name: str) -> np.ndarray:
        """A joint's fitted position (or a captured marker's), shape (F, 3)."""
        p = self._lookup(self._p, name)
        return self.trial.markers[name] if p is None else p

    def orientation(self, name: str) -> np.ndarray:
        """A joint's fitted frame, shape (F, 3, 3), columns = x, y, z axes in the lab."""
        R = self._lookup(self._R, name)
        if R is None:
            return np.broadcast_to(np.eye(3), (self.n_frames, 3, 3))
        return R

    def singular(self, name: str) -> np.ndarray:
        """Frames where a joint is not fixed by the markers, shape (F,) bool.

        A fit has no singular configuration of its own: a joint is flagged only in frames where
        no seen marker moves with it (it then keeps its warm-start angles), or where the frame
        could not be fitted at all.
        """
        self._lookup(self._p, name)
        if name not in self._undetermined:
            return np.zeros(self.n_frames, bool)
        return self._undetermined[name]

    def angles(self, name: str, sequence: str | None = None, relative: bool = True) -> np.ndarray:
        """Angles in degrees, shape (F, 3); as :meth:`mocaptutor.Result.angles`.

        The fitted frames are factored as a run's are, so in the joint's own sequence they are
        the fitted angles (in the principal range, made continuous over time).
        """
        return self._angle(name, sequence, relative)[0]

    def gimbal(self, name: str, sequence: str | None = None, relative: bool = True) -> np.ndarray:
        """Frames near gimbal lock in :meth:`angles`, shape (F,) bool."""
        return self._angle(name, sequence, relative)[1]

    def angle_singular(self, name: str) -> np.ndarray:
        """Frames where an angle is built from undetermined joints, shape (F,) bool."""
        out = self._angle_output(name)
        if out is not None:
            s = self.singular(out.distal)
            return s | self.singular(out.proximal) if out.proximal else s
        j = self.script.joint(name)
        s = self.singular(name)
        return s | self.singular(j.parent) if (j is not None and j.parent is not None) else s

    @property
    def angle_names(self) -> list:
        """Every joint with a parent and every named angle output of the script."""
        out = [j.name for j in self.joints if j.parent is not None]
        return out + [a.name for a in self.script.angle_outputs
                      if a.distal in self._p and (a.proximal is None or a.proximal in self._p)]

    def bone_lengths(self) -> dict:
        """Distance from each joint to its parent in every frame (constant in a fit): name -> (F,)."""
        return {j.name: np.linalg.norm(self._p[j.name] - self._p[j.parent], axis=1)
                for j in self.joints if j.parent is not None}

    def _angle_output(self, name):
        return next((a for a in self.script.angle_outputs if a.name == name), None)

    def _angle(self, name, sequence, relative):
        key = (name, sequence, relative)
        if key in self._angles:
            return self._angles[key]
        out = self._angle_output(name)
        if out is not None:
            Rp = self.orientation(out.proximal) if (out.proximal and relative) else None
            raw, gimbal = joint_angles(self.orientation(out.distal), sequence or out.sequence, Rp,
                                       continuous=False)
            offs = [e.evaluate(self.params) for e in out.offset] if out.offset else (0.0, 0.0, 0.0)
            ang = unwrap_degrees(np.stack([out.sign[n] * raw[:, out.order[n]] + offs[n] for n in range(3)], 1))
        else:
            j = self.script.joint(name)
            seq = sequence or (j.sequence if j is not None else "ZXY")
            parent = j.parent if (j is not None and relative) else None
            ang, gimbal = joint_angles(self.orientation(name), seq, self.orientation(parent) if parent else None)
        self._angles[key] = (ang, gimbal)
        return ang, gimbal

    # --- how well it fits ---------------------------------------------------------------------
    def marker_residual(self, name: str) -> np.ndarray:
        """Distance of one marker from the model's, shape (F,), NaN where it was not seen."""
        return self.marker_residuals[:, self.markers.index(name)]

    def model_marker(self, name: str) -> np.ndarray:
        """Where the fitted skeleton puts a marker, shape (F, 3) (also in its gaps)."""
        return self.model_markers[:, self.markers.index(name)]

    def __repr__(self) -> str:
        r = self.residual[np.isfinite(self.residual)]
        med = f"{np.median(r):.3g}" if len(r) else "nan"
        return (f"Fit({len(self.names)} joints, {len(self.markers)} markers, {self.n_frames} frames, "
                f"median marker RMS {med} {self.units})")
