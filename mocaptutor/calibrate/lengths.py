"""Route 2 of section 13.5.6, bone lengths: robust statistics of pass-1 joint distances over time."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import DataError
from ..script.commands import Move, Position
from ..script import as_script
from ._common import check_free, linear, pass1, robust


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
    script = as_script(script)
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
        lin = linear(e, values, name)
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
    script = as_script(script)
    values = script.resolve_params(params, trial.subject)
    if lengths is None:
        bones = [b for b in length_params(script, values) if not b.circular]
    else:
        inferred = {(b.param, b.parent, b.child): b for b in length_params(script, values)}
        bones = []
        for name, pairs in lengths.items():
            check_free(script, [name])
            for parent, child in pairs:
                bones.append(inferred.get((name, parent, child), LengthParam(name, parent, child, 1.0, 1, 0)))
    res = result if result is not None else pass1(script, trial, values)
    st = res.state(script.passes[0]) if res.trace is not None else None

    def pos(name):
        if st is not None and name in st:
            return st[name].position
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
            med, sd, _, _ = robust(d)
            per[f"{b.parent}-{b.child}"] = (med, sd)
            all_d.append(d)
        med, sd, iqr, n = robust(np.concatenate(all_d))
        out[name] = LengthEstimate(name, med, med, sd, iqr, n, group, per, float(values[name]),
                                   any(b.circular for b in group))
    return out
