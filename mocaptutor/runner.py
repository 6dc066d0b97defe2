"""Running a script over a trial (sections 13.5.2 and 13.5.4).

Two engines give the same numbers:

``engine="vector"`` (default)
    each command runs once over all frames with numpy: the fast path.
``engine="frame"``
    the chapter's "frame at a time" (:mod:`mocaptutor.frame_runner`): every
    frame goes through the whole script before the next one, with plain
    3-vectors and 3x3 matrices. It is written to be read, and the tests check
    that both engines agree.

A run may stop after the first ``stop`` commands or run only some passes, and
it keeps a *trace* (the marker each command wrote), so a notebook can show the
state after any line. With ``previous=`` a run reuses every command of an
earlier run whose inputs and numbers did not change: moving one parameter
slider re-runs only the commands downstream of it.
"""
from __future__ import annotations

import difflib
from dataclasses import fields, replace

import numpy as np

from . import frames as fr
from .errors import ScriptError
from .frame_runner import run_frames
from .result import Result, SingularReport, Step, _Marker, _value, _versions
from .script.commands import Chord, Copy, Move, Orient, Position, Rotate, Script
from .script.expr import Expr
from .script.parser import parse_script
from .singular import DEFAULT_TOL, orient_basis, singular_error
from .trial import Trial

__all__ = ["run", "Result", "Step", "SingularReport"]


def _as_script(script) -> Script:
    if isinstance(script, Script):
        return script
    if isinstance(script, str):
        return parse_script(script)
    raise TypeError("script must be a Script or its text")


def _select(script: Script, stop, passes):
    cmds = list(enumerate(script.commands))
    if passes is not None:
        if isinstance(passes, (str, int)):
            passes = [passes]
        passes = [str(p) for p in passes]
        unknown = [p for p in passes if p not in script.passes]
        if unknown:
            raise ScriptError(f"the script has no pass {unknown[0]!r} (passes: {', '.join(script.passes)})",
                              source=script.source)
        cmds = [(i, c) for i, c in cmds if c.pass_name in passes]
    if stop is not None:
        if stop < 0:
            raise ValueError("stop must be >= 0")
        cmds = [(i, c) for i, c in cmds if i < stop]
    return cmds


def _check_names(script: Script, cmds, trial: Trial):
    """Every marker read must be made above or be in the trial; targets must not be captured markers."""
    made = set()
    labels = list(trial.markers)
    for _, c in cmds:
        if c.creates() and c.target in trial.markers:
            raise ScriptError(
                f"{c.target!r} is a captured marker in the trial; give the virtual marker another name",
                c.line, c.column, script.source)
        for name in c.reads():
            if name in made or name in trial.markers:
                continue
            pool = sorted(made) + labels
            close = difflib.get_close_matches(name, pool, n=3, cutoff=0.5)
            if not close:
                close = [x for x in pool if x.lower() == name.lower()]
            col = c.column + max(c.text.find(" " + name) + 1, 0)
            if name in script.defined():
                raise ScriptError(
                    f"marker {name!r} does not exist at this point of the run (it is made by a command "
                    f"that was not run)", c.line, col, script.source)
            hint = f"; did you mean {' or '.join(close)}?" if close else ""
            near = "" if close else f" (the trial has: {', '.join(labels[:12])}{' ...' if len(labels) > 12 else ''})"
            raise ScriptError(f"the trial has no marker {name!r}{hint}{near}", c.line, col, script.source)
        made.add(c.target)


def run(script, trial: Trial, params: dict | None = None, engine: str = "vector", stop: int | None = None,
        passes=None, singular: str | None = None, tol: float | None = None, trace: bool = True,
        previous: "Result | None" = None) -> "Result":
    """Run a script over a trial.

    Parameters
    ----------
    script : Script or str
    trial : Trial
        Converted to the script's units first (when the script declares them).
    params : dict, optional
        Parameter values that replace the script's defaults (and the trial's subject values).
    engine : {"vector", "frame"}
    stop : int, optional
        Run only the commands before this index (0-based), e.g. ``stop=3`` runs three commands.
    passes : str or list of str, optional
        Run only these passes.
    singular : {"flag", "hold", "error"}, optional
        Default policy for orient commands that do not choose one (overrides the script's).
    tol : float, optional
        Default singular tolerance (sine of the angle), overriding the script's.
    trace : bool
        Keep every command's output (needed for ``after=`` and for ``previous=``).
    previous : Result, optional
        An earlier run on the same trial (of this script, or of an earlier version of its
        text in the same units): a command is re-used when the command at the same index
        does the same with the same numbers on unchanged inputs.

    Returns
    -------
    Result
    """
    script = _as_script(script)
    trial_in = trial
    if engine not in ("vector", "frame"):
        raise ValueError(f"engine must be 'vector' or 'frame', not {engine!r}")
    if singular is not None and singular not in ("flag", "hold", "error"):
        raise ValueError(f"singular must be flag, hold or error, not {singular!r}")
    values = script.resolve_params(params, trial.subject)
    if script.units is not None:
        trial = trial.to_units(script.units)
    cmds = [(i, c) for i, c in _select(script, stop, passes) if c.applies(trial.markers)]
    _check_names(script, cmds, trial)
    default_policy = singular or script.singular
    default_tol = tol if tol is not None else (script.tol if script.tol is not None else DEFAULT_TOL)
    plan = []
    for i, c in cmds:
        nums = tuple(_value(e, values, c, script) for e in c.exprs())
        if isinstance(c, Orient):
            policy = c.policy or default_policy
            t = nums[0] if c.tol is not None else default_tol
            plan.append((i, c, nums, policy, t))
        elif isinstance(c, Chord):  # undefined frames are flagged, or stop the run under "error"
            plan.append((i, c, nums, "error" if default_policy == "error" else "flag", None))
        else:
            plan.append((i, c, nums, None, None))
    reuse = None
    if engine == "vector":
        reuse = previous if (previous is not None and previous.trace is not None
                             and previous._trial_in is trial_in
                             and (previous.script is script or previous.script.units == script.units)) else None
        steps, state, reports, computed = _run_vector(script, trial, plan, keep=trace or reuse is not None,
                                                      previous=reuse)
    else:
        steps, state, reports = run_frames(script, trial, plan)
        computed = [i for i, *_ in plan]
    # the angles cached by an earlier run are handed on only within one script: another text may
    # name other sequences or parents for the same joints
    result = Result(script, trial, values, steps if trace else None, state, reports, engine, trial_in=trial_in,
                    previous=reuse if reuse is not None and reuse.script is script else None)
    result.recomputed = computed
    return result


# --- the vectorised engine --------------------------------------------------------------------


def _frozen(*arrays):
    """Make outputs read-only: results share arrays (and captured markers), so none may be changed."""
    for a in arrays:
        if a is not None and a.flags.writeable:
            a.flags.writeable = False


def _real(trial, name, F):
    p = trial.markers[name].view()  # column-major already (see Trial); a read-only view of it
    p.flags.writeable = False
    return _Marker(p, fr.identity(F), np.zeros(F, bool), name)


def _signature(c):
    """What a command does, apart from its numbers and where it stands in the text: a re-run
    of an edited script re-uses a step only if the command at its index does the same."""
    return (type(c),) + tuple(getattr(c, f.name) for f in fields(c) if f.name not in _PLACE
                              and not isinstance(getattr(c, f.name), Expr)
                              and not (isinstance(getattr(c, f.name), tuple)
                                       and any(isinstance(v, Expr) for v in getattr(c, f.name))))


#: Fields of a command that say where it stands, not what it does.
_PLACE = ("line", "column", "text", "pass_name")


def _run_vector(script, trial, plan, keep=True, previous=None):
    computed = []  # script indices of the commands this run computed (the others were re-used)
    F = trial.n_frames
    state = {}
    steps = []
    reports = []
    prev_steps = {s.index: s for s in previous.trace} if previous is not None else {}

    real = {}

    def get(name):
        m = state.get(name)
        if m is None:
            m = real.get(name)
            if m is None:
                m = real[name] = _real(trial, name, F)
        return m

    for i, c, nums, policy, tol in plan:
        ins = [get(n) for n in c.reads()]
        key = (_signature(c), nums, policy, tol, tuple(m.version for m in ins))
        old = prev_steps.get(i)
        if old is not None and old.key == key:
            p, R, s, new_s, version = old.position, old.orientation, old.singular, old.new_singular, old.version
            reports.extend(replace(r, line=c.line, text=c.text) for r in previous.reports
                           if r.line == old.command.line and r.marker == c.target)
        else:
            p, R, s, new_s, rep = _vector_command(script, trial, c, nums, policy, tol, ins)
            version = next(_versions)
            computed.append(i)
            if rep is not None:
                reports.append(rep)
        _frozen(p, R, s, new_s)
        state[c.target] = _Marker(p, R, s, version)
        if keep:
            steps.append(Step(i, c, p, R, s, new_s, key, version))
    return steps, state, reports, computed


def _vector_command(script, trial, c, nums, policy, tol, ins):
    F = trial.n_frames
    none = np.zeros(F, bool)  # no frame of this command's own is singular
    if isinstance(c, Position):
        m2, m3 = ins
        p, R = fr.position(m2.p, m2.R, m3.p, nums[0])
        s = m2.s | m3.s if nums[0] != 0.0 else m2.s
        return p, R, s, none, None
    if isinstance(c, Move):
        (m,) = ins
        return fr.move(m.p, m.R, nums), m.R, m.s, none, None
    if isinstance(c, Rotate):
        (m,) = ins
        return m.p, fr.rotate(m.R, c.axis, nums[0]), m.s, none, None
    if isinstance(c, Copy):
        (m,) = ins
        return m.p, m.R, m.s, none, None
    if isinstance(c, Chord):
        j, t, sm = ins
        p, bad = fr.chord(j.p, t.p, sm.p, nums[0])
        rep = None
        if bad.any():
            if policy == "error":
                raise singular_error(script, trial, c, bad)
            rep = SingularReport(c.line, c.text, c.target, np.flatnonzero(bad), "flag", 0, trial.first_frame)
        return p, j.R, j.s | t.s | sm.s | bad, bad, rep
    if isinstance(c, Orient):
        m1, m2, m3 = ins[:3]
        R = np.empty((F, 3, 3), order="F")
        e1, e2 = R[:, :, c.a1.index], R[:, :, c.a2.index]  # built in place, in R's columns
        e1, e2, sing = orient_basis(m1.p, m2.p, m3.p, tol=tol, hold=policy, out=(e1, e2))
        used_fb = None
        if sing.any():
            if policy == "error":
                raise singular_error(script, trial, c, sing)
            if policy == "fallback":
                fb = ins[3]
                idx = np.flatnonzero(sing)
                f1, f2, fs = orient_basis(m1.p[idx], m2.p[idx], fb.p[idx], tol=tol)
                ok = ~fs
                e1[idx[ok]] = f1[ok]
                e2[idx[ok]] = f2[ok]
                used_fb = np.zeros(F, bool)
                used_fb[idx[ok]] = True
        fr.complete_frame(R, c.a1, c.a2)
        s = m1.s | m2.s | m3.s | sing
        if used_fb is not None:
            s = s | (used_fb & ins[3].s)
        rep = None
        if sing.any():
            resolved = int((sing & np.isfinite(R).all(axis=(1, 2))).sum()) if policy in ("hold", "fallback") else 0
            rep = SingularReport(c.line, c.text, c.target, np.flatnonzero(sing), policy, resolved,
                                 trial.first_frame)
        return m1.p, R, s, sing, rep
    raise TypeError(f"unknown command {c!r}")  # pragma: no cover


# --- results ---------------------------------------------------------------------------------------
