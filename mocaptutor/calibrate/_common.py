"""Helpers shared by the calibration modules: reading a script, angles, statistics, formatting."""
from __future__ import annotations

import numpy as np

from ..errors import ScriptError
from ..runner import run

#: Robust spread: MAD times this estimates a Gaussian standard deviation.
MAD_TO_SD = 1.4826


def check_free(script, names):
    unknown = [n for n in names if n not in script.param_defs]
    if unknown:
        raise ScriptError(f"the script has no parameter {unknown[0]!r} (parameters: "
                          f"{', '.join(script.param_defs) or 'none'})", source=script.source)


def linear(expr, values, name):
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


def vec(v) -> str:
    """A 3-vector as ``(x, y, z)`` with 4 decimals."""
    return "(" + ", ".join(f"{float(c):.4f}" for c in v) + ")"


def robust(x):
    """(median, MAD as a standard deviation, IQR, n) of the finite values of x."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return np.nan, np.nan, np.nan, 0
    med = float(np.median(x))
    mad = float(np.median(np.abs(x - med))) * MAD_TO_SD
    q1, q3 = np.percentile(x, [25, 75])
    return med, mad, float(q3 - q1), int(x.size)


def rms_frames(d):
    """RMS over the frames whose three components are all finite, (3,); NaN if there are none.

    Parameters
    ----------
    d : array, shape (F, 3)
    """
    ok = np.isfinite(d).all(axis=1)
    return np.sqrt(np.mean(d[ok] ** 2, axis=0)) if ok.any() else np.full(3, np.nan)


def pass1(script, trial, params):
    """A run of the script's first pass only (where joints come from markers, without bone lengths)."""
    return run(script, trial, params=params, passes=script.passes[0])
