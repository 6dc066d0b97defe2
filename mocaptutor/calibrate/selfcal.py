"""Route 2 of section 13.5.6 as one step: joint centres, then bone lengths, from an unknown motion."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..script import as_script
from ._common import pass1, vec
from .centres import centre_params, functional_centre
from .lengths import estimate_lengths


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
                             f"{vec(r)}")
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
    script = as_script(script)
    values = script.resolve_params(params, trial.subject)
    found, fc, resid = {}, {}, {}
    if centres:
        res = pass1(script, trial, values)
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
