"""A processing result as a BVH file (Biovision hierarchy).

The hierarchy comes from the script's ``joint`` lines; each joint's OFFSET is
its constant pass-2 bone vector in the parent's frame
(:func:`mocaptutor.skeleton.bone_offsets`). The root has six channels
(``Xposition Yposition Zposition`` then three rotations), every other joint
three rotations, all in the same order.

Conventions
-----------
- Channel order ``"Zrotation Xrotation Yrotation"`` (``order="ZXY"``) means the
  local rotation is ``Rz(a) · Rx(b) · Ry(c)``: intrinsic ``ZXY`` in
  scipy's terms, the values written in that order.
- Local rotation of a joint = ``R_parentᵀ · R_joint``; of the root = its lab
  orientation. Positions: ``p_child = p_parent + R_parent · offset``.
- BVH expects +Y up. ``up="z"`` says the lab is Z-up (common for C3D) and turns
  it to Y-up with a rotation of -90° about X: lab ``(x, y, z)`` -> BVH
  ``(x, z, -y)``. Offsets do not change (they live in the parent's frame).
- ``scale`` multiplies every length (e.g. 0.1 for mm -> cm).
- Leaf joints get an ``End Site`` that continues their bone: along the
  direction of their own offset (in the rest pose a joint's frame is its
  parent's), a quarter of the bone's length (``end_length`` to change it);
  a leaf with no length of its own points along -Y, the chapter's limb direction.
- Frames where the pose is undefined (a joint singular or NaN) are handled by
  ``fill``: ``"hold"`` repeats the last good frame (the first good frame for
  leading bad ones), ``"interpolate"`` slerps rotations and interpolates the
  root position between the good frames around them, ``"report"`` raises a
  :class:`~mocaptutor.errors.DataError` that lists the frames.
"""
from __future__ import annotations

import numpy as np

from ..errors import DataError
from ..skeleton import bone_offsets, build_tree, good_frames
from .safe import write_text

FILL_POLICIES = ("hold", "interpolate", "report")

#: Lab-to-BVH rotations by the lab's up axis.
UP = {
    "y": np.eye(3),
    "z": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]),
}


def _frames_text(frames) -> str:
    """Frame numbers as compact ranges: ``[3, 4, 5, 9]`` -> ``'3-5, 9'``."""
    frames = sorted(int(f) for f in frames)
    parts = []
    i = 0
    while i < len(frames):
        j = i
        while j + 1 < len(frames) and frames[j + 1] == frames[j] + 1:
            j += 1
        parts.append(str(frames[i]) if i == j else f"{frames[i]}-{frames[j]}")
        i = j + 1
    if len(parts) > 10:
        parts = parts[:10] + [f"... ({len(frames)} frames)"]
    return ", ".join(parts)


def _check_order(order: str) -> str:
    o = str(order).upper()
    if len(o) != 3 or sorted(o) != ["X", "Y", "Z"]:
        raise ValueError(f"BVH rotation order must be a permutation of XYZ, got {order!r}")
    return o


def bvh_motion(result, order="ZXY", scale=1.0, up="y", fill="hold"):
    """The BVH skeleton and motion of a result, as arrays.

    Parameters
    ----------
    result : Result
    order : str
        Rotation channel order for every joint, a permutation of ``XYZ``.
    scale : float
    up : {'y', 'z'}
        The lab's up axis.
    fill : {'hold', 'interpolate', 'report'}

    Returns
    -------
    tree : list of Joint
        Root first.
    offsets : dict of str to ndarray (3,)
        Scaled; the root's is zero.
    root_position : ndarray, shape (F, 3)
        In BVH coordinates, scaled.
    angles : dict of str to ndarray, shape (F, 3)
        Degrees, in ``order``, continuous over time.
    filled : ndarray of int
        Frame indices (0-based) that were filled.
    """
    order = _check_order(order)
    if fill not in FILL_POLICIES:
        raise ValueError(f"fill must be one of {', '.join(FILL_POLICIES)}, got {fill!r}")
    try:
        C = UP[str(up).lower()]
    except KeyError:
        raise ValueError(f"up must be 'y' or 'z', got {up!r}") from None
    try:
        tree = build_tree(result.joints)
        bones = bone_offsets(result)
    except DataError as exc:  # name the script: "the script declares no joints" says which one
        raise DataError(f"{result.script.source}: {exc}") from None
    offsets = {tree[0].name: np.zeros(3)}
    offsets.update({k: b.offset * scale for k, b in bones.items()})

    F = result.trial.n_frames
    ok = np.ones(F, bool)
    for j in tree:
        ok &= good_frames(result, j.name)
    bad = np.flatnonzero(~ok)
    if not ok.any():
        raise DataError("no frame has a defined pose for every joint; nothing to write")
    if len(bad) and fill == "report":
        first = result.trial.first_frame
        raise DataError(
            f"the pose is undefined (singular or missing joint) in {len(bad)} frame(s): "
            f"{_frames_text(bad + first)} (C3D frame numbers); fill them with 'hold' or 'interpolate'"
        )

    rots = {}
    for j in tree:
        R = np.asarray(result.orientation(j.name), float)
        if j.parent is None:
            L = np.einsum("ij,fjk->fik", C, R)
        else:
            Rp = np.asarray(result.orientation(j.parent), float)
            L = np.einsum("fji,fjk->fik", Rp, R)
        rots[j.name] = L
    root = tree[0].name
    pos = np.asarray(result.position(root), float) @ C.T * scale

    good = np.flatnonzero(ok)
    if len(bad):
        # index of the good frame each frame takes in "hold"
        idx = np.maximum.accumulate(np.where(ok, np.arange(F), -1))
        idx[idx < 0] = good[0]
        if fill == "hold":
            pos = pos[idx]
            rots = {k: v[idx] for k, v in rots.items()}
        else:  # interpolate
            t = np.arange(F, dtype=float)
            tb = np.clip(t[bad], good[0], good[-1])
            pos = pos.copy()
            for a in range(3):
                pos[bad, a] = np.interp(tb, good, pos[good, a])
            for k, v in rots.items():
                v = v.copy()
                if len(good) == 1:
                    v[bad] = v[good[0]]
                else:
                    from scipy.spatial.transform import Rotation, Slerp  # here: 0.2 s to import

                    sl = Slerp(good.astype(float), Rotation.from_matrix(v[good]))
                    v[bad] = sl(tb).as_matrix()
                rots[k] = v

    from scipy.spatial.transform import Rotation  # here, not at the top: 0.2 s to import

    angles = {}
    for k, L in rots.items():
        # re-orthonormalise away rounding before the decomposition
        u, _, vt = np.linalg.svd(L)
        L = u @ vt
        a = Rotation.from_matrix(L).as_euler(order, degrees=True)
        angles[k] = np.unwrap(a, period=360.0, axis=0)
    return tree, offsets, pos, angles, bad


def _f(x) -> str:
    s = f"{x:.6f}"
    return "0.000000" if s == "-0.000000" else s


def bvh_text(result, order="ZXY", scale=1.0, up="y", fill="hold", end_length=None) -> str:
    """The BVH file's text; see the module docstring for the conventions.

    Parameters
    ----------
    result, order, scale, up, fill
        As for :func:`write_bvh`.
    end_length : float, optional
        Length of the End Site of leaf joints (scaled units); default a
        quarter of the leaf's bone length.

    Returns
    -------
    str
    """
    order = _check_order(order)
    tree, offsets, pos, angles, _ = bvh_motion(result, order, scale, up, fill)
    nodes = {j.name: j for j in tree}
    rot_channels = " ".join(f"{c}rotation" for c in order)
    lines = ["HIERARCHY"]

    def emit(name, depth):
        ind = "  " * depth
        j = nodes[name]
        kw = "ROOT" if j.parent is None else "JOINT"
        lines.append(f"{ind}{kw} {name}")
        lines.append(f"{ind}{{")
        lines.append(f"{ind}  OFFSET " + " ".join(_f(v) for v in offsets[name]))
        if j.parent is None:
            lines.append(f"{ind}  CHANNELS 6 Xposition Yposition Zposition {rot_channels}")
        else:
            lines.append(f"{ind}  CHANNELS 3 {rot_channels}")
        if not j.children:
            bone = np.asarray(offsets[name], dtype=float)
            norm = float(np.linalg.norm(bone))
            direction = bone / norm if norm > 0 else np.array([0.0, -1.0, 0.0])
            length = end_length if end_length is not None else 0.25 * norm
            lines.append(f"{ind}  End Site")
            lines.append(f"{ind}  {{")
            lines.append(f"{ind}    OFFSET " + " ".join(_f(v) for v in length * direction))
            lines.append(f"{ind}  }}")
        for c in j.children:
            emit(c, depth + 1)
        lines.append(f"{ind}}}")

    emit(tree[0].name, 0)
    F = pos.shape[0]
    lines.append("MOTION")
    lines.append(f"Frames: {F}")
    lines.append(f"Frame Time: {1.0 / result.trial.rate:.8f}")
    cols = [pos] + [angles[j.name] for j in tree]
    table = np.hstack(cols)
    for row in table:
        lines.append(" ".join(_f(v) for v in row))
    return "\n".join(lines) + "\n"


def write_bvh(result, path, order="ZXY", scale=1.0, up="y", fill="hold", end_length=None, inputs=()) -> None:
    """Write a result's skeleton and motion as BVH.

    Parameters
    ----------
    result : Result
        With ``joints`` from the script's ``joint`` lines (exactly one root).
    path : str or os.PathLike
        Written atomically; refused if it is the trial's source or in ``inputs``.
    order : str, default ``'ZXY'``
        Rotation channel order of every joint (``'ZXY'`` -> ``Zrotation
        Xrotation Yrotation``, local rotation ``Rz·Rx·Ry``).
    scale : float, default 1.0
        Multiplies positions and offsets.
    up : {'y', 'z'}, default ``'y'``
        The lab's up axis; ``'z'`` rotates a Z-up lab to BVH's Y-up.
    fill : {'hold', 'interpolate', 'report'}, default ``'hold'``
        What to do in frames where the pose is undefined.
    end_length : float, optional
    inputs : sequence of path, optional

    Raises
    ------
    DataError
        No usable skeleton, or undefined frames with ``fill='report'``.
    """
    text = bvh_text(result, order=order, scale=scale, up=up, fill=fill, end_length=end_length)
    src = getattr(result.trial, "source", None)
    write_text(path, text, inputs=list(inputs) + ([src] if src else []))
