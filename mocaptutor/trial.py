"""Captured marker trajectories: the input of the motion processor.

A :class:`Trial` is what section 13.5 takes for granted: labelled marker
positions over time, already cleaned by earlier processing. Every series has
time on axis 0, as in Kinetics Toolkit: a marker is an array of shape (F, 3).
Missing samples (gaps) are NaN.
"""
from __future__ import annotations

import textwrap
from dataclasses import dataclass, field

import numpy as np

from .errors import DataError
from .tokens import MM_PER_UNIT, normalize_units  # noqa: F401  (re-exported)


def unit_scale(from_units: str, to_units: str) -> float:
    """Factor that converts lengths in ``from_units`` to ``to_units``.

    >>> unit_scale("in", "mm")
    25.4
    """
    try:
        return MM_PER_UNIT[from_units] / MM_PER_UNIT[to_units]
    except KeyError as exc:
        raise ValueError(
            f"unknown length unit {exc.args[0]!r}; use one of {', '.join(MM_PER_UNIT)}"
        ) from None


@dataclass
class Event:
    """A labelled instant of a trial (e.g. a foot strike), time in seconds."""

    label: str
    time: float
    context: str = ""


@dataclass
class Trial:
    """Labelled marker positions over frames.

    Attributes
    ----------
    markers : dict of str to array, shape (F, 3)
        Positions in ``units``; NaN where a marker is missing.
    rate : float
        Frames per second.
    units : str
        Length unit of the positions: ``'mm'``, ``'cm'``, ``'m'`` or ``'in'``.
    first_frame : int
        Number of the first frame (C3D counts from 1).
    subject : dict of str to float
        Subject parameters (the C3D PROCESSING group: ``LLegLength``, ...), in mm
        for lengths as Vicon stores them.
    outputs : dict of str to array, shape (F, 3)
        Model outputs stored beside the markers that are not positions
        (e.g. ``LKneeAnglesV`` in degrees). They are never unit-converted.
    events : list of Event
    prefix : str
        Subject prefix that was stripped from the labels (``'SteveWalk:'``).
    source : str or None
        The file the trial was read from.
    up : {"x", "y", "z"} or None
        The lab's vertical axis when known (C3D files from Vicon labs say Z; the
        chapter's axes and the synthetic performer are Y-up). None: not known.
    """

    markers: dict
    rate: float = 100.0
    units: str = "mm"
    first_frame: int = 1
    subject: dict = field(default_factory=dict)
    outputs: dict = field(default_factory=dict)
    events: list = field(default_factory=list)
    prefix: str = ""
    source: str | None = None
    up: str | None = None

    def __post_init__(self):
        self.units = normalize_units(self.units)
        self.rate = float(self.rate)
        if not self.rate > 0:
            raise DataError(f"{self._where()}: frame rate must be positive, got {self.rate}")
        clean = {}
        n = None
        for name, arr in self.markers.items():
            a = np.asarray(arr, dtype=float)
            if a.ndim == 2 and a.shape[0] > 1 and a.strides[0] != a.itemsize:
                # one contiguous run of frames per coordinate: what the processor reads fastest
                a = np.asfortranarray(a)
            if a.ndim != 2 or a.shape[1] != 3:
                raise DataError(
                    f"{self._where()}: marker {name!r} must have shape (F, 3), got {a.shape}"
                )
            if n is None:
                n = a.shape[0]
            elif a.shape[0] != n:
                raise DataError(
                    f"{self._where()}: marker {name!r} has {a.shape[0]} frames, "
                    f"the others have {n}"
                )
            clean[str(name)] = a
        self.markers = clean
        self.outputs = {str(k): np.asarray(v, dtype=float) for k, v in self.outputs.items()}
        self.subject = {str(k): float(v) for k, v in self.subject.items()}

    def _where(self) -> str:
        return self.source or "trial"

    @classmethod
    def from_arrays(cls, markers: dict, rate: float = 100.0, units: str = "mm", **kwargs) -> "Trial":
        """Make a trial from a dict of (F, 3) arrays.

        Examples
        --------
        >>> t = Trial.from_arrays({"RHIP": np.zeros((2, 3))}, rate=120.0, units="in")
        >>> t.n_frames, t.units
        (2, 'in')
        """
        return cls(markers=dict(markers), rate=rate, units=units, **kwargs)

    @property
    def labels(self) -> list:
        """Marker names in file order."""
        return list(self.markers)

    @property
    def n_frames(self) -> int:
        """Number of frames F."""
        for a in self.markers.values():
            return a.shape[0]
        for a in self.outputs.values():
            return a.shape[0]
        return 0

    @property
    def time(self) -> np.ndarray:
        """Time of each frame in seconds, shape (F,), starting at 0."""
        return np.arange(self.n_frames) / self.rate

    def __contains__(self, name: str) -> bool:
        return name in self.markers

    def __getitem__(self, name: str) -> np.ndarray:
        return self.markers[name]

    def gaps(self) -> dict:
        """Number of frames in which each marker is missing."""
        return {k: int(np.isnan(v).any(axis=1).sum()) for k, v in self.markers.items()}

    def to_units(self, units: str) -> "Trial":
        """The same trial with positions in ``units`` (a new Trial; arrays shared if unchanged)."""
        units = normalize_units(units)
        if units == self.units:
            return self
        s = unit_scale(self.units, units)
        return Trial(
            markers={k: v * s for k, v in self.markers.items()},
            rate=self.rate,
            units=units,
            first_frame=self.first_frame,
            subject=dict(self.subject),
            outputs=dict(self.outputs),
            events=list(self.events),
            prefix=self.prefix,
            source=self.source,
            up=self.up,
        )

    def frames(self, start: int = 0, stop: int | None = None, step: int = 1) -> "Trial":
        """A sub-range of frames, given as 0-based indices like a slice.

        Raises
        ------
        DataError
            A step that is not a whole number >= 1, or a range that selects no frame (a trial
            of 0 frames would run to an empty result without a word).
        """
        if isinstance(step, bool) or not isinstance(step, (int, np.integer)) or step < 1:
            raise DataError(f"{self.source or 'the trial'}: frames(step={step!r}): the step must be a whole "
                            "number >= 1 (frames run forwards in time)")
        sl = slice(start, stop, step)
        if self.n_frames and not len(range(self.n_frames)[sl]):
            raise DataError(f"{self.source or 'the trial'}: frames({start}, {stop}) selects no frame of its "
                            f"{self.n_frames} (0-based indices 0-{self.n_frames - 1})")
        first = self.first_frame + (range(self.n_frames)[sl].start if self.n_frames else 0)
        return Trial(
            markers={k: v[sl] for k, v in self.markers.items()},
            rate=self.rate / step,
            units=self.units,
            first_frame=first,
            subject=dict(self.subject),
            outputs={k: v[sl] for k, v in self.outputs.items()},
            events=list(self.events),
            prefix=self.prefix,
            source=self.source,
            up=self.up,
        )

    def info(self) -> str:
        """A plain-text description of the trial (what ``mocaptutor info`` prints)."""
        F = self.n_frames
        last = self.first_frame + F - 1
        lines = [
            f"file:        {self.source}",
            f"frames:      {F} (C3D frames {self.first_frame}-{last}), {F / self.rate:.3f} s",
            f"rate:        {self.rate:g} Hz",
            f"units:       {self.units}",
        ]
        if self.prefix:
            lines.append(f"prefix:      {self.prefix} (stripped from the labels)")
        gaps = self.gaps()
        with_gaps = sum(1 for v in gaps.values() if v)
        lines.append(f"markers:     {len(self.markers)} ({with_gaps} with gaps)")
        width = max((len(k) for k in gaps), default=4)
        for name, n in gaps.items():
            lines.append(f"  {name:<{width}}  gaps {n:5d} frames" + ("" if n == 0 else f" ({100 * n / max(F, 1):.0f}%)"))
        if self.outputs:
            lines.append(f"outputs:     {len(self.outputs)} (model outputs, not positions)")
            lines.append(textwrap.fill(" ".join(self.outputs), width=88, initial_indent="  ", subsequent_indent="  "))
        if self.subject:
            lines.append(f"subject:     {len(self.subject)} parameters")
            for k, v in self.subject.items():
                lines.append(f"  {k} = {v:g}")
        if self.events:
            lines.append(f"events:      {len(self.events)}")
            for e in self.events:
                ctx = f"{e.context} " if e.context else ""
                if np.isfinite(e.time) and abs(e.time * self.rate) < 2**62:
                    frame = f"{int(round(e.time * self.rate)) + 1:6d}"
                else:  # a corrupt time: shown as it is, with no frame
                    frame = f"{'?':>6}"
                    ctx = f"(time is not a finite number) {ctx}"
                lines.append(f"  {e.time:9.3f} s  frame {frame}  {ctx}{e.label}")
        return "\n".join(lines)

    def __repr__(self) -> str:
        src = f", source={self.source!r}" if self.source else ""
        return (
            f"Trial({len(self.markers)} markers, {self.n_frames} frames at {self.rate:g} Hz, "
            f"units={self.units!r}{src})"
        )
