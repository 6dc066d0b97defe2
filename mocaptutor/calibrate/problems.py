"""Route 2 of section 13.5.6, impossible situations: feet through the floor, bone lengths that jump."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..runner import run
from ..singular import runs
from ..trial import unit_scale
from ..script import as_script
from ._common import robust
from .lengths import estimate_lengths, length_params

#: Names of the joints :func:`find_problems` checks against the floor (substrings).
FOOT_WORDS = ("toe", "heel", "foot", "ankle")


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
    script = as_script(script)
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
        problems.append(Problem("floor", f, runs(below), float(-np.nanmin(h)), best, why))
    st = res.state(script.passes[0]) if script.passes else {}
    pass1 = [c for c in script.commands if c.pass_name == (script.passes[0] if script.passes else None)]
    seen = set()
    for b in bones:
        if (b.parent, b.child) in seen or b.parent not in st or b.child not in st:
            continue
        seen.add((b.parent, b.child))
        d = np.linalg.norm(st[b.child].position - st[b.parent].position, axis=1)
        med, sd, _, _ = robust(d)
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
            dp = np.linalg.norm(s1[b.child].position - s1[b.parent].position, axis=1)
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
        problems.append(Problem("length", b.child, runs(bad), float(np.nanmax(np.abs(dev[bad]))), best,
                                f"{b.parent}-{b.child} median {med:.3f}, spread {sd:.3f}; " + why))
    return problems
