"""When ``orient`` is undetermined (section 13.5.3).

Three points O, B, C fix a frame only when they span a plane. If B coincides
with O, or the three are (nearly) on one line, any direction around the line
would do and the frame is undetermined. We measure this in every frame by

    s = |(B - O) x (C - O)| / (|B - O| |C - O|),

the sine of the angle at O, and call the frame *singular* when s < tol (or when a
distance is zero). What then happens is a *policy*:

``flag`` (default)
    the frame is NaN and flagged; everything built from it is NaN and flagged too.
``hold``
    use the last good frame's second-axis direction (13.5.3 suggests looking
    beyond the current frame). Singular frames before the first good
    frame have nothing to hold and stay flagged (NaN), as they would when the
    frames are processed one at a time.
``fallback``
    use another marker as the third point in those frames (13.5.3 also
    suggests using more points).
``error``
    stop with a message naming the script line and the first singular frame.

The frames themselves are built, and the policies applied, by
:func:`mocaptutor.frames.orient`; this module measures, names and reports.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import SingularError
from .tokens import DEFAULT_TOL, POLICIES, check_tol  # noqa: F401  (re-exported)

__all__ = ["POLICIES", "DEFAULT_TOL", "singular_measure", "SingularReport", "report", "singular_error",
           "describe_frames", "runs"]


def singular_measure(p1: np.ndarray, p2: np.ndarray, p3: np.ndarray) -> np.ndarray:
    """Sine of the angle between p2 - p1 and p3 - p1 in every frame.

    Parameters
    ----------
    p1, p2, p3 : array, shape (F, 3)

    Returns
    -------
    s : array, shape (F,)
        In [0, 1]; 0 where a point coincides with p1; NaN where an input is missing.
    """
    u = p2 - p1
    w = p3 - p1
    c = np.cross(u, w)
    num = np.sqrt(np.einsum("fi,fi->f", c, c))
    den = np.sqrt(np.einsum("fi,fi->f", u, u) * np.einsum("fi,fi->f", w, w))
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
    s[np.isnan(den)] = np.nan
    return s


def runs(mask: np.ndarray):
    """Runs of True in a boolean series, as a list of (start, stop) index pairs (stop exclusive)."""
    m = np.concatenate(([False], np.asarray(mask, bool), [False]))
    d = np.flatnonzero(m[1:] != m[:-1])
    return list(zip(d[::2].tolist(), d[1::2].tolist()))


def describe_frames(frames, first_frame: int = 0, limit: int = 6) -> str:
    """Short text for a set of frame indices: ``'12-15, 40'`` (numbered from ``first_frame``)."""
    frames = np.asarray(frames)
    mask = np.zeros(int(frames.max()) + 1 if frames.size else 0, bool)
    mask[frames] = True
    parts = []
    for a, b in runs(mask):
        a, b = a + first_frame, b - 1 + first_frame
        parts.append(f"{a}" if a == b else f"{a}-{b}")
    more = "" if len(parts) <= limit else f", ... ({len(parts) - limit} more runs)"
    return ", ".join(parts[:limit]) + more


def singular_error(script, trial, c, mask):
    """The error a run raises under the ``error`` policy: it names the line and the first frame."""
    idx = np.flatnonzero(mask)
    first = int(idx[0])
    return SingularError(
        f"{c.kind} is singular in {len(idx)} frame{'s' if len(idx) != 1 else ''}, first at frame "
        f"{first + trial.first_frame} (the points are on one line or coincide); choose policy=hold or "
        "a fallback marker, or check the markers there",
        c.line, c.column, script.source, frame=first + trial.first_frame)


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


def report(script, trial, c, policy, singular, orientation):
    """What a run says about one command's singular frames (both engines call this).

    Parameters
    ----------
    script, trial, c
        The script, the trial and the command (for the line and frame numbers).
    policy : str
        The command's policy (a ``chord`` has ``flag`` or ``error``).
    singular : bool array, shape (F,)
        The frames the command itself found singular.
    orientation : array, shape (F, 3, 3)
        What the command made: finite where the policy resolved a frame.

    Returns
    -------
    SingularReport or None
        None when no frame is singular.

    Raises
    ------
    SingularError
        Under the ``error`` policy, naming the line and the first singular frame.
    """
    if not singular.any():
        return None
    if policy == "error":
        raise singular_error(script, trial, c, singular)
    resolved = 0
    if policy in ("hold", "fallback"):
        resolved = int((singular & np.isfinite(orientation).all(axis=(1, 2))).sum())
    return SingularReport(c.line, c.text, c.target, np.flatnonzero(singular), policy, resolved,
                          trial.first_frame)
