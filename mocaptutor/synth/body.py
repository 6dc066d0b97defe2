"""The synthetic performer's skeleton and its forward kinematics.

The body follows the conventions of section 13.5: right-handed, +Y up, +Z
backwards, +X to the performer's right, lengths in inches. With every joint angle
at zero the skeleton stands in the "Frankenstein" pose: legs and arms hang along
-Y, hips and shoulders lie along X, feet point along -Z, and every joint frame
equals the root frame.

Each joint carries the frame of the segment that leaves it (``rhips`` is the
right thigh, ``rknee`` the right shank, ``rankle`` the right foot), as the
chapter's scripts do. A joint sits at a constant offset in its parent's frame;
its orientation is the parent's orientation times a local rotation
(``R_joint = R_parent @ R_local``), with ``R_local`` given by three Euler angles
in the joint's sequence (default ``'ZXY'``, intrinsic, as in
:mod:`scipy.spatial.transform`). End effectors (toes, fingers, top of head) have
no rotation of their own.

The forward kinematics use :class:`scipy.spatial.transform.Rotation` on purpose:
it is an implementation independent of the processor's own angle code, so the
ground truth it produces is a fair check of that code.

Sign conventions of the anatomical motions (right side; the left side mirrors
z and y):

========================  ============================  =====================
motion                    rotation                      Euler component
========================  ============================  =====================
hip flexion               thigh forward (knee to -Z)    +x
knee flexion              shank backward (foot to +Z)   **-x**
ankle dorsiflexion        toes up (+Y)                  +x
shoulder flexion          arm forward                   +x
elbow flexion             hand forward and up           +x
hip / shoulder abduction  limb out to the side (+X)     +z (left: -z)
hip internal rotation     front of thigh turns medial   +y (left: -y)
forearm pronation         palm turns medial             +y (left: -y)
trunk / neck flexion      upper segment leans forward   -x
========================  ============================  =====================

A right-hand rotation about +x carries -Y towards -Z, so it swings a hanging
limb forward: that is flexion for the hip, shoulder and elbow, but the knee
bends the other way, so knee flexion is a *negative* x angle. Motions are
written in anatomical terms and converted with these signs.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from scipy.spatial.transform import Rotation

from ..skeleton import Joint

__all__ = ["Joint", "Body", "DEFAULT_DIMENSIONS", "forward_kinematics", "Pose"]

#: Default dimensions of the performer, inches. The first three are the chapter's (13.5.2, 13.5.4).
DEFAULT_DIMENSIONS = {
    "hip_width": 6.0,        # hip joint from the root along x (13.5.2: `move rhips 6 0 0`)
    "thigh": 15.0,           # hip to knee (13.5.4: `move rknee 0 -15 0`)
    "shin": 14.0,            # knee to ankle (13.5.4: `move rankle 0 -14 0`)
    "foot": 6.0,             # ankle to toe joint, along -z
    "lumbar": 4.0,           # root to the spine joint, along y
    "torso": 16.0,           # spine joint to the base of the neck, along y
    "shoulder_width": 7.0,   # shoulder joint from the spine axis along x
    "shoulder_height": 14.0,  # shoulder joint above the spine joint
    "upper_arm": 11.0,       # shoulder to elbow
    "forearm": 10.0,         # elbow to wrist
    "hand": 4.0,             # wrist to knuckles
    "head": 9.0,             # base of the neck to the top of the head
}


def _skeleton(d: dict, sequence: str) -> list:
    J = Joint
    s = sequence
    joints = [J("root", None, s, (0.0, 0.0, 0.0), False, "pelvis")]
    for side, sx in (("r", 1.0), ("l", -1.0)):
        name = "right" if side == "r" else "left"
        joints += [
            J(f"{side}hips", "root", s, (sx * d["hip_width"], 0.0, 0.0), False, f"{name} thigh"),
            J(f"{side}knee", f"{side}hips", s, (0.0, -d["thigh"], 0.0), False, f"{name} shank"),
            J(f"{side}ankle", f"{side}knee", s, (0.0, -d["shin"], 0.0), False, f"{name} foot"),
            J(f"{side}toe", f"{side}ankle", s, (0.0, 0.0, -d["foot"]), True, f"{name} toes"),
        ]
    joints += [
        J("spine", "root", s, (0.0, d["lumbar"], 0.0), False, "thorax"),
        J("neck", "spine", s, (0.0, d["torso"], 0.0), False, "head"),
        J("headtop", "neck", s, (0.0, d["head"], 0.0), True, "top of head"),
    ]
    for side, sx in (("r", 1.0), ("l", -1.0)):
        name = "right" if side == "r" else "left"
        joints += [
            J(f"{side}shoulder", "spine", s, (sx * d["shoulder_width"], d["shoulder_height"], 0.0),
              False, f"{name} upper arm"),
            J(f"{side}elbow", f"{side}shoulder", s, (0.0, -d["upper_arm"], 0.0), False,
              f"{name} forearm"),
            J(f"{side}wrist", f"{side}elbow", s, (0.0, -d["forearm"], 0.0), False, f"{name} hand"),
            J(f"{side}finger", f"{side}wrist", s, (0.0, -d["hand"], 0.0), True, f"{name} knuckles"),
        ]
    return joints


@dataclass(frozen=True)
class Body:
    """A skeleton: joints in parent-before-child order and the dimensions they came from.

    Examples
    --------
    >>> body = Body.default()
    >>> body.joint("rknee").offset
    (0.0, -15.0, 0.0)
    >>> body.parent("rankle")
    'rknee'
    """

    joints: tuple
    dimensions: dict = field(default_factory=dict)

    @classmethod
    def default(cls, sequence: str = "ZXY", **dimensions) -> "Body":
        """The standard performer; keyword arguments override :data:`DEFAULT_DIMENSIONS`."""
        unknown = set(dimensions) - set(DEFAULT_DIMENSIONS)
        if unknown:
            raise ValueError(
                f"unknown body dimension(s) {sorted(unknown)}; known: {', '.join(DEFAULT_DIMENSIONS)}"
            )
        d = {**DEFAULT_DIMENSIONS, **{k: float(v) for k, v in dimensions.items()}}
        return cls(tuple(_skeleton(d, sequence)), d)

    def with_sequences(self, sequences: dict) -> "Body":
        """A copy whose joints named in ``sequences`` (name -> Euler sequence) use those sequences."""
        return Body(
            tuple(replace(j, sequence=sequences.get(j.name, j.sequence)) for j in self.joints),
            dict(self.dimensions),
        )

    @property
    def names(self) -> list:
        """Joint names, parents first."""
        return [j.name for j in self.joints]

    @property
    def moving(self) -> list:
        """Names of the joints that have angles (all but the end effectors)."""
        return [j.name for j in self.joints if not j.end]

    def joint(self, name: str) -> Joint:
        for j in self.joints:
            if j.name == name:
                return j
        raise KeyError(f"the body has no joint {name!r}; joints: {', '.join(self.names)}")

    def parent(self, name: str):
        return self.joint(name).parent

    def __contains__(self, name) -> bool:
        return any(j.name == name for j in self.joints)


@dataclass
class Pose:
    """Joint angles over time: the input of :func:`forward_kinematics`.

    Attributes
    ----------
    root_position : array, shape (F, 3)
        Root joint in the lab, inches.
    angles : dict of str to array, shape (F, 3)
        Degrees per joint in the order of that joint's sequence; the root's angles are
        its orientation against the lab. Joints left out are at zero.
    """

    root_position: np.ndarray
    angles: dict

    @property
    def n_frames(self) -> int:
        return int(np.asarray(self.root_position).shape[0])


def _rot(seq: str, deg: np.ndarray) -> np.ndarray:
    return Rotation.from_euler(seq, np.asarray(deg, dtype=float), degrees=True).as_matrix()


def forward_kinematics(body: Body, pose: Pose):
    """Positions and orientations of every joint.

    Parameters
    ----------
    body : Body
    pose : Pose
        ``root_position`` (F, 3) and ``angles`` name -> (F, 3) degrees.

    Returns
    -------
    positions : dict of str to array, shape (F, 3)
        Joint positions in the lab.
    orientations : dict of str to array, shape (F, 3, 3)
        Joint frames in the lab, columns = unit x, y, z axes.

    Notes
    -----
    ``p_child = p_parent + R_parent @ offset_child`` and
    ``R_child = R_parent @ R_local``, with
    ``R_local = Rotation.from_euler(sequence, angles, degrees=True)``.
    """
    p0 = np.asarray(pose.root_position, dtype=float)
    F = p0.shape[0]
    eye = np.broadcast_to(np.eye(3), (F, 3, 3))
    pos, ori = {}, {}
    unknown = set(pose.angles) - set(body.names)
    if unknown:
        raise KeyError(f"pose has angles for joints the body lacks: {sorted(unknown)}")
    for j in body.joints:
        ang = pose.angles.get(j.name)
        if j.end:
            if ang is not None and np.any(np.asarray(ang) != 0):
                raise ValueError(f"{j.name} is an end effector and cannot rotate")
            local = eye
        elif ang is None:
            local = eye
        else:
            a = np.asarray(ang, dtype=float)
            if a.shape != (F, 3):
                raise ValueError(f"angles of {j.name} must have shape ({F}, 3), got {a.shape}")
            local = _rot(j.sequence, a)
        if j.parent is None:
            pos[j.name] = p0.copy()
            ori[j.name] = np.array(local)
        else:
            Rp = ori[j.parent]
            pos[j.name] = pos[j.parent] + Rp @ np.asarray(j.offset, dtype=float)
            ori[j.name] = Rp @ local
    return pos, ori


def local_angles(body: Body, orientations: dict) -> dict:
    """Euler angles of every moving joint relative to its parent (root: against the lab).

    Parameters
    ----------
    body : Body
    orientations : dict of str to array, shape (F, 3, 3)

    Returns
    -------
    dict of str to array, shape (F, 3)
        Degrees in each joint's sequence, unwrapped over time.
    """
    out = {}
    for j in body.joints:
        if j.end:
            continue
        R = orientations[j.name]
        if j.parent is not None:
            R = np.swapaxes(orientations[j.parent], -1, -2) @ R
        a = Rotation.from_matrix(R).as_euler(j.sequence, degrees=True)
        out[j.name] = np.unwrap(a, period=360.0, axis=0)
    return out
