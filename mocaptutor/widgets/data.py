"""What the widgets draw: marker series gathered from a run of the motion processor.

The scene, the plots and the static figures do not talk to the processor
directly. They draw a :class:`MotionData`, which holds plain arrays with time on
axis 0, so that they can be built and tested from hand-made arrays as well as
from a :class:`mocaptutor.runner.Result`.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

__all__ = ["MotionData", "joint_pairs"]


def joint_pairs(joints) -> list:
    """Turn joint declarations into ``(child, parent)`` pairs for drawing bones.

    Parameters
    ----------
    joints : iterable
        Objects with ``.name`` (or ``.child``) and ``.parent`` attributes, or
        ``(child, parent[, sequence])`` tuples. Joints without a parent (the
        root) make no bone.

    Returns
    -------
    list of tuple of str
        ``(child, parent)`` for every joint that has a parent, in the given order.
    """
    pairs = []
    for j in joints or ():
        if isinstance(j, (tuple, list)):
            child, parent = j[0], (j[1] if len(j) > 1 else None)
        else:
            child = getattr(j, "name", None) or getattr(j, "child", None)
            parent = getattr(j, "parent", None)
        if child is not None and parent is not None:
            pairs.append((str(child), str(parent)))
    return pairs


def joint_names(joints) -> list:
    """Names of all declared joints (the root included), in declaration order."""
    names = []
    for j in joints or ():
        if isinstance(j, (tuple, list)):
            names.append(str(j[0]))
        else:
            names.append(str(getattr(j, "name", None) or getattr(j, "child")))
    return names


def joint_sequence(joints, name, default="ZXY") -> str:
    """The Euler sequence declared for joint ``name`` (``default`` when none is given)."""
    for j in joints or ():
        if isinstance(j, (tuple, list)):
            if str(j[0]) == name:
                return str(j[2]) if len(j) > 2 and j[2] else default
        elif str(getattr(j, "name", None) or getattr(j, "child", None)) == name:
            return str(getattr(j, "sequence", None) or default)
    return default


@dataclass
class MotionData:
    """Marker series for one state of the processor.

    Attributes
    ----------
    real : dict of str to ndarray, shape (F, 3)
        Captured marker positions (drawn as small spheres).
    positions : dict of str to ndarray, shape (F, 3)
        Virtual marker positions (drawn as tripods), in creation order.
    orientations : dict of str to ndarray, shape (F, 3, 3)
        Virtual marker orientations; columns are the unit x, y, z axes in lab
        coordinates. NaN where a frame is undefined (a flagged singular frame).
    bones : list of tuple of str
        ``(child, parent)`` pairs; a bone is drawn from the parent's position to
        the child's.
    singular : dict of str to ndarray, shape (F,), bool
        Frames in which a virtual marker is singular.
    rate : float
        Frames per second.
    units : str or None
        Length unit of every position.
    """

    real: dict = field(default_factory=dict)
    positions: dict = field(default_factory=dict)
    orientations: dict = field(default_factory=dict)
    bones: list = field(default_factory=list)
    singular: dict = field(default_factory=dict)
    rate: float = 100.0
    units: str | None = None

    def __post_init__(self):
        self.real = {str(k): np.asarray(v, dtype=float) for k, v in self.real.items()}
        self.positions = {str(k): np.asarray(v, dtype=float) for k, v in self.positions.items()}
        n = self.n_frames
        eye = np.broadcast_to(np.eye(3), (n, 3, 3))
        self.orientations = {
            k: np.asarray(self.orientations.get(k, eye), dtype=float) for k in self.positions
        }
        self.singular = {
            k: np.asarray(self.singular.get(k, np.zeros(n, bool)), dtype=bool)
            for k in self.positions
        }
        self.bones = [(str(c), str(p)) for c, p in self.bones]
        for name, a in {**self.real, **self.positions}.items():
            if a.shape != (n, 3):
                raise ValueError(f"marker {name!r} must have shape ({n}, 3), got {a.shape}")
        for name, r in self.orientations.items():
            if r.shape != (n, 3, 3):
                raise ValueError(f"orientation of {name!r} must have shape ({n}, 3, 3), got {r.shape}")

    @property
    def n_frames(self) -> int:
        """Number of frames F (0 when there are no markers)."""
        for a in (*self.real.values(), *self.positions.values()):
            return int(np.shape(a)[0])
        return 0

    @property
    def names(self) -> list:
        """Virtual marker names, in creation order."""
        return list(self.positions)

    def point(self, name: str) -> np.ndarray:
        """Position series of a virtual or real marker, shape (F, 3)."""
        if name in self.positions:
            return self.positions[name]
        return self.real[name]

    @classmethod
    def from_result(cls, result, bones=None) -> "MotionData":
        """Gather what the widgets draw from a processor result.

        Parameters
        ----------
        result : mocaptutor Result
            Needs ``names``, ``position(name)``, ``orientation(name)`` and
            ``trial``; ``singular(name)`` and ``joints`` are used when present.
        bones : list of tuple of str, optional
            ``(child, parent)`` pairs; by default from ``result.joints``.

        Returns
        -------
        MotionData
        """
        names = list(result.names)
        positions = {n: result.position(n) for n in names}
        orientations = {n: result.orientation(n) for n in names}
        singular = {}
        if hasattr(result, "singular"):
            for n in names:
                try:
                    singular[n] = result.singular(n)
                except (KeyError, ValueError):
                    pass
        trial = result.trial
        if bones is None:
            joints = getattr(result, "joints", None)
            if joints is None:
                joints = getattr(getattr(result, "script", None), "joints", None)
            bones = joint_pairs(joints)
        bones = [(c, p) for c, p in bones if c in positions and p in positions]
        return cls(
            real=dict(trial.markers),
            positions=positions,
            orientations=orientations,
            bones=bones,
            singular=singular,
            rate=float(getattr(trial, "rate", 100.0)),
            units=getattr(result, "units", None) or getattr(trial, "units", None),
        )

    def extent(self):
        """Centre, size and floor height of everything drawn.

        Returns
        -------
        centre : ndarray, shape (3,)
            Middle of the robust (1st to 99th percentile) bounding box.
        size : float
            Largest side of that box (1.0 when nothing is finite).
        floor : float
            Lowest Y (the chapter's up axis) of any marker.
        """
        arrays = [a for a in (*self.real.values(), *self.positions.values())]
        if not arrays:
            return np.zeros(3), 1.0, 0.0
        allp = np.concatenate(arrays, axis=0)
        allp = allp[np.all(np.isfinite(allp), axis=1)]
        if len(allp) == 0:
            return np.zeros(3), 1.0, 0.0
        lo = np.percentile(allp, 1, axis=0)
        hi = np.percentile(allp, 99, axis=0)
        size = float(np.max(hi - lo))
        if not size > 0:
            size = 1.0
        return (lo + hi) / 2, size, float(np.min(allp[:, 1]))

    def _stack(self):
        arrays = [a for a in (*self.real.values(), *self.positions.values())]
        if not arrays:
            return np.zeros((0, 0, 3))
        return np.stack(arrays, axis=1)  # (F, N, 3)

    def body_size(self) -> float:
        """Typical size of the subject in one frame (median over frames of the largest
        side of the frame's bounding box); sets the size of tripods and labels.

        Returns
        -------
        float
            1.0 when nothing is finite.
        """
        p = self._stack()
        if p.size == 0:
            return 1.0
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN frames
            side = np.nanmax(np.nanmax(p, axis=1) - np.nanmin(p, axis=1), axis=1)
        side = side[np.isfinite(side)]
        size = float(np.median(side)) if side.size else 0.0
        return size if size > 0 else self.extent()[1]

    def frame_centre(self, frame) -> np.ndarray:
        """Middle of the bounding box of frame ``frame``, shape (3,)."""
        p = self._stack()
        if p.size == 0:
            return np.zeros(3)
        q = p[int(frame)]
        q = q[np.all(np.isfinite(q), axis=1)]
        if not len(q):
            return self.extent()[0]
        return (q.min(axis=0) + q.max(axis=0)) / 2

