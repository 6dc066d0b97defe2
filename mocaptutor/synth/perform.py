"""A synthetic performance: marker trajectories together with the skeleton that made them.

:func:`perform` drives the body (:mod:`~mocaptutor.synth.body`) with a motion
(:mod:`~mocaptutor.synth.motions`), puts markers on it
(:mod:`~mocaptutor.synth.markers`), corrupts them as capture would, and returns
the trial a processor sees together with the ground truth it should recover:
joint positions, orientations, angles, and the script parameter values that are
right for this performer (section 13.5.6 asks for exactly these).

Example
-------
>>> import mocaptutor as mt
>>> perf = mt.synth.perform("walk", seconds=1.0, rate=60.0, seed=1)
>>> perf.trial.n_frames, perf.trial.units
(60, 'in')
>>> perf.truth.params["thigh"], perf.truth.angles("rknee").shape
(15.0, (60, 3))
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from ..limits import check_memory
from ..skeleton import Joint
from ..trial import Trial, normalize_units, unit_scale
from .anthropometry import random_performer
from .body import Body, Pose, forward_kinematics, local_angles
from .markers import MARKER_OFFSETS, corrupt, marker_positions, marker_set
from .motions import DEFAULT_SECONDS, make_pose

__all__ = ["Truth", "Performance", "perform", "true_params", "save", "load",
           "JOINT_SUFFIX", "ANGLE_SUFFIX"]

#: Point label suffix of a true joint position in a C3D file (``rkneeJC``).
JOINT_SUFFIX = "JC"
#: Point label suffix of true joint angles in a C3D file (``rkneeAngles``, listed in POINT:ANGLES).
ANGLE_SUFFIX = "Angles"
#: Mis-placement used when a marker is only named: 20 mm forward in its segment's frame.
DEFAULT_MISPLACEMENT_MM = (0.0, 0.0, -20.0)


def true_params(body: Body, offsets: dict | None = None) -> dict:
    """The script parameter values that are right for ``body`` and the marker placement.

    Returns
    -------
    dict of str to float
        Body dimensions (``hip_width``, ``thigh``, ``shin``, ...; inches) and marker
        offsets (``knee_offset``, ``ankle_offset``, ``root_tilt`` in degrees, ...),
        under the names the scripts in ``data/scripts`` use.
    """
    out = dict(body.dimensions)
    out.update({k: float(v) for k, v in {**MARKER_OFFSETS, **(offsets or {})}.items()})
    return out


@dataclass
class Truth:
    """The ground truth of a synthetic performance.

    Attributes
    ----------
    joints : list of Joint
        Parents before children.
    params : dict of str to float
        Right script parameter values (lengths in inches, whatever ``units`` is).
    units : str
        Length unit of ``positions`` and ``markers`` (the trial's).
    rate : float
    positions : dict of str to array, shape (F, 3)
    orientations : dict of str to array, shape (F, 3, 3)
        Columns = unit x, y, z axes in lab coordinates.
    joint_angles : dict of str to array, shape (F, 3)
        Degrees in the joint's sequence, relative to the parent (root: against the lab).
    markers : dict of str to array, shape (F, 3)
        Noise-free marker positions (before any corruption, after mis-placement).
    """

    joints: list
    params: dict
    units: str
    rate: float
    positions: dict
    orientations: dict
    joint_angles: dict
    markers: dict = field(default_factory=dict)

    @property
    def names(self) -> list:
        return [j.name for j in self.joints]

    @property
    def n_frames(self) -> int:
        return next(iter(self.positions.values())).shape[0]

    def joint(self, name: str) -> Joint:
        for j in self.joints:
            if j.name == name:
                return j
        raise KeyError(f"the truth has no joint {name!r}; joints: {', '.join(self.names)}")

    def angles(self, joint: str, sequence: str | None = None) -> np.ndarray:
        """True angles of ``joint``, degrees, shape (F, 3), in the joint's sequence (or ``sequence``).

        End effectors have no rotation of their own: their angles are zero.
        """
        j = self.joint(joint)
        if sequence is None or sequence == j.sequence:
            if j.end:
                return np.zeros((self.n_frames, 3))
            return self.joint_angles[joint]
        R = self.orientations[joint]
        if j.parent is not None:
            R = np.swapaxes(self.orientations[j.parent], -1, -2) @ R
        return np.unwrap(Rotation.from_matrix(R).as_euler(sequence, degrees=True), period=360.0, axis=0)

    def position(self, joint: str) -> np.ndarray:
        """True position of ``joint`` in the lab, shape (F, 3), in ``units``."""
        self.joint(joint)
        return self.positions[joint]

    def orientation(self, joint: str) -> np.ndarray:
        """True frame of ``joint``, shape (F, 3, 3), columns = axes."""
        self.joint(joint)
        return self.orientations[joint]

    def to_units(self, units: str) -> "Truth":
        units = normalize_units(units)
        if units == self.units:
            return self
        s = unit_scale(self.units, units)
        return Truth(self.joints, dict(self.params), units, self.rate,
                     {k: v * s for k, v in self.positions.items()}, self.orientations,
                     self.joint_angles, {k: v * s for k, v in self.markers.items()})


@dataclass
class Performance:
    """A synthetic trial and its truth.

    Attributes
    ----------
    trial : mocaptutor.Trial
        What the capture system would deliver (possibly noisy, with gaps).
    truth : Truth
    settings : dict
        The arguments of :func:`perform` that made it (JSON-able).
    """

    trial: Trial
    truth: Truth
    settings: dict = field(default_factory=dict)

    def save(self, path) -> None:
        """Write trial and truth to a C3D file (see :func:`save`)."""
        save(self, path)

    def __repr__(self) -> str:
        s = self.settings
        return (f"Performance({s.get('motion')!r}, {self.trial.n_frames} frames at {self.trial.rate:g} Hz, "
                f"{len(self.trial.markers)} markers, noise {s.get('noise_mm', 0)} mm, seed {s.get('seed')})")


def _misplacement(misplace) -> dict:
    if misplace is None:
        return {}
    if isinstance(misplace, str):
        misplace = [misplace]
    if isinstance(misplace, dict):
        return {k: np.asarray(v, dtype=float) for k, v in misplace.items()}
    return {k: np.asarray(DEFAULT_MISPLACEMENT_MM, dtype=float) for k in misplace}


#: Bytes a synthetic trial needs per frame while it is made and saved (measured: about 14 kB
#: to make one with the full marker set, as much again to write it).
SYNTH_BYTES_PER_FRAME = 32 * 1024


def perform(motion: str = "walk", seconds: float | None = None, rate: float = 120.0, *,
            noise_mm: float = 0.0, tissue_mm: float = 0.0, gaps=0, gap_frames=(5, 30),
            misplace=None, markers: str = "full", seed: int = 0, body: Body | None = None,
            proportions: str = "book", units: str = "in", options: dict | None = None) -> Performance:
    """Make a synthetic performance with ground truth.

    Parameters
    ----------
    motion : str
        One of :data:`mocaptutor.synth.motions.MOTIONS`.
    seconds : float, optional
        Duration (the motion's default otherwise).
    rate : float
        Frames per second.
    noise_mm : float
        White Gaussian noise, standard deviation per coordinate, mm.
    tissue_mm : float
        Soft-tissue artefact, peak amplitude per coordinate, mm.
    gaps : int or dict
        Random gaps (how many) or ``{marker: [(start, stop), ...]}`` (frames, 0-based).
    gap_frames : (int, int)
        Length range of random gaps.
    misplace : str, list of str or dict, optional
        Markers stuck in the wrong place: ``{name: (x, y, z) mm in its segment's frame}``;
        a bare name is moved 20 mm forward. The truth keeps the *intended* parameters.
    markers : {'full', 'cluster', 'both'}
        Marker set (see :mod:`mocaptutor.synth.markers`).
    seed : int
        Seeds the motion's variations and, independently, the corruption and (with
        ``proportions="random"``) the body.
    body : Body, optional
        The default performer otherwise.
    proportions : {'book', 'random'}
        ``'book'``: ``body`` or the book's performer (thigh 15 in, shin 14 in, ...).
        ``'random'``: a body drawn from ``seed`` within human ranges: stature 152-187 cm
        (ANSUR II, 5th percentile women to 95th percentile men), each dimension Winter's
        fraction of stature (*Biomechanics and Motor Control of Human Movement*, Fig. 4.1)
        within +/- 5 %, and its hip, knee, ankle and lower-back markers placed to match; see
        :mod:`mocaptutor.synth.anthropometry` for the tables. The truth's ``params`` hold
        its dimensions and offsets, so every performer has its own right answers.
    units : str
        Units of the trial and of the truth's positions.
    options : dict, optional
        Keyword arguments of the motion function (e.g. ``{"speed": 40}`` for walk).

    Returns
    -------
    Performance
    """
    motion_ss, noise_ss, body_ss = np.random.SeedSequence(int(seed)).spawn(3)
    offsets = None
    if proportions == "random":
        if body is not None:
            raise ValueError("give either body= or proportions='random', not both")
        dims, offsets = random_performer(body_ss)
        body = Body.default(**dims)
    elif proportions != "book":
        raise ValueError(f"proportions must be 'book' or 'random', not {proportions!r}")
    body = body or Body.default()
    units = normalize_units(units)
    if seconds is None:
        seconds = DEFAULT_SECONDS.get(motion, 2.0)
    for name, v in (("seconds", seconds), ("rate", rate)):
        if not (np.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a positive finite number, got {v!r}")
    for name, v in (("noise_mm", noise_mm), ("tissue_mm", tissue_mm)):
        if not (np.isfinite(v) and v >= 0):
            raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")
    if int(seed) < 0:
        raise ValueError(f"seed must be >= 0, got {seed!r}")
    F = max(int(round(seconds * rate)), 1)
    check_memory(F * SYNTH_BYTES_PER_FRAME, f"a synthetic trial of {F} frames ({seconds:g} s at {rate:g} Hz)",
                 "ask for fewer seconds or a lower rate")
    t = np.arange(F) / float(rate)
    pose = make_pose(motion, t, np.random.default_rng(motion_ss), body, **(options or {}))
    # motions give ZXY angles; the body's joints may use other sequences
    angles_zxy = {}
    for j in body.joints:
        if not j.end:
            a = pose.angles.get(j.name)
            angles_zxy[j.name] = np.zeros((F, 3)) if a is None else np.asarray(a, dtype=float)
    pose = Pose(pose.root_position, {
        name: a if body.joint(name).sequence == "ZXY"
        else Rotation.from_euler("ZXY", a, degrees=True).as_euler(body.joint(name).sequence, degrees=True)
        for name, a in angles_zxy.items()})
    pos, ori = forward_kinematics(body, pose)
    ang = local_angles(body, ori)
    if all(j.sequence == "ZXY" for j in body.joints):
        # the motion's own numbers, exactly (they equal the decomposition within round-off)
        ang = {k: angles_zxy[k] for k in ang}
    defs = marker_set(body, markers, offsets)
    extra = {k: v / 25.4 for k, v in _misplacement(misplace).items()}
    unknown = set(extra) - {m.name for m in defs}
    if unknown:
        raise KeyError(f"cannot misplace unknown marker(s) {sorted(unknown)}")
    clean = marker_positions(defs, pos, ori, extra)
    noisy = corrupt(clean, np.random.default_rng(noise_ss), rate, noise_mm=noise_mm, tissue_mm=tissue_mm,
                    gaps=gaps, gap_frames=gap_frames, mm_per_unit=25.4)
    s = unit_scale("in", units)
    trial = Trial.from_arrays({k: v * s for k, v in noisy.items()}, rate=rate, units=units)
    truth = Truth(
        joints=[Joint(j.name, j.parent, j.sequence, end=j.end) for j in body.joints],
        params=true_params(body, offsets),
        units="in",
        rate=float(rate),
        positions=pos,
        orientations=ori,
        joint_angles=ang,
        markers=clean,
    ).to_units(units)
    settings = {
        "motion": motion, "seconds": float(seconds), "rate": float(rate), "noise_mm": float(noise_mm),
        "tissue_mm": float(tissue_mm),
        "gaps": gaps if isinstance(gaps, int) else {k: [list(r) for r in v] for k, v in gaps.items()},
        "gap_frames": list(gap_frames),
        "misplace": {k: v.tolist() for k, v in _misplacement(misplace).items()},
        "markers": markers, "seed": int(seed), "units": units, "options": dict(options or {}),
        "dimensions": dict(body.dimensions),
    }
    if proportions != "book":  # files made before random performers keep their settings
        settings["proportions"] = proportions
        settings["offsets"] = dict(offsets)
    return Performance(trial, truth, settings)


# --------------------------------------------------------------------------- C3D files

_GROUP = "SYNTH"
_CHUNK = 200  # C3D strings are at most 255 characters


def _chunks(text: str) -> list:
    return [text[i:i + _CHUNK] for i in range(0, len(text), _CHUNK)] or [" "]


def save(perf: Performance, path) -> None:
    """Write a performance to a C3D file.

    Markers are points in mm (as capture systems store them). The truth is stored
    the way Vicon stores model outputs: every joint position as a point
    ``<joint>JC`` (mm) and every joint's angles as a point ``<joint>Angles``
    (degrees) listed in POINT:ANGLES. The group ``SYNTH`` holds the skeleton
    (JOINTS, PARENTS, SEQUENCES, ENDS), the true parameters (PARAM_NAMES,
    PARAM_VALUES, and exactly as JSON in PARAMS_JSON) and the settings as JSON (SETTINGS, in pieces of 200
    characters). Data are 4-byte floats: :func:`load` gives everything back
    within float32 precision.

    Parameters
    ----------
    perf : Performance
    path : str or os.PathLike
    """
    from ..io import c3d as io

    trial = perf.trial.to_units("mm")
    truth = perf.truth.to_units("mm")
    points = dict(trial.markers)
    descriptions = {}
    joint_labels, angle_labels = [], []
    for j in truth.joints:
        lab = j.name + JOINT_SUFFIX
        points[lab] = truth.positions[j.name]
        descriptions[lab] = f"true position of {j.name}"
        joint_labels.append(lab)
    for j in truth.joints:
        if j.end:
            continue
        lab = j.name + ANGLE_SUFFIX
        points[lab] = truth.angles(j.name)
        descriptions[lab] = f"true {j.sequence} angles of {j.name}"
        angle_labels.append(lab)
    clash = set(trial.markers) & (set(joint_labels) | set(angle_labels))
    if clash:
        raise ValueError(f"marker names clash with truth labels: {sorted(clash)}")
    c = io.ezc3d_from_points(points, trial.rate, "mm", trial.first_frame, angle_labels=angle_labels,
                              descriptions=descriptions)
    names = list(truth.params)
    io.set_param(c, _GROUP, "JOINTS", [j.name for j in truth.joints])
    io.set_param(c, _GROUP, "PARENTS", [j.parent or " " for j in truth.joints])
    io.set_param(c, _GROUP, "SEQUENCES", [j.sequence for j in truth.joints])
    io.set_param(c, _GROUP, "ENDS", [int(j.end) for j in truth.joints])
    io.set_param(c, _GROUP, "JOINT_POINTS", joint_labels)
    io.set_param(c, _GROUP, "PARAM_NAMES", names)
    io.set_param(c, _GROUP, "PARAM_VALUES", [float(truth.params[k]) for k in names])
    io.set_param(c, _GROUP, "PARAMS_JSON", _chunks(json.dumps(truth.params, sort_keys=True)))
    io.set_param(c, _GROUP, "SETTINGS", _chunks(json.dumps(perf.settings, sort_keys=True)))
    io.write_ezc3d(c, path)


def load(path, units: str = "in") -> Performance:
    """Read a file written by :func:`save`.

    Parameters
    ----------
    path : str or os.PathLike
    units : str
        Units of the returned trial and truth positions.

    Returns
    -------
    Performance
        Orientations are rebuilt from the stored angles along the skeleton.
    """
    import ezc3d

    from ..io.c3d import read_c3d

    path = os.fspath(path)
    trial = read_c3d(path)
    c = ezc3d.c3d(path)
    grp = c["parameters"].get(_GROUP)
    if grp is None:
        from ..errors import DataError

        raise DataError(f"{path}: no {_GROUP} group; not a file written by mocaptutor.synth.save")

    def strings(key):
        return [str(s).strip() for s in grp[key]["value"]]

    names = strings("JOINTS")
    parents = [p or None for p in strings("PARENTS")]
    seqs = strings("SEQUENCES")
    ends = [bool(int(e)) for e in np.asarray(grp["ENDS"]["value"]).reshape(-1)]
    joints = [Joint(n, p, s, end=e) for n, p, s, e in zip(names, parents, seqs, ends)]
    pnames = strings("PARAM_NAMES")
    pvals = np.asarray(grp["PARAM_VALUES"]["value"], dtype=float).reshape(-1)
    params = dict(zip(pnames, (float(v) for v in pvals)))
    if "PARAMS_JSON" in grp:  # exact values (PARAM_VALUES are 4-byte floats)
        exact = json.loads("".join(str(s) for s in grp["PARAMS_JSON"]["value"]))
        params = {k: float(exact.get(k, v)) for k, v in params.items()}
    settings = json.loads("".join(str(s) for s in grp["SETTINGS"]["value"]).strip() or "{}")

    markers = dict(trial.markers)
    positions = {j.name: markers.pop(j.name + JOINT_SUFFIX) for j in joints}
    joint_angles, orientations = {}, {}
    F = trial.n_frames
    for j in joints:
        if j.end:
            orientations[j.name] = orientations[j.parent]
            continue
        a = np.asarray(trial.outputs[j.name + ANGLE_SUFFIX], dtype=float)
        joint_angles[j.name] = a
        local = Rotation.from_euler(j.sequence, a, degrees=True).as_matrix().reshape(F, 3, 3)
        orientations[j.name] = local if j.parent is None else orientations[j.parent] @ local
    outputs = {k: v for k, v in trial.outputs.items() if not k.endswith(ANGLE_SUFFIX)
               or k[: -len(ANGLE_SUFFIX)] not in names}
    tr = Trial(markers=markers, rate=trial.rate, units=trial.units, first_frame=trial.first_frame,
               subject=trial.subject, outputs=outputs, events=trial.events, source=path)
    truth = Truth(joints, params, trial.units, trial.rate, positions, orientations, joint_angles)
    return Performance(tr.to_units(units), truth.to_units(units), settings)
