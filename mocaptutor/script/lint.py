"""Findings about a script that runs but may not do what its author meant.

``lint`` reports the book's trailing punctuation, parameters nobody uses,
a missing ``units`` line, markers the trial lacks (with the closest labels),
and skeleton lines that name markers the script never makes. A script that does
not parse gives one finding of severity ``error``.
"""
from __future__ import annotations

import difflib

from ..errors import ScriptError
from .commands import Lint
from .parser import parse_script


def lint(script, trial=None, source: str | None = None) -> list:
    """Check a script (and, optionally, that a trial has the markers it reads).

    Parameters
    ----------
    script : Script or str
    trial : Trial, optional

    Returns
    -------
    list of Lint
        Sorted by line; ``severity`` is ``'error'`` or ``'warning'``.
    """
    if isinstance(script, str):
        try:
            script = parse_script(script, source=source or "<script>")
        except ScriptError as e:
            return [Lint(e.line, e.column, e.message, "error", e.source)]
    src = script.source
    out = list(script.warnings)
    if script.units is None and script.commands:
        out.append(Lint(1, 1, "the script declares no units (add e.g. 'units in'); the trial's units "
                              "are used as they are", source=src))
    used = set()
    for c in script.commands:
        used |= c.param_names()
    for a in script.angle_outputs:
        for e in a.offset:
            used |= e.names
    for p in script.param_defs.values():
        used |= p.expr.names
    for name, p in script.param_defs.items():
        if name not in used:
            out.append(Lint(p.line, p.column, f"parameter {name!r} is never used", source=src))
    made = set(script.defined())
    for j in script.joints:
        if j.name not in made:
            out.append(Lint(j.line, j.column, f"joint {j.name!r} is not a marker the script makes", source=src))
    for a in script.angle_outputs:
        for m in (a.proximal, a.distal):
            if m is not None and m not in made:
                out.append(Lint(a.line, a.column, f"angles {a.name}: {m!r} is not a marker the script makes",
                                source=src))
    if trial is not None:
        labels = list(trial.markers)
        seen = set()
        made_so_far = set()
        for c in script.commands:
            for name in c.reads():
                if name in made_so_far or name in trial.markers or name in seen or name in made:
                    continue
                seen.add(name)
                close = difflib.get_close_matches(name, labels, n=3, cutoff=0.5)
                hint = f"; closest labels: {', '.join(close)}" if close else ""
                col = c.column + max(c.text.find(" " + name) + 1, 0)
                out.append(Lint(c.line, col, f"the trial has no marker {name!r}{hint}", "error", src))
            made_so_far.add(c.target)
    out.sort(key=lambda f: (f.line, f.column))
    return out
