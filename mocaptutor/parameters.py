"""Where a run's parameter values come from, a static trial's part in them, and whether they look right.

A script's ``param`` line gives a default; a trial's subject values (the C3D PROCESSING group)
replace it; values measured on a *static trial* (``run(..., static=)``, ``mocaptutor run
--static``) replace those; and ``params=`` / ``--param`` replace everything. Section 13.5.6
of the chapter says that such parameters are measured, not read off the body; this module
keeps the measurement's provenance visible, because a value that silently came from the
wrong place (a default marker diameter, a degree stored where a radian is expected, the
stale copy of a static offset) gives a plausible-looking but wrong skeleton.

:func:`prepare` returns the values, a table of ``(name, value, source)`` and the warnings;
each warning names the parameter, its value and the fix.
"""
from __future__ import annotations

import ast
import math
import re
from dataclasses import dataclass, field, replace

from .errors import DataError, ScriptError

DEFAULT, PROCESSING, STATIC, GIVEN = "script default", "C3D PROCESSING", "static trial", "--param"

#: Functions whose argument is an angle in radians (``degrees(x)``: x is in radians).
_RADIAN_FUNCTIONS = ("degrees", "sin", "cos", "tan")



@dataclass
class ParamValue:
    """One row of the parameter table."""

    name: str
    value: float
    source: str
    note: str = ""

    def __str__(self) -> str:
        note = f"  ({self.note})" if self.note else ""
        return f"{self.name:<24} {self.value:>12.6g}  {self.source}{note}"


@dataclass
class Setup:
    """What :func:`prepare` found: values for the run, where each came from, and what looks wrong.

    Attributes
    ----------
    values : dict of str to float
        Every parameter's value.
    table : list of ParamValue
        In the script's order.
    notes : list of str
        What was done on the user's behalf (a value taken from the motion trial, a setting chosen).
    warnings : list of str
        Values that are probably wrong, each with its fix.
    """

    values: dict
    table: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    warnings: list = field(default_factory=list)

    def table_text(self) -> str:
        """The table as text, one parameter a line."""
        head = f"{'parameter':<24} {'value':>12}  source"
        return "\n".join([head] + [str(r) for r in self.table])


def _key(name: str) -> str:
    return re.sub(r"[^0-9a-z]", "", name.casefold())


def subject_values(script, subject) -> tuple:
    """The subject values that name script parameters, also under other spellings.

    Vicon programs spell some PROCESSING parameters differently (``Marker Diameter``,
    ``MARKER_DIAMETER``); a name that matches a script parameter once spaces, underscores and
    case are ignored is read as that parameter.

    Returns
    -------
    values : dict of str to float
        Script parameter -> value.
    spelled : dict of str to str
        Script parameter -> the spelling found in the file, for the names matched that way.
    """
    subject = subject or {}
    values, spelled = {}, {}
    by_key = {_key(n): n for n in script.param_defs}
    for name, v in subject.items():
        if name in script.param_defs:
            values[name] = float(v)
    for name, v in subject.items():
        p = by_key.get(_key(name))
        if p is not None and p not in values:
            values[p] = float(v)
            spelled[p] = name
    return values, spelled


def radian_params(script) -> set:
    """Parameters the script uses as angles in radians (the argument of degrees, sin, cos or tan)."""
    key = (len(script.commands), len(script.param_defs), len(script.angle_outputs))
    cached = script.__dict__.get("_radian_params")
    if cached is not None and cached[0] == key:
        return cached[1]
    found = _radian_params(script)
    script.__dict__["_radian_params"] = (key, found)
    return found


def _radian_params(script) -> set:
    exprs = [e for c in script.commands for e in c.exprs()]
    exprs += [p.expr for p in script.param_defs.values()]
    exprs += [e for a in script.angle_outputs for e in a.offset]
    out = set()
    for e in exprs:
        for node in ast.walk(e.tree):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                    and node.func.id in _RADIAN_FUNCTIONS and len(node.args) == 1
                    and isinstance(node.args[0], ast.Name)):
                out.add(node.args[0].id)
    return out & set(script.param_defs)


def _trial_name(trial) -> str:
    return trial.source or "the trial"


def prepare(script, trial, params=None, static=None, param_units: str = "rad") -> Setup:
    """Every parameter's value for a run of ``script`` on ``trial``, with its source and warnings.

    Parameters
    ----------
    script : Script
    trial : Trial
        The trial to run (a motion trial when ``static`` is given).
    params : dict, optional
        Values given by the caller (``--param``); they win over everything.
    static : Trial, optional
        A static (standing) trial: what the script's static step needs (see
        :func:`mocaptutor.measure.static_step`) is measured on it and used for ``trial``.
        Where the static trial's subject values are missing or zero, ``trial``'s are used
        for the measurement (with a note).
    param_units : {"rad", "deg"}
        The unit of the angle parameters (those the script uses as radians) stored in the
        trials' PROCESSING groups. ``"deg"`` converts them to radians (Vicon Workstation
        stores the static foot offsets in degrees).

    Returns
    -------
    Setup
    """
    from .measure import static_step

    if param_units not in ("rad", "deg"):
        raise ValueError(f"param_units must be 'rad' or 'deg', not {param_units!r}")
    given = dict(params or {})
    if given:
        script.resolve_params(given, {})  # unknown names are refused here, with a suggestion
    setup = Setup(values={})
    radians = radian_params(script)
    subj, spelled = subject_values(script, trial.subject)
    sources = {k: PROCESSING for k in subj}
    notes = {k: f"read as {spelled[k]!r}" for k in spelled}
    for k, name in spelled.items():
        setup.warnings.append(f"{k} = {subj[k]:g} is read from PROCESSING:{name!r} in {_trial_name(trial)}, "
                              f"Vicon's other spelling of {k}")
    if param_units == "deg":
        for k in radians & set(subj):
            subj[k] = math.radians(subj[k])
            notes[k] = (notes.get(k, "") + "; " if k in notes else "") + "stored in degrees (--param-units deg)"

    if static is not None:
        step = static_step(script)
        if step is None:
            raise DataError(f"{script.source}: the script has no static step mocaptutor knows how to measure "
                            "(the Plug-in Gait foot offsets, or the chapter's method on Plug-in Gait markers)")
        static_in = _filled_static(script, static, trial, setup)
        for k, v in _from_static(script, static, trial, subj, setup).items():
            subj[k] = v
            sources[k] = STATIC
            notes[k] = f"PROCESSING of {_trial_name(static)}"
        sparams = {k: v for k, v in given.items() if k not in step.outputs}
        try:
            measured = step.measure(script, static_in, trial, sparams, setup, param_units)
        except (ScriptError, DataError) as e:
            _name_the_static(e, static)
            raise
        for k, v in measured.items():
            if k not in given:
                subj[k] = v
                sources[k] = STATIC
                notes.pop(k, None)
                notes[k] = f"measured on {_trial_name(static)}"
        for k, v in step.chosen.items():
            if k not in given:
                given[k] = v
                sources[k] = STATIC
                notes[k] = step.why[k]

    values = script.resolve_params(given, subj)
    for k in given:
        sources.setdefault(k, GIVEN)
        if sources[k] != STATIC:
            sources[k] = GIVEN
    for name in script.param_defs:
        src = sources.get(name, DEFAULT)
        setup.table.append(ParamValue(name, values[name], src, notes.get(name, "")))
    setup.values = values
    _plausible(script, trial, static, setup, radians, subj, sources)
    return setup


def _name_the_static(e, static) -> None:
    """Make an error raised while measuring the static trial say that it is about the static trial."""
    name = _trial_name(static)
    if isinstance(e, ScriptError):
        msg = e.message
        if msg.startswith("the trial "):
            msg = f"the static trial {name} " + msg[len("the trial "):]
        elif name not in msg:
            msg = f"{msg} (measuring the static trial {name})"
        e.message = msg
    else:
        msg = str(e)
        if name in msg:
            return
        msg = msg.replace("the static trial ", f"the static trial {name} ", 1) if "the static trial " in msg \
            else f"{name}: {msg} (measuring the static trial)"
    e.args = (str(e) if isinstance(e, ScriptError) else msg,)


def _filled_static(script, static, motion, setup):
    """The static trial with its missing or zero subject values taken from the motion trial."""
    s_subj, _ = subject_values(script, static.subject)
    m_subj, _ = subject_values(script, motion.subject)
    from .measure import FOOT_OFFSETS

    filled = {}
    for k, v in m_subj.items():
        if k in FOOT_OFFSETS:
            continue  # those are what the static trial measures
        if (k not in s_subj or s_subj[k] == 0.0) and v != 0.0:
            filled[k] = v
    if not filled:
        return static
    setup.notes.append(
        f"{_trial_name(static)} has no (or zero) {', '.join(sorted(filled))}: the values of "
        f"{_trial_name(motion)} are used to measure it")
    subject = dict(static.subject)
    subject.update(filled)
    return replace(static, subject=subject)


def _from_static(script, static, motion, motion_subj, setup) -> dict:
    """The static trial's subject values that the motion trial lacks (or stores as zero).

    A subject's measurements (leg lengths, widths, marker diameter) are the same for the static
    and the motion trial; a motion file exported without them takes the static trial's, with a
    note. The foot offsets are left out: they are what the static trial measures.
    """
    from .measure import FOOT_OFFSETS

    s_subj, _ = subject_values(script, static.subject)
    taken = {k: v for k, v in s_subj.items()
             if k not in FOOT_OFFSETS and v != 0.0 and motion_subj.get(k, 0.0) == 0.0}
    if taken:
        setup.notes.append(
            f"{_trial_name(motion)} has no (or zero) {', '.join(sorted(taken))}: the values stored in "
            f"{_trial_name(static)} are used")
    return taken


def _stores_no(trial, static, what) -> str:
    """``"A stores no WHAT"``, or ``"neither A nor B stores a WHAT"`` with a static trial."""
    if static is None or _trial_name(static) == _trial_name(trial):
        return f"{_trial_name(trial)} stores no {what}"
    return f"neither {_trial_name(trial)} nor {_trial_name(static)} stores a {what}"


def _plausible(script, trial, static, setup, radians, subj, sources):
    vals = setup.values
    where = {PROCESSING: f"PROCESSING of {_trial_name(trial)}", STATIC: "the static trial",
             GIVEN: "--param", DEFAULT: f"the default in {script.source}"}
    for k in sorted(radians):
        v = vals[k]
        if abs(v) > math.pi:
            if sources.get(k) == PROCESSING:
                fix = ("the file probably stores degrees (Vicon Workstation does): rerun with "
                       "--param-units deg (API: param_units='deg')")
            else:
                fix = f"give it in radians, e.g. --param {k}={math.radians(v):.6g} for {v:g} degrees"
            setup.warnings.append(f"{k} = {v:g} (from {where[sources.get(k, DEFAULT)]}) is beyond ±π, but "
                                  f"{script.source} uses it as an angle in radians; {fix}")
    if "MarkerDiameter" in vals and sources.get("MarkerDiameter", DEFAULT) == DEFAULT:
        setup.warnings.append(
            f"MarkerDiameter = {vals['MarkerDiameter']:g} is the default of {script.source}: "
            f"{_stores_no(trial, static, 'marker diameter')} (PROCESSING:MarkerDiameter); if the markers were not "
            f"{vals['MarkerDiameter']:g} mm, give --param MarkerDiameter=D (every joint centre moves by "
            "half the difference)")
    from .measure import FOOT_OFFSETS

    if set(FOOT_OFFSETS) <= set(script.param_defs):  # a Plug-in Gait script: Vicon stores its subject values
        stored = set(subject_values(script, trial.subject)[0])
        if static is not None:
            stored |= set(subject_values(script, static.subject)[0])
        if not stored - set(FOOT_OFFSETS):
            names = [k for k in script.param_defs if k not in FOOT_OFFSETS and sources.get(k, DEFAULT) == DEFAULT
                     and script.param_defs[k].expr.is_constant and script.params.get(k)]
            setup.warnings.append(
                f"{_stores_no(trial, static, 'subject measurement')} in PROCESSING: "
                f"{', '.join(f'{k}={vals[k]:g}' for k in names[:4])}{', ...' if len(names) > 4 else ''} are "
                f"the defaults of {script.source}, not this subject's; give the subject's values with "
                "--param NAME=VALUE (or a static trial that stores them with --static)")
    for k, v in subj.items():
        if v != 0.0 or sources.get(k) != PROCESSING or k in radians:
            continue
        p = script.param_defs[k]
        default = p.expr.evaluate(script.params) if p.expr.is_constant else None
        if default and not _used_with_ifzero(script, k):
            setup.warnings.append(
                f"{k} = 0 in the PROCESSING of {_trial_name(trial)} (the default is {default:g}): a "
                f"measurement of 0 is probably missing; give --param {k}=VALUE"
                + (", or measure a static trial with --static" if static is None else ""))


def _used_with_ifzero(script, name) -> bool:
    for p in script.param_defs.values():
        for node in ast.walk(p.expr.tree):
            if (isinstance(node, ast.Call) and getattr(node.func, "id", "") == "ifzero" and node.args
                    and isinstance(node.args[0], ast.Name) and node.args[0].id == name):
                return True
    return False
