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

__all__ = ["MotionData", "joint_pairs", "guess_up", "angle_axes", "OUTPUT_COMPONENTS"]


def guess_up(data) -> str:
    """Which lab axis points up in ``data``: ``"y"`` (the chapter's) or ``"z"``.

    A standing or walking subject is taller than it is wide or deep, so the
    axis with the larger typical extent within one frame, of Y and Z, is taken
    as up.

    Parameters
    ----------
    data : MotionData

    Returns
    -------
    str
    """
    p = data._stack()
    if p.size == 0:
        return "y"
    typical = _typical_sides(p)
    if np.all(np.isfinite(typical[1:])) and typical[2] > 1.2 * typical[1]:
        return "z"
    return "y"


def _typical_sides(p):
    """Median over frames of each axis' 5th-95th percentile spread of the markers, shape (3,)."""
    n = p.shape[1]
    sub = p[:: max(1, p.shape[0] // 200)]  # 200 frames are plenty
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN frames
        if n >= 10:
            hi, lo = np.nanpercentile(sub, [95, 5], axis=1)
        else:
            hi, lo = np.nanmax(sub, axis=1), np.nanmin(sub, axis=1)
        out = np.nanmedian(hi - lo, axis=0)
    return np.where(np.isfinite(out), out, 0.0)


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


#: What the three numbers of a named ``angles`` output mean, in the clinical order such
#: outputs follow (Plug-in Gait and the chapter's scripts alike): sagittal, frontal,
#: transverse plane.
OUTPUT_COMPONENTS = ("flexion", "abduction", "rotation")


def angle_axes(script, name, default="ZXY"):
    """The axis letters and labels of the three numbers that ``name``'s angles give.

    A joint's angles are its sequence's three turns in order, so ``ZXY`` gives the
    letters ``"ZXY"`` and the labels ``["Z", "X", "Y"]``. A named ``angles`` output
    (``angles RKneeFlexion rhips rknee ZXY sign=-++ order=213``) reorders and signs
    them: its number i turns about ``SEQ[order[i]]``, so the letters are ``"XZY"`` and
    the labels name what each number is, with the axis and sign it comes from:
    ``["flexion (-X)", "abduction (Z)", "rotation (Y)"]``.

    Parameters
    ----------
    script : Script or None
    name : str
        A joint or an ``angles`` output of ``script``.
    default : str
        The sequence of a joint that declares none.

    Returns
    -------
    letters : str
        Three upper-case letters: the axis each number turns about (colours follow them:
        x red, y green, z blue).
    labels : list of str
    """
    for a in getattr(script, "angle_outputs", None) or ():
        if a.name == name:
            seq = str(a.sequence).upper()
            order = tuple(getattr(a, "order", (0, 1, 2)) or (0, 1, 2))
            sign = tuple(getattr(a, "sign", (1, 1, 1)) or (1, 1, 1))
            letters = "".join(seq[o] for o in order)
            labels = [f"{OUTPUT_COMPONENTS[i]} ({'-' if sign[i] < 0 else ''}{letters[i]})"
                      for i in range(3)]
            return letters, labels
    seq = joint_sequence(getattr(script, "joints", None), name, default)
    return seq.upper(), list(seq)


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

    def to_display(self, up="y") -> "MotionData":
        """The same data turned so that ``up`` becomes the display's +Y.

        The scene and the static figures draw the chapter's axes (+Y up). A
        trial recorded with +Z up (most C3D files from Vicon systems) is turned
        by -90 degrees about X for display only: (x, y, z) -> (x, z, -y).
        Tripods turn with it, so each still shows the marker's own axes.

        Parameters
        ----------
        up : {"y", "z", "auto"}
            ``"auto"``: see :func:`guess_up`.

        Returns
        -------
        MotionData
            ``self`` when ``up`` is ``"y"``.
        """
        if up == "auto":
            up = guess_up(self)
        if up in ("y", "Y", None):
            return self
        if up not in ("z", "Z"):
            raise ValueError(f"up must be 'y', 'z' or 'auto', not {up!r}")
        m = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
        turn = lambda p: p @ m.T  # noqa: E731
        return MotionData(
            real={k: turn(v) for k, v in self.real.items()},
            positions={k: turn(v) for k, v in self.positions.items()},
            orientations={k: m @ r for k, r in self.orientations.items()},
            bones=list(self.bones), singular=dict(self.singular), rate=self.rate,
            units=self.units,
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
            Lowest Y (the chapter's up axis) of the markers, leaving out the
            lowest 0.5 % of samples (a stray marker does not sink the floor).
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
        return (lo + hi) / 2, size, float(np.percentile(allp[:, 1], 0.5))

    def _stack(self):
        arrays = [a for a in (*self.real.values(), *self.positions.values())]
        if not arrays:
            return np.zeros((0, 0, 3))
        return np.stack(arrays, axis=1)  # (F, N, 3)

    def body_size(self) -> float:
        """Typical size of the subject in one frame; sets the size of tripods and labels.

        The largest side of the frame's box of markers, with the 5 % most outlying
        markers on each side left out (a wand or a stray marker on the floor does
        not count), median over frames.

        Returns
        -------
        float
            1.0 when nothing is finite.
        """
        p = self._stack()
        if p.size == 0:
            return 1.0
        size = float(np.nanmax(_typical_sides(p))) if np.any(np.isfinite(p)) else 0.0
        return size if size > 0 else self.extent()[1]

    def frame_centre(self, frame) -> np.ndarray:
        """Middle of the markers of frame ``frame`` (median of each coordinate), shape (3,)."""
        p = self._stack()
        if p.size == 0:
            return np.zeros(3)
        q = p[int(frame)]
        q = q[np.all(np.isfinite(q), axis=1)]
        if not len(q):
            return self.extent()[0]
        return np.median(q, axis=0)

