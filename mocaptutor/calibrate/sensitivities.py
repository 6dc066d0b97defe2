"""Route 3 of section 13.5.6: sensitivity, how much each joint angle changes per unit of a parameter."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..runner import run
from ..script import as_script
from ..angles import angle_difference
from ._common import check_free, rms_frames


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
    script = as_script(script)
    check_free(script, [param])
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
        d = angle_difference(rp.angles(j), rm.angles(j)) / (2 * h)
        der[j] = d
        rms[j] = rms_frames(d)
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
    script = as_script(script)
    names = list(params) if params is not None else list(script.param_defs)
    base = run(script, trial, params=values)
    out = {}
    for n in names:
        s = sensitivity(script, trial, n, params=values, joints=joints, previous=base)
        out[n] = {j: float(r[component]) if component is not None else float(np.nanmax(r)) if np.isfinite(r).any()
                  else float("nan") for j, r in s.rms.items()}
    return out
