"""What a whole-skeleton fit produced: a Result whose markers are the fitted joints.

:class:`Fit` is a :class:`mocaptutor.Result`, so ``position``, ``orientation``, ``singular``,
``angles``, ``gimbal``, ``angle_singular``, ``angle_names``, ``bone_lengths``, ``joints``,
``names``, ``n_frames``, ``time`` and ``units`` mean what they mean for a run, and the widgets,
the writers and the comparisons take either. It adds how well the skeleton fits the markers:
``residual`` (F,), the RMS distance between the seen markers and the model's, and
:meth:`Fit.marker_residual` per marker.
"""
from __future__ import annotations

import numpy as np

from ..frames import Marker
from ..result import Result

__all__ = ["Fit"]


class Fit(Result):
    """A fitted skeleton over all frames.

    Attributes
    ----------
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

    Notes
    -----
    ``names`` are the joints; ``singular(joint)`` flags the frames where no seen marker moves
    with the joint (it then keeps its warm-start angles) or where nothing could be fitted. A fit
    has no singular configuration of its own, and ``reports`` is empty. It keeps no trace.
    """

    def __init__(self, script, trial, params, model, twopass, root, q, residual, marker_residuals, model_markers,
                 success, nfev, undetermined):
        ch = model.chain
        F, K = q.shape[:2]
        p = np.full((F, K, 3), np.nan)
        R = np.full((F, K, 3, 3), np.nan)
        rad = np.radians(q)
        for f in range(F):
            if np.isfinite(root[f]).all():
                p[f], R[f], _ = ch.pose(root[f], rad[f])
        none = np.zeros(F, bool)
        joints = {n: Marker(np.ascontiguousarray(p[:, k]), np.ascontiguousarray(R[:, k]),
                            undetermined.get(n, none) | ~np.isfinite(root).all(axis=1))
                  for k, n in enumerate(ch.names)}
        super().__init__(script, trial, params, None, joints, [], "ik")
        self.model, self.twopass = model, twopass
        self.residual = residual
        self.markers = list(ch.markers)
        self.marker_residuals = marker_residuals
        self.model_markers = model_markers
        self.success, self.nfev = success, nfev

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
