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

The vector engine does no arithmetic of its own: :data:`BLOCKS` maps each
command type to its building block in :mod:`mocaptutor.frames`, and a
:class:`Plan` carries what one command needs (its numbers, policy and
tolerance). The engine's state, the markers made so far, lives here.
"""
from __future__ import annotations

import difflib
import itertools
import os
from dataclasses import dataclass, field, fields, replace

import numpy as np

from . import frames as fr
from .errors import ScriptError
from .frame_runner import run_frames
from .result import Result, SingularReport, Step
from .script.commands import Chord, Copy, Move, Orient, Position, Rotate, Script
from .script.expr import Expr
from .script.parser import as_script
from .limits import check_memory, run_estimate
from .parameters import prepare
from .singular import DEFAULT_TOL, check_tol, report
from .trial import Trial

__all__ = ["run", "Plan", "BLOCKS", "Result", "Step", "SingularReport"]


@dataclass(frozen=True)
class Plan:
    """One command, ready to run.

    Attributes
    ----------
    index : int
        The command's place in the script (0-based).
    command : Command
    nums : tuple of float
        Its number arguments, evaluated with the run's parameters.
    policy : str or None
        The singular policy (orient; a chord has ``flag`` or ``error``).
    tol : float or None
        The singular tolerance (orient).

    frames : bool array, shape (F,), or None
        The frames the command runs in (``if=`` / ``unless=`` decided frame by frame); None:
        every frame. In the other frames the target keeps the marker it had before the
        command (a captured marker of that name, or an earlier command's), else it is NaN.
    """

    index: int
    command: object
    nums: tuple
    policy: str | None = None
    tol: float | None = None
    frames: np.ndarray | None = field(default=None, compare=False)


#: command type -> its building block in :mod:`mocaptutor.frames`, called with the plan and the
#: markers the command reads (in ``command.reads()`` order); each gives (new marker, the frames the
#: block itself found singular, or None).
BLOCKS = {
    Position: lambda pl, m: (fr.position(m[0], m[1], pl.nums[0]), None),
    Move: lambda pl, m: (fr.move(m[0], pl.nums), None),
    Orient: lambda pl, m: fr.orient(m[0], m[1], pl.command.a1, m[2], pl.command.a2, policy=pl.policy,
                                    tol=pl.tol, fallback=m[3] if len(m) > 3 else None),
    Rotate: lambda pl, m: (fr.rotate(m[0], pl.command.axis, pl.nums[0]), None),
    Copy: lambda pl, m: (fr.copy(m[0]), None),
    Chord: lambda pl, m: fr.chord(m[0], m[1], m[2], pl.nums[0]),
}

_versions = itertools.count(1)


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


def _check_names(script: Script, cmds, trial: Trial, conditional=()):
    """Every marker read must be made above or be in the trial; targets must not be captured markers
    (except for a command that runs in some frames only: it fills the frames where the marker is missing)."""
    made = set()
    labels = list(trial.markers)
    for i, c in cmds:
        if c.creates() and c.target in trial.markers and i not in conditional:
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


def _script_tol(script, c, value):
    try:
        return check_tol(value, "tol=")
    except ValueError as exc:
        raise ScriptError(str(exc), c.line, c.column, script.source) from None


def _as_trial(trial):
    """A Trial, or a C3D file's path read as one (None stays None)."""
    if isinstance(trial, (str, os.PathLike)):
        from .io.c3d import read_c3d

        return read_c3d(trial)
    return trial


def run(script, trial: Trial, params: dict | None = None, engine: str = "vector", stop: int | None = None,
        passes=None, singular: str | None = None, tol: float | None = None, trace: bool = True,
        previous: "Result | None" = None, static: Trial | None = None, param_units: str = "rad") -> "Result":
    """Run a script over a trial.

    Parameters
    ----------
    script : Script or str
    trial : Trial or path
        Converted to the script's units first (when the script declares them). A path (str
        or os.PathLike) is read with :func:`mocaptutor.read_c3d` (a file only, never a
        shipped trial's name).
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
    static : Trial or path, optional
        A static trial (a path is read as ``trial`` is): the parameters the script's static step needs (the Plug-in Gait foot
        offsets...) are measured on it first (:func:`mocaptutor.parameters.prepare`).
    param_units : {"rad", "deg"}
        Unit of the angle parameters stored in the trials' PROCESSING groups.

    The result's ``setup`` says where each parameter value came from (``setup.table``) and
    holds the warnings about implausible values (``setup.warnings``).

    Returns
    -------
    Result
    """
    script = as_script(script)
    trial, static = _as_trial(trial), _as_trial(static)
    trial_in = trial
    if engine not in ("vector", "frame"):
        raise ValueError(f"engine must be 'vector' or 'frame', not {engine!r}")
    if singular is not None and singular not in ("flag", "hold", "error"):
        raise ValueError(f"singular must be flag, hold or error, not {singular!r}")
    setup = prepare(script, trial, params, static=static, param_units=param_units)
    values = setup.values
    if script.units is not None:
        trial = trial.to_units(script.units)
    cmds, masks, made, conditional = [], {}, set(trial.markers), set()
    for i, c in _select(script, stop, passes):
        mask = c.frame_mask(trial.markers, trial.n_frames)
        if mask is not None and not mask.any() and (
                not c.applies(trial.markers) or any(m not in made for m in c.reads())):
            continue  # runs in no frame, on markers the trial does not have: as if not written
        if mask is not None:
            conditional.add(i)
            if not mask.all():
                masks[i] = mask  # some frames only: a marker that is there but missing in some frames
        cmds.append((i, c))
        made.add(c.target)
    _check_names(script, cmds, trial, conditional=conditional)
    # a trace keeps every command's marker; without one, only each target's last marker is kept
    kept = len(cmds) if (trace or previous is not None or engine == "frame") else len({c.target for _, c in cmds})
    check_memory(run_estimate(kept, len(trial.markers), trial.n_frames),
                 f"running {script.source} ({len(cmds)} commands) over {trial.n_frames} frames",
                 "run fewer frames at a time (Trial.frames) or with trace=False")
    default_policy = singular or script.singular
    default_tol = check_tol(tol, "tol") if tol is not None else (script.tol if script.tol is not None else DEFAULT_TOL)
    plan = []
    for i, c in cmds:
        nums = tuple(script.value(e, values, c) for e in c.exprs())
        if isinstance(c, Orient):
            plan.append(Plan(i, c, nums, c.policy or default_policy,
                             _script_tol(script, c, nums[0]) if c.tol is not None else default_tol,
                             frames=masks.get(i)))
        elif isinstance(c, Chord):  # undefined frames are flagged, or stop the run under "error"
            plan.append(Plan(i, c, nums, "error" if default_policy == "error" else "flag", frames=masks.get(i)))
        else:
            plan.append(Plan(i, c, nums, frames=masks.get(i)))
    reuse = None
    if engine == "vector":
        reuse = previous if (previous is not None and previous.trace is not None
                             and previous.input_trial is trial_in
                             and (previous.script is script or previous.script.units == script.units)) else None
        steps, markers, reports, computed = _run_vector(script, trial, plan, keep=trace or reuse is not None,
                                                        previous=reuse)
    else:
        steps, markers, reports = run_frames(script, trial, plan)
        computed = [pl.index for pl in plan]
    # the angles cached by an earlier run are handed on only within one script: another text may
    # name other sequences or parents for the same joints
    result = Result(script, trial, values, steps if trace else None, markers, reports, engine,
                    input_trial=trial_in, previous=reuse if reuse is not None and reuse.script is script else None)
    result.recomputed = computed
    result.setup = setup
    return result


# --- the vectorised engine --------------------------------------------------------------------


def _frozen(marker, new_singular):
    """Make outputs read-only: results share arrays (and captured markers), so none may be changed."""
    for a in (*marker, new_singular):
        if a.flags.writeable:
            a.flags.writeable = False


def _merge(before, part, new_part, idx, F):
    """A full-length marker: ``part`` in frames ``idx``, ``before`` (or NaN) in the others."""
    if before is None:
        p, R, s = np.full((F, 3), np.nan, order="F"), np.full((F, 3, 3), np.nan, order="F"), np.zeros(F, bool)
    else:
        p, R, s = (np.array(a, order="K") for a in before)
    p[idx], R[idx], s[idx] = part.position, part.orientation, part.singular
    new = np.zeros(F, bool)
    if new_part is not None:
        new[idx] = new_part
    return fr.Marker(p, R, s), new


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
    """Run every planned command over all frames; returns (steps, markers, reports, computed)."""
    computed = []  # script indices of the commands this run computed (the others were re-used)
    markers = {}  # the run's state: name -> Marker, as the commands so far left it
    versions = {}  # name -> what identifies that marker's arrays (a captured marker: its name)
    steps, reports = [], []
    prev_steps = {s.index: s for s in previous.trace} if previous is not None else {}
    none = np.zeros(trial.n_frames, bool)  # no frame of a command's own is singular
    none.flags.writeable = False

    def get(name):
        if name not in markers:
            markers[name] = fr.Marker.captured(trial.markers[name])  # column-major already (see Trial)
            versions[name] = name
        return markers[name]

    captured = set(trial.markers)
    written = set()
    for pl in plan:
        c = pl.command
        ins = [get(n) for n in c.reads()]
        key = (_signature(c), pl.nums, pl.policy, pl.tol, tuple(versions[n] for n in c.reads()))
        if pl.frames is not None:  # the frames it leaves alone keep what the target was before
            key += (versions.get(c.target, c.target if c.target in captured else None),)
        old = prev_steps.get(pl.index)
        if old is not None and old.key == key:
            m, new, version = old.marker, old.new_singular, old.version
            reports.extend(replace(r, line=c.line, text=c.text) for r in previous.reports
                           if r.line == old.command.line and r.marker == c.target)
        elif pl.frames is None:
            m, new = BLOCKS[type(c)](pl, ins)
            new = none if new is None else new
        else:  # some frames only: the block runs on those, the target keeps its marker elsewhere
            idx = np.flatnonzero(pl.frames)
            part, new_part = BLOCKS[type(c)](pl, [x.take(idx) for x in ins])
            before = markers.get(c.target)
            if before is None and c.target in captured:
                before = get(c.target)
            m, new = _merge(before, part, new_part, idx, trial.n_frames)
        if old is None or old.key != key:
            rep = report(script, trial, c, pl.policy, new, m.orientation)
            if rep is not None:
                reports.append(rep)
            version = next(_versions)
            computed.append(pl.index)
        _frozen(m, new)
        markers[c.target], versions[c.target] = m, version
        written.add(c.target)
        if keep:
            steps.append(Step(pl.index, c, m, new, key, version))
    return steps, {n: m for n, m in markers.items() if n in written or n not in captured}, reports, computed
