"""A small reader for Acclaim skeleton (ASF) and motion (AMC) files, as the CMU database ships them.

An ASF file describes a skeleton: for every bone its rest direction (in world axes), length,
the ``axis`` of its local frame (three Euler angles in degrees, usually ``XYZ``) and its degrees
of freedom. An AMC file gives, frame by frame, the values of those degrees of freedom (degrees
when the ASF says ``:DEGREES``). Rotations follow the usual Acclaim reading: a bone's motion
matrix M (from its dof values) is applied in its local frame C, so the bone turns by
C M C^-1 relative to its parent, and an ``XYZ`` Euler triple means Rz Ry Rx acting on column
vectors (x first).

Only what comparisons need: parsing, forward kinematics for joint positions in the ASF's
length unit (``:units length L`` means one unit is 1/L inches), and :func:`read_cmu`, which
puts a CMU skeleton's joints in the axes and millimetres of the trial's C3D file.
"""
from __future__ import annotations

import numpy as np

__all__ = ["read_asf", "read_amc", "forward_kinematics", "euler", "read_cmu", "AMC_TO_C3D"]

#: CMU's AMC axes (x = performer's left, y up, z forward) to the C3D file's (X forward, Y left, Z up).
AMC_TO_C3D = np.array([[0, 0, 1], [1, 0, 0], [0, 1, 0]], dtype=float)


def _rot(axis, deg):
    a = np.radians(np.asarray(deg, dtype=float))
    c, s = np.cos(a), np.sin(a)
    one, zero = np.ones_like(a), np.zeros_like(a)
    if axis == "x":
        m = [[one, zero, zero], [zero, c, -s], [zero, s, c]]
    elif axis == "y":
        m = [[c, zero, s], [zero, one, zero], [-s, zero, c]]
    else:
        m = [[c, -s, zero], [s, c, zero], [zero, zero, one]]
    return np.moveaxis(np.array(m), (0, 1), (-2, -1))


def euler(order, values):
    """Rotation for Euler angles (degrees) applied in ``order`` (e.g. 'XYZ': x first)."""
    values = np.asarray(values, dtype=float)
    R = np.broadcast_to(np.eye(3), values.shape[:-1] + (3, 3)).copy()
    for k, ax in enumerate(order.lower()):
        R = _rot(ax, values[..., k]) @ R
    return R


class Bone:
    def __init__(self):
        self.name = ""
        self.direction = np.zeros(3)
        self.length = 0.0
        self.axis = np.zeros(3)
        self.axis_order = "XYZ"
        self.dof = []
        self.parent = None


def read_asf(path):
    """Returns (bones dict name -> Bone, info dict with 'length', 'angle', 'root_order')."""
    lines = [ln.split("#")[0].strip() for ln in open(path, encoding="latin-1")]
    info = {"length": 1.0, "angle": "deg", "root_order": ["TX", "TY", "TZ", "RX", "RY", "RZ"],
            "root_axis": "XYZ"}
    bones = {"root": Bone()}
    bones["root"].name = "root"
    section, bone = None, None
    for ln in lines:
        if not ln:
            continue
        if ln.startswith(":"):
            section = ln.split()[0][1:]
            continue
        words = ln.split()
        if section == "units" and words[0] in ("length", "angle"):
            info[words[0]] = float(words[1]) if words[0] == "length" else words[1]
        elif section == "root":
            if words[0] == "order":
                info["root_order"] = [w.upper() for w in words[1:]]
            elif words[0] == "axis":
                info["root_axis"] = words[1].upper()
        elif section == "bonedata":
            if words[0] == "begin":
                bone = Bone()
            elif words[0] == "end":
                bones[bone.name] = bone
            elif words[0] == "name":
                bone.name = words[1]
            elif words[0] == "direction":
                bone.direction = np.array([float(w) for w in words[1:4]])
            elif words[0] == "length":
                bone.length = float(words[1])
            elif words[0] == "axis":
                bone.axis = np.array([float(w) for w in words[1:4]])
                bone.axis_order = words[4].upper() if len(words) > 4 else "XYZ"
            elif words[0] == "dof":
                bone.dof = [w.lower() for w in words[1:]]
        elif section == "hierarchy":
            if words[0] in ("begin", "end"):
                continue
            for child in words[1:]:
                bones[child].parent = words[0]
    return bones, info


def read_amc(path, bones):
    """Returns (frame numbers (F,) int, dict bone -> (F, n_dof) float in file order).

    The root has six values in the ASF's root order.
    """
    frames, rows, current = [], [], None
    for ln in open(path, encoding="latin-1"):
        ln = ln.strip()
        if not ln or ln.startswith("#") or ln.startswith(":"):
            continue
        words = ln.split()
        if len(words) == 1 and words[0].isdigit():
            frames.append(int(words[0]))
            current = {}
            rows.append(current)
            continue
        current[words[0]] = [float(w) for w in words[1:]]
    names = rows[0].keys()
    data = {n: np.array([r[n] for r in rows]) for n in names}
    return np.array(frames), data


def forward_kinematics(bones, info, motion):
    """Joint positions (end of each bone, the root's origin for 'root'), dict name -> (F, 3).

    Positions are in the ASF's length unit; multiply by 25.4 / info['length'] for mm.
    Also returns the world rotation of every bone, dict name -> (F, 3, 3).
    """
    root = motion["root"]
    order = info["root_order"]
    trans = np.stack([root[:, order.index(a)] for a in ("TX", "TY", "TZ")], axis=1)
    rot_names = [a for a in order if a.startswith("R")]
    rot_vals = np.stack([root[:, order.index(a)] for a in rot_names], axis=1)
    pos = {"root": trans}
    Rw = {"root": euler("".join(a[1] for a in rot_names), rot_vals)}
    F = len(trans)
    children = {}
    for b in bones.values():
        if b.parent is not None:
            children.setdefault(b.parent, []).append(b.name)
    stack = list(children.get("root", []))
    while stack:
        name = stack.pop()
        b = bones[name]
        C = euler(b.axis_order, b.axis)
        vals = np.zeros((F, 3))
        if b.dof and name in motion:
            for k, d in enumerate(b.dof):
                vals[:, "xyz".index(d[1])] = motion[name][:, k]
        M = euler("XYZ", vals)
        Rw[name] = Rw[b.parent] @ C @ M @ C.T
        pos[name] = pos[b.parent] + b.length * np.einsum("fij,j->fi", Rw[name], b.direction)
        stack.extend(children.get(name, []))
    return pos, Rw


def read_cmu(asf, amc):
    """A CMU skeleton and motion in the C3D file's axes and millimetres.

    Parameters
    ----------
    asf, amc : path
        The subject's skeleton and the trial's motion.

    Returns
    -------
    dict
        ``frames`` (F,) AMC frame numbers (from 1; AMC frame k is C3D frame k - 1 of the
        trial), ``motion`` (bone -> (F, n_dof) degrees), ``joints`` (bone -> (F, 3) mm, the
        end of each bone) and ``rotations`` (bone -> (F, 3, 3) in C3D axes).
    """
    bones, info = read_asf(asf)
    frames, motion = read_amc(amc, bones)
    pos, Rw = forward_kinematics(bones, info, motion)
    mm = 25.4 / info["length"]
    joints = {k: mm * v @ AMC_TO_C3D.T for k, v in pos.items()}
    rotations = {k: AMC_TO_C3D @ v for k, v in Rw.items()}
    return {"frames": frames, "motion": motion, "joints": joints, "rotations": rotations}
