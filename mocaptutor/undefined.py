"""Outputs a run left undefined (NaN), and why.

An output (a joint's or a named ``angles`` output's angles; without any, a virtual marker) is
undefined in a frame when something it is built from was: a captured marker missing in that
frame, or a command that was singular there (13.5.3). :func:`undefined_outputs` finds, for each
output undefined in some frames, the first command of its chain that became undefined in those
frames and the captured markers that command lacked, so that the message says what to fix.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .singular import describe_frames

#: Above this fraction of undefined frames an output gets a warning.
WARN_FRACTION = 0.10


@dataclass
class Undefined:
    """An output undefined in some frames.

    Attributes
    ----------
    output : str
    frames : ndarray of int, shape (n,)
        0-based frames where it is undefined.
    n_frames : int
        Frames in the trial.
    line, text : int, str
        The first command of the output's chain undefined in those frames (0, "" if unknown).
    lacked : list of str
        Captured markers that command read and that are missing in those frames.
    first_frame : int
        C3D number of frame 0.
    """

    output: str
    frames: np.ndarray
    n_frames: int
    line: int = 0
    text: str = ""
    lacked: tuple = ()
    first_frame: int = 1

    @property
    def everywhere(self) -> bool:
        return len(self.frames) == self.n_frames

    @property
    def fraction(self) -> float:
        return len(self.frames) / max(self.n_frames, 1)

    def __str__(self) -> str:
        n = len(self.frames)
        where = ("in every frame" if self.everywhere else
                 f"in {n} of {self.n_frames} frames ({100 * self.fraction:.0f}%: "
                 f"{describe_frames(self.frames, self.first_frame)})")
        msg = f"output {self.output} is undefined {where}"
        if self.line:
            msg += f"; the first command to become undefined is line {self.line} {self.text!r}"
            if self.lacked:
                names = ", ".join(self.lacked)
                msg += (f", which reads the captured marker{'s' if len(self.lacked) > 1 else ''} {names}, "
                        f"missing {'there' if not self.everywhere else 'in every frame'}")
            else:
                msg += ", which is singular there (see the singular report)"
        return msg


def _outputs(result):
    """Output name -> the markers it is built from."""
    out = {}
    made = set(result.names)
    for a in result.script.angle_outputs:
        if a.distal in made and (a.proximal is None or a.proximal in made):
            out[a.name] = [m for m in (a.proximal, a.distal) if m]
    for j in result.joints:
        if j.parent is not None and j.parent in made:
            out.setdefault(j.name, [j.parent, j.name])
    if not out:
        out = {n: [n] for n in result.names}
    return out


def _undefined(result, markers):
    bad = np.zeros(result.n_frames, bool)
    for m in markers:
        bad |= np.isnan(result.position(m)).any(axis=1) | np.isnan(result.orientation(m)).any(axis=(1, 2))
    return bad


def undefined_counts(result):
    """Undefined frames of every output, also those defined throughout.

    Returns
    -------
    dict of str to int, bool array of shape (F,)
        Frames each output is undefined in, and where any of them is.
    """
    counts, any_bad = {}, np.zeros(result.n_frames, bool)
    for name, markers in _outputs(result).items():
        bad = _undefined(result, markers)
        counts[name] = int(bad.sum())
        any_bad |= bad
    return counts, any_bad


def undefined_outputs(result, outputs=None) -> list:
    """Every output undefined in at least one frame, with the command and marker that explain it.

    Parameters
    ----------
    result : Result
        Run with ``trace=True`` (the default) for the explanation; without a trace only the
        frames are given.
    outputs : list of str, optional
        Default: the named angle outputs and the joints with a parent (the virtual markers
        when the script has neither).

    Returns
    -------
    list of Undefined
    """
    wanted = _outputs(result)
    if outputs is not None:
        wanted = {k: v for k, v in wanted.items() if k in outputs}
    writer = {}  # marker -> trace steps that wrote it, in order
    for s in result.trace or ():
        writer.setdefault(s.name, []).append(s)
    captured = result.trial.markers
    found = []
    for name, markers in wanted.items():
        bad = _undefined(result, markers)
        if not bad.any():
            continue
        u = Undefined(name, np.flatnonzero(bad), result.n_frames, first_frame=result.trial.first_frame)
        chain = _chain(markers, writer)
        for s in chain:
            pos_bad = np.isnan(s.marker.position).any(axis=1) | np.isnan(s.marker.orientation).any(axis=(1, 2))
            if (pos_bad & bad).any():
                u.line, u.text = s.command.line, s.command.text
                lacked = [m for m in s.command.reads()
                          if m in captured and m not in _made_before(s, writer)
                          and np.isnan(captured[m][bad & pos_bad]).any()]
                u.lacked = tuple(dict.fromkeys(lacked))
                break
        found.append(u)
    return found


def _made_before(step, writer):
    return {m for m, steps in writer.items() if any(s.index < step.index for s in steps)}


def _chain(markers, writer):
    """Trace steps the markers are built from, in script order."""
    todo = list(markers)
    seen_steps = {}
    seen = set()
    while todo:
        m = todo.pop()
        if m in seen:
            continue
        seen.add(m)
        for s in writer.get(m, ()):
            if s.index in seen_steps:
                continue
            seen_steps[s.index] = s
            todo.extend(s.command.reads())
    return [seen_steps[i] for i in sorted(seen_steps)]
