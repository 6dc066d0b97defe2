"""Markers on the synthetic performer, and what real capture does to them.

Each marker is rigidly attached to one segment (the frame of a joint, see
:mod:`mocaptutor.synth.body`) at a constant offset, inches, in that frame:
``p_marker = p_joint + R_joint @ offset``. The offsets are chosen so that the
numbers in the chapter's commands (13.5.2, 13.5.4) are the right parameters for
this performer:

- ``RHIP``/``LHIP`` lie on the pelvis x axis, 2 in lateral to the hip joints, so the
  root is their midpoint and the hip joints are ``hip_width`` = 6 in from it;
- ``LBAK`` lies above and behind the root on the line 45 degrees up from the back
  direction, so ``orient root RHIP x+ LBAK z+`` then ``rotate root x+ 45`` gives
  the root frame exactly;
- ``RKNE``/``RANK`` sit 2 in along the lateral x axis from the knee and ankle joints
  (``move rknee -2 0 0``); on the left leg lateral is -x (``move lknee 2 0 0``).

Marker sets
-----------
``full``
    the chapter's lower-body set (Figure 13.2 style) plus thigh, shank, foot,
    trunk, head and arm markers (see :func:`full_markers`);
``cluster``
    three non-collinear markers on every moving segment (``PELA PELB PELC``,
    ``RTHA RTHB RTHC``, ...), for which an exact script exists (``cluster_exact.mcs``);
``both``
    the union.

Corruptions (:func:`corrupt`) imitate capture: Gaussian noise, soft-tissue
artefact (a smooth low-frequency wobble), gaps (runs of NaN) and misplaced markers.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from .body import Body

__all__ = [
    "MarkerDef", "Cluster", "MARKER_OFFSETS", "full_markers", "clusters", "cluster_markers",
    "marker_set", "marker_positions", "corrupt",
]

#: Marker placement parameters, inches (and the root tilt in degrees).
MARKER_OFFSETS = {
    "hip_marker": 2.0,      # RHIP lateral to the hip joint
    "root_tilt": 45.0,      # LBAK direction above the back direction (13.5.2: rotate root x+ 45)
    "back_marker": 4.0 * np.sqrt(2.0),  # LBAK distance from the root
    "knee_offset": 2.0,     # RKNE lateral to the knee joint (13.5.2: move rknee -2 0 0)
    "ankle_offset": 2.0,    # RANK lateral to the ankle joint (13.5.2: move rankle -2 0 0)
    "heel_height": 1.5,     # RHEE and RTOE below the ankle-toe line
    "heel_back": 2.5,       # RHEE behind the ankle
    "toe_front": 1.0,       # RTOE in front of the toe joint
    "chest_height": 9.0,    # STRN and T10 above the spine joint
    "clav_front": 3.0,      # CLAV in front of the neck joint
    "c7_back": 3.0,         # C7 behind the neck joint
    "acromion": 1.5,        # RSHO above the shoulder joint
    "head_up": 7.0,         # head markers above the neck joint
    "head_front": 3.0,      # front head markers ahead of the neck joint
    "head_back": 3.5,       # back head markers behind the neck joint
    "head_half_width": 2.5,
    "elbow_half_width": 1.5,  # RELB/RELM either side of the elbow joint
    "wrist_half_width": 1.2,  # RWRA/RWRB either side of the wrist joint
    "thigh_marker": 7.0,    # RTHI/RTIB below the hip/knee joint
}


@dataclass(frozen=True)
class MarkerDef:
    """A marker rigidly attached to a segment.

    Attributes
    ----------
    name : str
    joint : str
        The joint whose frame carries the marker.
    offset : tuple of 3 float
        Position in that frame, relative to the joint, inches.
    description : str
    """

    name: str
    joint: str
    offset: tuple
    description: str = ""


def full_markers(body: Body, offsets: dict | None = None) -> list:
    """The ``full`` marker set on ``body``.

    Returns
    -------
    list of MarkerDef
        Lower body (Figure 13.2 style): RHIP LHIP LBAK, RKNE LKNE, RANK LANK, RTHI
        LTHI, RTIB LTIB, RHEE LHEE, RTOE LTOE. Trunk: CLAV C7 STRN T10, RSHO LSHO.
        Head: RFHD LFHD RBHD LBHD. Arms: RELB RELM LELB LELM (lateral and medial
        elbow), RWRA RWRB LWRA LWRB (wrist bar, A on the thumb side), RFIN LFIN.
    """
    d = body.dimensions
    o = {**MARKER_OFFSETS, **(offsets or {})}
    M = MarkerDef
    hw = d["hip_width"] + o["hip_marker"]
    tilt = np.radians(o["root_tilt"])
    r = o["back_marker"]
    out = [
        M("RHIP", "root", (hw, 0.0, 0.0), "right hip, lateral to the hip joint"),
        M("LHIP", "root", (-hw, 0.0, 0.0), "left hip, lateral to the hip joint"),
        M("LBAK", "root", (0.0, r * np.sin(tilt), r * np.cos(tilt)), "lower back, above and behind the root"),
    ]
    for S, sd, sx in (("R", "r", 1.0), ("L", "l", -1.0)):
        side = "right" if sd == "r" else "left"
        out += [
            M(f"{S}KNE", f"{sd}hips", (sx * o["knee_offset"], -d["thigh"], 0.0), f"{side} lateral knee"),
            M(f"{S}THI", f"{sd}hips", (sx * o["knee_offset"], -o["thigh_marker"], 2.5),
              f"{side} thigh, lateral and a little behind"),
            M(f"{S}ANK", f"{sd}knee", (sx * o["ankle_offset"], -d["shin"], 0.0), f"{side} lateral ankle"),
            M(f"{S}TIB", f"{sd}knee", (sx * o["ankle_offset"], -o["thigh_marker"], 2.5),
              f"{side} shank, lateral and a little behind"),
            M(f"{S}HEE", f"{sd}ankle", (0.0, -o["heel_height"], o["heel_back"]), f"{side} heel"),
            M(f"{S}TOE", f"{sd}ankle", (0.0, -o["heel_height"], -(d["foot"] + o["toe_front"])),
              f"{side} toe"),
        ]
    ch = o["chest_height"]
    out += [
        M("CLAV", "spine", (0.0, d["torso"], -o["clav_front"]), "clavicle (jugular notch)"),
        M("C7", "spine", (0.0, d["torso"], o["c7_back"]), "7th cervical vertebra"),
        M("STRN", "spine", (0.0, ch, -4.0), "sternum (xiphoid)"),
        M("T10", "spine", (0.0, ch, 4.0), "10th thoracic vertebra"),
    ]
    for S, sx in (("R", 1.0), ("L", -1.0)):
        out.append(M(f"{S}SHO", "spine", (sx * d["shoulder_width"], d["shoulder_height"] + o["acromion"], 0.0),
                     ("right" if S == "R" else "left") + " shoulder (acromion)"))
    hu, hh = o["head_up"], o["head_half_width"]
    out += [
        M("RFHD", "neck", (hh, hu, -o["head_front"]), "right front head"),
        M("LFHD", "neck", (-hh, hu, -o["head_front"]), "left front head"),
        M("RBHD", "neck", (hh, hu, o["head_back"]), "right back head"),
        M("LBHD", "neck", (-hh, hu, o["head_back"]), "left back head"),
    ]
    for S, sd, sx in (("R", "r", 1.0), ("L", "l", -1.0)):
        side = "right" if sd == "r" else "left"
        e, w = o["elbow_half_width"], o["wrist_half_width"]
        out += [
            M(f"{S}ELB", f"{sd}shoulder", (sx * e, -d["upper_arm"], 0.0), f"{side} lateral elbow"),
            M(f"{S}ELM", f"{sd}shoulder", (-sx * e, -d["upper_arm"], 0.0), f"{side} medial elbow"),
            M(f"{S}WRA", f"{sd}elbow", (sx * w, -d["forearm"], 0.0), f"{side} wrist, thumb side"),
            M(f"{S}WRB", f"{sd}elbow", (-sx * w, -d["forearm"], 0.0), f"{side} wrist, little-finger side"),
            M(f"{S}FIN", f"{sd}wrist", (0.0, -d["hand"], 0.0), f"{side} knuckles"),
        ]
    return out


@dataclass(frozen=True)
class Cluster:
    """Three markers on one segment: ``A``, ``B = A + l1 Rc e(a1)``, ``C = A + l2 Rc e(a2)``.

    ``Rc`` is a rotation of ``tilt_deg`` about the segment's ``tilt_axis``. The exact
    script is ``position J A B 0`` / ``orient J B a1 C a2`` / ``rotate J tilt_axis-
    tilt_deg`` / ``move J -A``.

    Attributes
    ----------
    joint : str
    prefix : str
        Four-letter names are ``prefix + 'A'``, ``'B'``, ``'C'``.
    origin : tuple of 3 float
        Marker A in the segment frame, inches.
    a1, a2 : str
        Axis tokens (``'y-'``), different letters.
    l1, l2 : float
        Distances of B and C from A, inches.
    tilt_axis : str
        ``'x'``, ``'y'`` or ``'z'``.
    tilt_deg : float
    """

    joint: str
    prefix: str
    origin: tuple
    a1: str
    l1: float
    a2: str
    l2: float
    tilt_axis: str = "x"
    tilt_deg: float = 0.0

    def rotation(self) -> np.ndarray:
        return Rotation.from_euler(self.tilt_axis, self.tilt_deg, degrees=True).as_matrix()

    def markers(self) -> list:
        def e(tok):
            v = np.zeros(3)
            v["xyz".index(tok[0])] = 1.0 if tok[1] == "+" else -1.0
            return v

        Rc = self.rotation()
        A = np.asarray(self.origin, dtype=float)
        B = A + self.l1 * Rc @ e(self.a1)
        C = A + self.l2 * Rc @ e(self.a2)
        return [MarkerDef(self.prefix + k, self.joint, tuple(float(c) for c in v), f"cluster on {self.joint}")
                for k, v in zip("ABC", (A, B, C))]


def clusters(body: Body) -> list:
    """One :class:`Cluster` per moving joint of ``body`` (the default skeleton's names)."""
    out = [
        Cluster("root", "PEL", (0.0, 3.0, 4.0), "x+", 3.0, "y+", 2.5, "x", 30.0),
        Cluster("spine", "TRX", (0.0, 10.0, 4.5), "y+", 4.0, "x+", 3.0, "x", -15.0),
        Cluster("neck", "HED", (0.0, 8.0, 0.0), "z+", 3.0, "x+", 2.0, "y", 20.0),
    ]
    for S, sd, sx in (("R", "r", 1.0), ("L", "l", -1.0)):
        out += [
            Cluster(f"{sd}hips", f"{S}TH", (sx * 2.5, -4.0, 0.0), "y-", 6.0, "z+", 3.0),
            Cluster(f"{sd}knee", f"{S}SK", (sx * 2.5, -3.0, -1.0), "y-", 6.0, "z+", 2.5, "y", sx * 10.0),
            Cluster(f"{sd}ankle", f"{S}FT", (0.0, 1.0, -2.0), "z-", 3.0, "x+", 2.0),
            Cluster(f"{sd}shoulder", f"{S}UA", (sx * 1.8, -4.0, 0.0), "y-", 5.0, "z+", 2.5),
            Cluster(f"{sd}elbow", f"{S}FA", (0.0, -4.0, 1.5), "y-", 4.0, "x+", 2.0),
            Cluster(f"{sd}wrist", f"{S}HN", (0.0, -2.0, 0.8), "y-", 1.5, "x+", 1.5, "z", -10.0),
        ]
    known = set(body.names)
    return [c for c in out if c.joint in known]


def cluster_markers(body: Body) -> list:
    """All markers of :func:`clusters`, list of MarkerDef."""
    return [m for c in clusters(body) for m in c.markers()]


def marker_set(body: Body, name: str = "full", offsets: dict | None = None) -> list:
    """The marker set called ``name`` (``'full'``, ``'cluster'``, ``'both'``)."""
    if name == "full":
        return full_markers(body, offsets)
    if name == "cluster":
        return cluster_markers(body)
    if name == "both":
        return full_markers(body, offsets) + cluster_markers(body)
    raise ValueError(f"unknown marker set {name!r}; choose 'full', 'cluster' or 'both'")


def marker_positions(defs, positions: dict, orientations: dict, extra: dict | None = None) -> dict:
    """Positions of rigidly attached markers.

    Parameters
    ----------
    defs : list of MarkerDef
    positions : dict of str to array, shape (F, 3)
        Joint positions.
    orientations : dict of str to array, shape (F, 3, 3)
        Joint frames, columns = axes.
    extra : dict of str to array, shape (3,), optional
        Additional offset per marker in its segment frame (a misplaced marker).

    Returns
    -------
    dict of str to array, shape (F, 3)
    """
    out = {}
    for m in defs:
        off = np.asarray(m.offset, dtype=float)
        if extra and m.name in extra:
            off = off + np.asarray(extra[m.name], dtype=float)
        out[m.name] = positions[m.joint] + orientations[m.joint] @ off
    return out


def corrupt(markers: dict, rng: np.random.Generator, rate: float, *, noise_mm: float = 0.0,
            tissue_mm: float = 0.0, gaps=0, gap_frames=(5, 30), mm_per_unit: float = 25.4) -> dict:
    """Add capture artefacts to marker positions.

    Parameters
    ----------
    markers : dict of str to array, shape (F, 3)
        Clean positions in some unit (``mm_per_unit`` mm each).
    rng : numpy.random.Generator
    rate : float
        Frames per second (the soft-tissue wobble is 0.3 to 2 Hz).
    noise_mm : float
        Standard deviation of white Gaussian noise per coordinate, mm.
    tissue_mm : float
        Peak amplitude of the soft-tissue artefact per coordinate, mm.
    gaps : int or dict
        Number of gaps put at random markers and frames, or ``{name: [(start, stop), ...]}``
        with 0-based frame ranges.
    gap_frames : (int, int)
        Shortest and longest random gap, frames.
    mm_per_unit : float

    Returns
    -------
    dict of str to array, shape (F, 3)
        New arrays; gaps are NaN.
    """
    out = {k: np.array(v, dtype=float, copy=True) for k, v in markers.items()}
    names = list(out)
    F = out[names[0]].shape[0] if names else 0
    t = np.arange(F) / rate
    if tissue_mm > 0:
        for k in names:
            f = rng.uniform(0.3, 2.0, size=(3, 3))
            ph = rng.uniform(0, 2 * np.pi, size=(3, 3))
            a = rng.uniform(0.3, 1.0, size=(3, 3))
            a = a / a.sum(axis=1, keepdims=True)
            wob = (a[..., None] * np.sin(2 * np.pi * f[..., None] * t + ph[..., None])).sum(1)
            out[k] += (tissue_mm / mm_per_unit) * wob.T
    if noise_mm > 0:
        for k in names:
            out[k] += rng.normal(0.0, noise_mm / mm_per_unit, size=(F, 3))
    if isinstance(gaps, dict):
        for k, runs in gaps.items():
            if k not in out:
                raise KeyError(f"gap for unknown marker {k!r}")
            for a, b in runs:
                out[k][a:b] = np.nan
    elif gaps and F:
        lo, hi = gap_frames
        for _ in range(int(gaps)):
            k = names[rng.integers(len(names))]
            n = int(rng.integers(lo, hi + 1))
            a = int(rng.integers(0, max(F - n, 1)))
            out[k][a:a + n] = np.nan
    return out
