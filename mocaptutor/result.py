"""What a run produces (sections 13.5.2-13.5.5): every virtual marker's frames, the
singular reports, the trace for stepping through a script, and the joint angles.

The markers are :class:`mocaptutor.frames.Marker` objects, made by the runner
(:mod:`mocaptutor.runner`); the angles are computed here, on demand, by
:mod:`mocaptutor.angles`.
"""
from __future__ import annotations

import difflib
from dataclasses import dataclass

import numpy as np

from .angles import joint_angles, unwrap_degrees
from .frames import Marker
from .singular import SingularReport

__all__ = ["Result", "Step", "SingularReport"]


@dataclass
class Step:
    """What one command did: the marker it wrote, after the command.

    Attributes
    ----------
    index : int
        Position of the command in the script (0-based).
    command : Command
    marker : Marker
        The target marker as the command left it.
    new_singular : bool array, shape (F,)
        Frames this command itself found singular (orient and chord only).
    key : tuple
        The numbers the command used and the versions of its inputs (for re-use).
    version : int
        A number that identifies this output; a re-used step keeps it.
    """

    index: int
    command: object
    marker: Marker
    new_singular: np.ndarray
    key: tuple = ()
    version: int = 0

    @property
    def name(self) -> str:
        return self.command.target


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
    recomputed : list of int
        Script indices of the commands this run computed; with ``previous=`` the
        others were re-used unchanged (all of them, without it).
    """

    def __init__(self, script, trial, params, trace, markers, reports, engine, input_trial=None,
                 previous=None):
        self.script = script
        self.trial = trial
        #: the trial as it was given to the run (before any conversion to the script's units)
        self.input_trial = input_trial
        self.params = params
        self.trace = trace
        self._markers = markers
        self.reports = reports
        self.engine = engine
        # angles computed, by (name, sequence, relative): (angles, gimbal, the arrays and numbers they
        # came from). A re-run (previous=) hands its cache on: an entry whose orientation arrays are
        # the very same objects (the command was re-used) and whose numbers are equal is still right.
        self._angles = dict(previous._angles) if previous is not None else {}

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
        return list(self._markers)

    @property
    def joints(self) -> list:
        """The script's skeleton (joint lines) restricted to markers the run made."""
        return [j for j in self.script.joints if j.name in self._markers]

    def marker(self, name: str, after=None) -> Marker:
        """A marker (virtual, or captured in the trial) as the run left it, or after part of the run.

        ``after``: a command count or a pass name (see :meth:`state`). A captured
        marker has the identity orientation and no singular frame.
        """
        m = (self._markers if after is None else self.state(after)).get(name)
        if m is not None:
            return m
        if name in self.trial.markers:
            return Marker.captured(self.trial.markers[name])  # read-only: never changed through a result
        close = difflib.get_close_matches(name, self.names + self.trial.labels, n=3)
        hint = f"; did you mean {' or '.join(close)}?" if close else ""
        raise KeyError(f"no marker {name!r} in this result{hint}")

    def position(self, name: str, after=None) -> np.ndarray:
        """Positions of a marker, shape (F, 3). ``after``: a command count or pass name (see :meth:`state`)."""
        return self.marker(name, after).position

    def orientation(self, name: str, after=None) -> np.ndarray:
        """Orientations, shape (F, 3, 3), columns = the x, y, z axes in lab coordinates."""
        return self.marker(name, after).orientation

    def singular(self, name: str, after=None) -> np.ndarray:
        """Frames where the marker, or anything it was built from, was singular, shape (F,) bool."""
        return self.marker(name, after).singular

    def state(self, after) -> dict:
        """Every virtual marker as it was after some of the run.

        Parameters
        ----------
        after : int or str
            A number k: after the first k commands of the script (0-based
            indices below k). A pass name: at the end of that pass.

        Returns
        -------
        dict of name to Marker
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
                out[s.name] = s.marker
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
        out = self._angle_output(name)
        if out is not None:
            Rd = self.orientation(out.distal)
            Rp = self.orientation(out.proximal) if (out.proximal and relative) else None
            offs = tuple(self.script.value(e, self.params, out) for e in out.offset) if out.offset else (0, 0, 0)
            seq = sequence or out.sequence
        else:
            j = self.script.joint(name)
            seq = sequence or (j.sequence if j is not None else "ZXY")
            parent = j.parent if (j is not None and relative) else None
            Rd = self.orientation(name)
            Rp = self.orientation(parent) if parent else None
            offs = None
        hit = self._angles.get(key)
        if hit is not None and hit[2] is Rd and hit[3] is Rp and hit[4] == offs:
            return hit[0], hit[1]
        if out is not None:
            raw, gimbal = joint_angles(Rd, seq, Rp, continuous=False)
            ang = np.stack([out.sign[n] * raw[:, out.order[n]] + offs[n] for n in range(3)], axis=1)
            ang = unwrap_degrees(ang)
        else:
            ang, gimbal = joint_angles(Rd, seq, Rp)
        self._angles[key] = (ang, gimbal, Rd, Rp, offs)
        return ang, gimbal

    @property
    def angle_names(self) -> list:
        """Every joint with a parent and every named angle output."""
        out = [j.name for j in self.joints if j.parent is not None]
        out += [a.name for a in self.script.angle_outputs
                if a.distal in self._markers and (a.proximal is None or a.proximal in self._markers)]
        return out

    def bone_lengths(self) -> dict:
        """Distance from each joint to its parent in every frame: dict name -> (F,)."""
        out = {}
        for j in self.joints:
            if j.parent is not None and j.parent in self._markers:
                d = self.position(j.name) - self.position(j.parent)
                out[j.name] = np.sqrt(np.einsum("fi,fi->f", d, d))
        return out

    def __repr__(self) -> str:
        ns = sum(len(r.frames) for r in self.reports)
        return (f"Result({len(self._markers)} virtual markers, {self.n_frames} frames, engine={self.engine!r}, "
                f"{len(self.reports)} singular reports covering {ns} frames)")
