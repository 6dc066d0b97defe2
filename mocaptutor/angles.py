"""From frames to joint angles (phase 2, section 13.5.5).

Once every bone has a frame, what remains is to express it in the target
representation. Without a hierarchy each frame is taken against the lab. With a
hierarchy each frame is first expressed relative to its parent,
``R_local = R_parent.T @ R_child`` (the chapter's "premultiply by the inverse of
the parent"), and then factored into three Euler/Cardan angles.

Sequences follow scipy.spatial.transform: upper-case letters are intrinsic
(``'ZXY'``: about z, then the new x, then the newer y; R = Rz Rx Ry), lower-case
are extrinsic (``'zxy'``: about the fixed z, x, y in turn; R = Ry Rx Rz). All 12
sequences work: six Cardan/Tait-Bryan (three different letters) and six proper
Euler (first letter = last letter).

Near gimbal lock (the middle angle at ±90° for Cardan, 0° or 180° for proper
Euler) the first and third angles are not separately defined; such frames are
flagged, and where they cannot be told apart at all the third angle is set to
zero; nothing raises. Over time the angles are
made continuous (no jumps of 360°).
"""
from __future__ import annotations

import numpy as np

from .frames import matrix_from_axis_angle
from .tokens import check_sequence  # noqa: F401  (re-exported)

__all__ = [
    "SEQUENCES",
    "check_sequence",
    "matrix_from_euler",
    "euler_from_matrix",
    "relative_orientation",
    "unwrap_degrees",
    "joint_angles",
    "angle_difference",
]

#: Every valid sequence, intrinsic (upper case) and extrinsic (lower case).
SEQUENCES = tuple(
    s
    for base in ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ")
    for s in (base, base.lower())
)

#: Gimbal-lock threshold: |cos(middle)| (Cardan) or |sin(middle)| (proper Euler) below this is flagged.
GIMBAL_TOL = 1e-6
# below this the first and third angles cannot be told apart in float64: c is set to 0
_LOCKED = 1e-10


def matrix_from_euler(seq: str, angles) -> np.ndarray:
    """Rotation matrices from Euler angles.

    Parameters
    ----------
    seq : str
        e.g. ``'ZXY'`` (intrinsic) or ``'zxy'`` (extrinsic).
    angles : array, shape (3,) or (F, 3)
        Degrees, in the order of the letters.

    Returns
    -------
    R : array, shape (3, 3) or (F, 3, 3)
    """
    check_sequence(seq)
    a = np.asarray(angles, dtype=float)
    axes = ["XYZ".index(c) for c in seq.upper()]
    M = [matrix_from_axis_angle(ax, a[..., n]) for n, ax in enumerate(axes)]
    if seq.isupper():
        return M[0] @ M[1] @ M[2]
    return M[2] @ M[1] @ M[0]


def euler_from_matrix(R: np.ndarray, seq: str, continuous: bool = True):
    """Euler angles of rotation matrices (the inverse of :func:`matrix_from_euler`).

    Parameters
    ----------
    R : array, shape (3, 3) or (F, 3, 3)
        Orthonormal, det +1. NaN frames give NaN angles.
    seq : str
        One of :data:`SEQUENCES`.
    continuous : bool
        Remove 360-degree jumps between consecutive frames (axis 0 is time).

    Returns
    -------
    angles : array, shape (3,) or (F, 3)
        Degrees. The middle angle is in [-90, 90] (Cardan) or [0, 180] (proper
        Euler) before the continuity step.
    gimbal : bool array, shape () or (F,)
        Frames near gimbal lock (the third angle is 0 where fully locked).
    """
    check_sequence(seq)
    R = np.asarray(R, dtype=float)
    single = R.ndim == 2
    R = R.reshape(-1, 3, 3)
    if seq.isupper():
        ang, gimbal = _intrinsic(R, seq)
    else:
        # extrinsic abc == intrinsic CBA with the angles reversed
        ang, gimbal = _intrinsic(R, seq[::-1].upper())
        ang = ang[:, ::-1]
    ang = np.degrees(ang)
    if continuous and not single:
        ang = unwrap_degrees(ang)
    if single:
        return ang[0], gimbal[0]
    return ang, gimbal


def _intrinsic(R: np.ndarray, seq: str):
    """Angles (radians) of R = R_i(a) R_j(b) R_k(c) for an upper-case sequence."""
    i, j, k3 = ("XYZ".index(c) for c in seq)
    eps = 1.0 if (j - i) % 3 == 1 else -1.0  # parity of the axes (i, j, k)
    with np.errstate(invalid="ignore"):
        if i != k3:  # Cardan / Tait-Bryan: three different axes
            k = k3
            # atan2 rather than asin keeps the middle angle accurate near +-90 degrees
            off = np.sqrt(R[:, i, i] ** 2 + R[:, i, j] ** 2)  # |cos b|
            b = np.arctan2(eps * R[:, i, k], off)
            a = np.arctan2(-eps * R[:, j, k], R[:, k, k])
            c = np.arctan2(-eps * R[:, i, j], R[:, i, i])
        else:  # proper Euler: first axis = third axis
            k = 3 - i - j
            off = np.sqrt(R[:, i, j] ** 2 + R[:, i, k] ** 2)  # |sin b|
            b = np.arctan2(off, R[:, i, i])
            a = np.arctan2(R[:, j, i], -eps * R[:, k, i])
            c = np.arctan2(R[:, i, j], eps * R[:, i, k])
        gimbal = off < GIMBAL_TOL
        locked = off < _LOCKED
        if locked.any():
            # a and c are tied: put the whole turn into a, c = 0 (for proper Euler, b = 0 gives
            # R = R_i(a + c) and b = pi gives R = R_i(a - c) R_j(pi); the same entries tell a)
            a[locked] = np.arctan2(eps * R[locked, k, j], R[locked, j, j])
            c[locked] = 0.0
    gimbal = gimbal & np.isfinite(b)
    return np.stack([a, b, c], axis=1), gimbal


def unwrap_degrees(angles: np.ndarray) -> np.ndarray:
    """Remove 360-degree jumps along axis 0, skipping over NaN frames.

    Parameters
    ----------
    angles : array, shape (F,) or (F, n)

    Returns
    -------
    array of the same shape
    """
    a = np.array(angles, dtype=float, copy=True)
    cols = a.reshape(a.shape[0], -1)
    for n in range(cols.shape[1]):
        col = cols[:, n]
        ok = np.isfinite(col)
        if ok.all():
            col[:] = _unwrap(col)
        elif ok.sum() > 1:
            col[ok] = _unwrap(col[ok])
    return a


def _unwrap(col):
    """Add the multiple of 360 to each sample that brings it nearest to the one before."""
    turns = np.round(np.diff(col) / 360.0)
    np.cumsum(turns, out=turns)
    out = col.copy()
    out[1:] -= 360.0 * turns
    return out


def relative_orientation(R_parent: np.ndarray, R_child: np.ndarray) -> np.ndarray:
    """R_parentᵀ R_child: the child's frame in its parent's coordinates.

    Parameters
    ----------
    R_parent, R_child : array, shape (F, 3, 3)

    Returns
    -------
    array, shape (F, 3, 3)
    """
    # written as a sum over the shared index: fast for column-major stacks, where matmul is not
    return np.einsum("...ji,...jk->...ik", R_parent, R_child)


def joint_angles(R_child, seq: str = "ZXY", R_parent=None, continuous: bool = True):
    """Angles of a joint relative to its parent, or against the lab when there is none.

    Parameters
    ----------
    R_child : array, shape (F, 3, 3)
    seq : str
    R_parent : array, shape (F, 3, 3), optional

    Returns
    -------
    angles : array, shape (F, 3), degrees
    gimbal : bool array, shape (F,)
    """
    R = R_child if R_parent is None else relative_orientation(R_parent, R_child)
    return euler_from_matrix(R, seq, continuous=continuous)


def angle_difference(a, b) -> np.ndarray:
    """Difference ``a - b`` of angles in degrees, folded into (-180, 180].

    Angles that differ by whole turns describe the same rotation, so an angle
    and its reference (the ground truth, another program's output) are best
    compared through the shortest signed turn from one to the other: 350 and
    -10 degrees differ by 0, 179 and -179 by -2.

    Parameters
    ----------
    a, b : array_like of float, degrees
        Any shapes that broadcast together, e.g. (F, 3) angle series, (F,)
        one component, or a scalar.

    Returns
    -------
    ndarray of float, the broadcast shape of ``a`` and ``b``
        Degrees in (-180, 180]. NaN wherever ``a`` or ``b`` is NaN (or not finite).

    Examples
    --------
    >>> angle_difference([350.0, 179.0, 10.0], [-10.0, -179.0, np.nan]).tolist()
    [0.0, -2.0, nan]
    >>> float(angle_difference(-90.0, 90.0))
    180.0
    """
    d = np.subtract(a, b, dtype=float)
    with np.errstate(invalid="ignore"):  # infinities become NaN, quietly
        # (180 - d) mod 360 lies in [0, 360): 180 minus it is in (-180, 180]
        out = 180.0 - np.mod(180.0 - d, 360.0)
        # the mod of a tiny negative number can round up to 360 itself
        out = np.where(out <= -180.0, 180.0, out)
    return out if out.ndim else out[()]
