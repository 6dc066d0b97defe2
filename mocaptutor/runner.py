"""Running a script over a trial (sections 13.5.2 and 13.5.4).

Two engines give the same numbers:

``engine="vector"`` (default)
    each command runs once over all frames with numpy: the fast path.
``engine="frame"``
    the chapter's "frame at a time": every frame goes through the whole
    script before the next one, with plain 3-vectors and 3x3 matrices. It is
    written to be read, and the tests check that both engines agree.

A run may stop after the first ``stop`` commands or run only some passes, and
it keeps a *trace* (the marker each command wrote), so a notebook can show the
state after any line. With ``previous=`` a run reuses every command of an
earlier run whose inputs and numbers did not change: moving one parameter
slider re-runs only the commands downstream of it.
"""
from __future__ import annotations

import difflib
import itertools
from dataclasses import dataclass

import numpy as np

from . import frames as fr
from .angles import joint_angles, unwrap_degrees
from .errors import ScriptError, SingularError
from .script.commands import Chord, Copy, Move, Orient, Position, Rotate, Script
from .script.expr import ExprError
from .script.parser import parse_script
from .singular import DEFAULT_TOL, describe_frames, orient_basis
from .trial import Trial

__all__ = ["run", "Result", "Step", "SingularReport"]


@dataclass
class Step:
    """What one command did: the marker it wrote, after the command.

    Attributes
    ----------
    index : int
        Position of the command in the script (0-based).
    command : Command
    position : array, shape (F, 3)
    orientation : array, shape (F, 3, 3)
    singular : bool array, shape (F,)
        Singular here or in anything it was built from.
    new_singular : bool array, shape (F,)
        Frames this command itself found singular (orient and chord only).
    key : tuple
        The numbers the command used and the versions of its inputs (for re-use).
    version : int
        A number that identifies this output; a re-used step keeps it.
    """

    index: int
    command: object
    position: np.ndarray
    orientation: np.ndarray
    singular: np.ndarray
    new_singular: np.ndarray
    key: tuple = ()
    version: int = 0

    @property
    def name(self) -> str:
        return self.command.target


@dataclass
class SingularReport:
    """Frames in which one command was singular.

    Attributes
    ----------
    line : int
        Script line of the command.
    text : str
        The command as written.
    marker : str
    frames : array of int
        0-based frame indices.
    policy : str
    resolved : int
        How many of those frames the policy filled in (hold, fallback).
    first_frame : int
        Number of the trial's first frame, to print frame numbers as the file does.
    """

    line: int
    text: str
    marker: str
    frames: np.ndarray
    policy: str
    resolved: int = 0
    first_frame: int = 0

    def __str__(self) -> str:
        n = len(self.frames)
        what = f", {self.resolved} filled by {self.policy}" if self.policy in ("hold", "fallback") else ""
        return (f"line {self.line}: {self.text!r} is singular in {n} frame{'s' if n != 1 else ''} "
                f"({describe_frames(self.frames, self.first_frame)}){what}")


_versions = itertools.count(1)


class _Marker:
    """A marker in the runner's state: position, orientation, singular flags, and who wrote it."""

    __slots__ = ("p", "R", "s", "version")

    def __init__(self, p, R, s, version):
        self.p, self.R, self.s, self.version = p, R, s, version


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


def _value(expr, values, cmd, script):
    try:
        return expr.evaluate(values)
    except ExprError as e:
        raise ScriptError(e.message, cmd.line, cmd.column, script.source) from None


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
        An earlier run of the same script on the same trial: unchanged commands are reused.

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
    if engine == "vector":
        reuse = previous if (previous is not None and previous.trace is not None
                             and previous.script is script and previous._trial_in is trial_in) else None
        steps, state, reports = _run_vector(script, trial, plan, keep=trace or reuse is not None, previous=reuse)
    else:
        steps, state, reports = _run_frames(script, trial, plan)
    return Result(script, trial, values, steps if trace else None, state, reports, engine, trial_in=trial_in)


# --- the vectorised engine --------------------------------------------------------------------


def _real(trial, name, F):
    p = trial.markers[name]  # column-major already (see Trial)
    return _Marker(p, fr.identity(F), np.zeros(F, bool), name)


def _run_vector(script, trial, plan, keep=True, previous=None):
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
        key = (nums, policy, tol, tuple(m.version for m in ins))
        old = prev_steps.get(i)
        if old is not None and old.key == key:
            p, R, s, new_s, version = old.position, old.orientation, old.singular, old.new_singular, old.version
            reports.extend(r for r in previous.reports if r.line == c.line and r.marker == c.target)
        else:
            p, R, s, new_s, rep = _vector_command(script, trial, c, nums, policy, tol, ins)
            version = next(_versions)
            if rep is not None:
                reports.append(rep)
        state[c.target] = _Marker(p, R, s, version)
        if keep:
            steps.append(Step(i, c, p, R, s, new_s, key, version))
    return steps, state, reports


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
                raise _singular_error(script, trial, c, bad)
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
                raise _singular_error(script, trial, c, sing)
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


def _singular_error(script, trial, c, mask):
    idx = np.flatnonzero(mask)
    first = int(idx[0])
    return SingularError(
        f"{c.kind} is singular in {len(idx)} frame{'s' if len(idx) != 1 else ''}, first at frame "
        f"{first + trial.first_frame} (the points are on one line or coincide); choose policy=hold or "
        "a fallback marker, or check the markers there",
        c.line, c.column, script.source, frame=first + trial.first_frame)


# --- the frame-at-a-time engine ----------------------------------------------------------------
# The same operations, written for one frame: p is a 3-vector, R a 3x3 matrix whose columns are
# the marker's axes. It is slow on purpose: it is the readable reference for the vector engine.


def _unit(v):
    n = np.sqrt(v @ v)
    return v / n, n


def _frame_orient(p1, p2, p3, tol):
    """One frame of orient's Gram-Schmidt: (e2 or None, singular?, e1 or None)."""
    u = p2 - p1
    w = p3 - p1
    nu = np.sqrt(u @ u)
    nw = np.sqrt(w @ w)
    scale = max(nu, nw)
    if not (np.isfinite(nu) and np.isfinite(nw)):
        return None, False, None  # a missing marker: NaN, not singular
    if nu <= 1e-12 * scale:
        return None, True, None  # the aim point is on top of the origin
    e1 = u / nu
    v = w - (w @ e1) * e1
    nv = np.sqrt(v @ v)
    if nw <= 1e-12 * scale or nv < tol * nw:
        return None, True, e1  # on one line (or the third point on top of the origin)
    return v / nv, False, e1


def _frame_axes(e1, a1, e2, a2):
    """Columns a1 = e1, a2 = e2 and the third by the right-hand rule."""
    R = np.zeros((3, 3))
    R[:, a1.index] = a1.sign * e1
    R[:, a2.index] = a2.sign * e2
    k = 3 - a1.index - a2.index
    if (a2.index - a1.index) % 3 == 1:
        R[:, k] = np.cross(R[:, a1.index], R[:, a2.index])
    else:
        R[:, k] = np.cross(R[:, a2.index], R[:, a1.index])
    return R


def _run_frames(script, trial, plan):
    F = trial.n_frames
    nan3 = np.full(3, np.nan)
    nan33 = np.full((3, 3), np.nan)
    outs = {i: (np.empty((F, 3)), np.empty((F, 3, 3)), np.zeros(F, bool), np.zeros(F, bool)) for i, *_ in plan}
    last_good = {}  # orient command index -> (e1, e2) of its last good frame (for hold)
    for f in range(F):
        pos = {n: trial.markers[n][f] for n in trial.markers}
        rot = {}
        flag = {}
        for i, c, nums, policy, tol in plan:
            def P(n):
                return pos[n]

            def Rm(n):
                return rot.get(n, np.eye(3))

            def S(n):
                return flag.get(n, False)

            new_s = False
            if isinstance(c, Position):
                t = nums[0]
                p = P(c.m2) + t * (P(c.m3) - P(c.m2)) if t != 0.0 else P(c.m2).copy()
                R = Rm(c.m2)
                s = S(c.m2) or (S(c.m3) and t != 0.0)
            elif isinstance(c, Move):
                p = P(c.target) + Rm(c.target) @ np.array(nums)
                R = Rm(c.target)
                s = S(c.target)
            elif isinstance(c, Rotate):
                p = P(c.target)
                R = Rm(c.target) @ fr.matrix_from_axis_angle(c.axis.index, c.axis.sign * nums[0])
                s = S(c.target)
            elif isinstance(c, Copy):
                p, R, s = P(c.source), Rm(c.source), S(c.source)
            elif isinstance(c, Chord):
                J, T, Sx = P(c.j), P(c.t), P(c.s)
                X = T - J
                E = np.cross(X, np.cross(X, Sx - J))
                ratio = nums[0] ** 2 / (X @ X)
                nE = np.sqrt(E @ E)
                if ratio > 1.0 or nE <= 1e-12 * (X @ X):  # hip closer than delta, or on one line
                    if policy == "error":
                        raise _singular_error(script, trial, c, np.arange(F) == f)
                    p, new_s = nan3, True
                else:
                    p = J + ratio * X + nums[0] * np.sqrt(1.0 - ratio) * E / nE
                R = Rm(c.j)
                s = S(c.j) or S(c.t) or S(c.s) or new_s
            elif isinstance(c, Orient):
                p1, p2, p3 = P(c.target), P(c.m2), P(c.m3)
                e2, sing, e1 = _frame_orient(p1, p2, p3, tol)
                s = S(c.target) or S(c.m2) or S(c.m3) or sing
                new_s = sing
                if sing:
                    if policy == "error":
                        raise _singular_error(script, trial, c, np.arange(F) == f)
                    if policy == "hold" and i in last_good:
                        g1, g2 = last_good[i]
                        if e1 is None:  # the aim point coincides: keep the whole last good frame
                            e1, e2 = g1, g2
                        else:
                            v = g2 - (g2 @ e1) * e1
                            nv = np.sqrt(v @ v)
                            e2 = v / nv if nv >= tol else None
                    elif policy == "fallback":
                        fe2, fsing, fe1 = _frame_orient(p1, p2, P(c.fallback), tol)
                        if not fsing and fe2 is not None:
                            e1, e2 = fe1, fe2
                            s = s or S(c.fallback)
                elif e2 is not None:
                    last_good[i] = (e1, e2)
                R = _frame_axes(e1, c.a1, e2, c.a2) if (e2 is not None and e1 is not None) else nan33
                p = p1
            pos[c.target], rot[c.target], flag[c.target] = p, R, s
            op, oR, os_, on = outs[i]
            op[f], oR[f], os_[f], on[f] = p, R, s, new_s
    steps, state, reports = [], {}, []
    for i, c, nums, policy, tol in plan:
        p, R, s, new_s = outs[i]
        steps.append(Step(i, c, p, R, s, new_s, ()))
        state[c.target] = _Marker(p, R, s, i)
        if new_s.any():
            resolved = int((new_s & np.isfinite(R).all(axis=(1, 2))).sum()) if policy in ("hold", "fallback") else 0
            if isinstance(c, Chord):
                resolved = 0
                policy = "flag"
            reports.append(SingularReport(c.line, c.text, c.target, np.flatnonzero(new_s), policy, resolved,
                                          trial.first_frame))
    return steps, state, reports


# --- results ---------------------------------------------------------------------------------------


class Result:
    """What a run produced: every virtual marker's frames, singular flags and the joint angles.

    Attributes
    ----------
    script : Script
    trial : Trial
        The input, in the script's units.
    params : dict
        The parameter values used.
    trace : list of Step or None
    reports : list of SingularReport
    engine : str
    """

    def __init__(self, script, trial, params, trace, state, reports, engine, trial_in=None):
        self.script = script
        self.trial = trial
        self._trial_in = trial_in
        self.params = params
        self.trace = trace
        self._state = state
        self.reports = reports
        self.engine = engine
        self._angles = {}

    # --- the markers -------------------------------------------------------------------------
    @property
    def units(self) -> str:
        return self.trial.units

    @property
    def n_frames(self) -> int:
        return self.trial.n_frames

    @property
    def time(self) -> np.ndarray:
        return self.trial.time

    @property
    def names(self) -> list:
        """Virtual markers made by the run, in order of creation."""
        return list(self._state)

    @property
    def joints(self) -> list:
        """The script's skeleton (joint lines) restricted to markers the run made."""
        return [j for j in self.script.joints if j.name in self._state]

    def _marker(self, name, after=None):
        if after is None:
            m = self._state.get(name)
            if m is not None:
                return m.p, m.R, m.s
        else:
            st = self.state(after)
            if name in st:
                return st[name]
        if name in self.trial.markers:
            F = self.n_frames
            return self.trial.markers[name], fr.identity(F), np.zeros(F, bool)
        close = difflib.get_close_matches(name, self.names + self.trial.labels, n=3)
        hint = f"; did you mean {' or '.join(close)}?" if close else ""
        raise KeyError(f"no marker {name!r} in this result{hint}")

    def position(self, name: str, after=None) -> np.ndarray:
        """Positions of a marker, shape (F, 3). ``after``: a command count or pass name (see :meth:`state`)."""
        return self._marker(name, after)[0]

    def orientation(self, name: str, after=None) -> np.ndarray:
        """Orientations, shape (F, 3, 3), columns = the x, y, z axes in lab coordinates."""
        return self._marker(name, after)[1]

    def singular(self, name: str, after=None) -> np.ndarray:
        """Frames where the marker, or anything it was built from, was singular, shape (F,) bool."""
        return self._marker(name, after)[2]

    def state(self, after) -> dict:
        """Every virtual marker as it was after some of the run.

        Parameters
        ----------
        after : int or str
            A number k: after the first k commands of the script (0-based
            indices below k). A pass name: at the end of that pass.

        Returns
        -------
        dict of name to (position, orientation, singular)
        """
        if self.trace is None:
            raise ValueError("this result kept no trace; run with trace=True")
        if isinstance(after, str):
            if after not in self.script.passes:
                raise KeyError(f"no pass {after!r}; passes: {', '.join(self.script.passes)}")
            last = max((i for i, c in enumerate(self.script.commands) if c.pass_name == after), default=-1)
            k = last + 1
        else:
            k = int(after)
        out = {}
        for s in self.trace:
            if s.index < k:
                out[s.name] = (s.position, s.orientation, s.singular)
        return out

    def step(self, k: int) -> Step:
        """The trace step of the command at script index k."""
        for s in self.trace or ():
            if s.index == k:
                return s
        raise KeyError(f"command {k} was not run")

    # --- phase 2: angles ---------------------------------------------------------------------
    def angles(self, name: str, sequence: str | None = None, relative: bool = True) -> np.ndarray:
        """Angles in degrees, shape (F, 3).

        Parameters
        ----------
        name : str
            A joint (relative to its parent in the joint's sequence; a root or a
            marker with no joint line against the lab) or a named ``angles`` output.
        sequence : str, optional
            Another Euler sequence than the joint's.
        relative : bool
            False: against the lab (the non-hierarchical representation).
        """
        return self._angle(name, sequence, relative)[0]

    def gimbal(self, name: str, sequence: str | None = None, relative: bool = True) -> np.ndarray:
        """Frames near gimbal lock in :meth:`angles`, shape (F,) bool."""
        return self._angle(name, sequence, relative)[1]

    def angle_singular(self, name: str) -> np.ndarray:
        """Frames where an angle is built from singular frames (either marker), shape (F,) bool."""
        out = self._angle_output(name)
        if out is not None:
            s = self.singular(out.distal)
            return s | self.singular(out.proximal) if out.proximal else s
        j = self.script.joint(name)
        s = self.singular(name)
        if j is not None and j.parent is not None:
            s = s | self.singular(j.parent)
        return s

    def _angle_output(self, name):
        for a in self.script.angle_outputs:
            if a.name == name:
                return a
        return None

    def _angle(self, name, sequence, relative):
        key = (name, sequence, relative)
        if key in self._angles:
            return self._angles[key]
        out = self._angle_output(name)
        if out is not None:
            Rd = self.orientation(out.distal)
            Rp = self.orientation(out.proximal) if (out.proximal and relative) else None
            raw, gimbal = joint_angles(Rd, sequence or out.sequence, Rp, continuous=False)
            offs = [_value(e, self.params, out, self.script) for e in out.offset] if out.offset else [0, 0, 0]
            ang = np.stack([out.sign[n] * raw[:, out.order[n]] + offs[n] for n in range(3)], axis=1)
            ang = unwrap_degrees(ang)
        else:
            j = self.script.joint(name)
            seq = sequence or (j.sequence if j is not None else "ZXY")
            parent = j.parent if (j is not None and relative) else None
            Rp = self.orientation(parent) if parent else None
            ang, gimbal = joint_angles(self.orientation(name), seq, Rp)
        self._angles[key] = (ang, gimbal)
        return ang, gimbal

    @property
    def angle_names(self) -> list:
        """Every joint with a parent and every named angle output."""
        out = [j.name for j in self.joints if j.parent is not None]
        out += [a.name for a in self.script.angle_outputs
                if a.distal in self._state and (a.proximal is None or a.proximal in self._state)]
        return out

    def bone_lengths(self) -> dict:
        """Distance from each joint to its parent in every frame: dict name -> (F,)."""
        out = {}
        for j in self.joints:
            if j.parent is not None and j.parent in self._state:
                d = self.position(j.name) - self.position(j.parent)
                out[j.name] = np.sqrt(np.einsum("fi,fi->f", d, d))
        return out

    def __repr__(self) -> str:
        ns = sum(len(r.frames) for r in self.reports)
        return (f"Result({len(self._state)} virtual markers, {self.n_frames} frames, engine={self.engine!r}, "
                f"{len(self.reports)} singular reports covering {ns} frames)")
