"""Forward kinematics of the fitted skeleton, one frame, with its analytic Jacobian.

The skeleton is the script's: a tree of joints (``joint`` lines), each at a constant
offset in its parent's frame (the pass-2 bone vector, :func:`mocaptutor.skeleton.bone_offsets`),
each turned relative to its parent by three Euler angles in the joint's own sequence
(``R_joint = R_parent · L(angles)``, section 13.5.5 read backwards). Markers ride on
segments at constant offsets: ``x_m = p_s + R_s · o_m``.

The Jacobian needs no differencing. Changing one angle of joint k turns everything
below k about one axis through ``p_k``; with ``a`` that axis in the lab, every marker
downstream moves by ``a × (x_m − p_k)`` per radian. The axes of the three angles are
the joint's parent axes carried through the rotations that come before each angle in
the sequence: for an intrinsic ``ABC`` they are ``R_parent e_A``, ``R_parent R_A e_B``,
``R_parent R_A R_B e_C``; for an extrinsic ``abc`` (``L = R_c R_b R_a``) the angle of
``c`` turns about ``R_parent e_c``, that of ``b`` about ``R_parent R_c e_b``, and so on.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Chain", "elementary", "local_rotation"]


def elementary(axis: int, angle: float) -> np.ndarray:
    """Right-hand rotation by ``angle`` radians about lab axis ``axis`` (0, 1, 2), shape (3, 3)."""
    c, s = np.cos(angle), np.sin(angle)
    R = np.eye(3)
    i, j = (axis + 1) % 3, (axis + 2) % 3
    R[i, i] = R[j, j] = c
    R[j, i], R[i, j] = s, -s
    return R


def local_rotation(seq: str, q) -> tuple:
    """A joint's rotation from its parent and the axes of its three angles, in the parent's frame.

    Parameters
    ----------
    seq : str
        Euler sequence, scipy convention (upper case intrinsic).
    q : array, shape (3,)
        Radians, in the order of the letters.

    Returns
    -------
    L : array, shape (3, 3)
    axes : array, shape (3, 3)
        Column n is the axis about which angle n turns the child, in the parent's frame.
    """
    letters = ["XYZ".index(c) for c in seq.upper()]
    M = [elementary(a, float(v)) for a, v in zip(letters, q)]
    e = np.eye(3)
    axes = np.empty((3, 3))
    if seq.isupper():                      # L = M0 M1 M2
        axes[:, 0] = e[letters[0]]
        A = M[0]
        axes[:, 1] = A[:, letters[1]]
        A = A @ M[1]
        axes[:, 2] = A[:, letters[2]]
        return A @ M[2], axes
    A = M[2]                               # L = M2 M1 M0
    axes[:, 2] = e[letters[2]]
    axes[:, 1] = A[:, letters[1]]
    A = A @ M[1]
    axes[:, 0] = A[:, letters[0]]
    return A @ M[0], axes


@dataclass
class Chain:
    """The skeleton and its markers, arranged for fast evaluation.

    Attributes
    ----------
    names : list of str
        Joints, parents before children (index 0 is the root).
    parent : array of int, shape (K,)
        Index of each joint's parent (-1 for the root).
    sequence : list of str
    offset : array, shape (K, 3)
        Each joint's position in its parent's frame (the root's is unused).
    markers : list of str
    segment : array of int, shape (M,)
        Joint whose frame carries each marker.
    marker_offset : array, shape (M, 3)
        Each marker in its segment's frame.
    """

    names: list
    parent: np.ndarray
    sequence: list
    offset: np.ndarray
    markers: list
    segment: np.ndarray
    marker_offset: np.ndarray

    def __post_init__(self):
        K, M = len(self.names), len(self.markers)
        # carries[m, k]: joint k's rotation moves marker m (k is the marker's segment or above it)
        self.carries = np.zeros((M, K), bool)
        for m, s in enumerate(self.segment):
            k = int(s)
            while k >= 0:
                self.carries[m, k] = True
                k = int(self.parent[k])
        self._rows = np.repeat(self.carries[:, :, None], 3, axis=2).reshape(M, 3 * K)

    def pose(self, root, q):
        """Every joint's position and frame.

        Parameters
        ----------
        root : array, shape (3,)
            Root position.
        q : array, shape (K, 3)
            Angles in radians, each joint's in its own sequence (the root's against the lab).

        Returns
        -------
        p : array, shape (K, 3)
        R : array, shape (K, 3, 3)
            Columns = the joint frame's axes in the lab.
        axes : array, shape (K, 3, 3)
            Column n of ``axes[k]``: the lab axis about which angle n of joint k turns.
        """
        K = len(self.names)
        p = np.empty((K, 3))
        R = np.empty((K, 3, 3))
        axes = np.empty((K, 3, 3))
        for k in range(K):
            L, ax = local_rotation(self.sequence[k], q[k])
            j = self.parent[k]
            if j < 0:
                p[k], R[k], axes[k] = root, L, ax
            else:
                Rp = R[j]
                p[k] = p[j] + Rp @ self.offset[k]
                R[k] = Rp @ L
                axes[k] = Rp @ ax
        return p, R, axes

    def marker_positions(self, p, R) -> np.ndarray:
        """Model markers in the lab, shape (M, 3), from :meth:`pose`'s ``p`` and ``R``."""
        return p[self.segment] + np.einsum("mij,mj->mi", R[self.segment], self.marker_offset)

    def jacobian(self, x, p, axes) -> np.ndarray:
        """Derivative of the model markers by root position and every angle.

        Parameters
        ----------
        x : array, shape (M, 3)
            Model markers (:meth:`marker_positions`).
        p, axes : from :meth:`pose`

        Returns
        -------
        array, shape (3 M, 3 + 3 K)
            Row 3m+i is coordinate i of marker m; columns: root x y z, then the three
            angles (radians) of joint 0, 1, ...
        """
        M, K = x.shape[0], p.shape[0]
        r = x[:, None, :] - p[None, :, :]                       # (M, K, 3)
        # d x_m / d q_kn = axes[k][:, n] x r_mk
        a = np.swapaxes(axes, 1, 2)                              # (K, n, 3)
        d = np.cross(a[None, :, :, :], r[:, :, None, :])         # (M, K, n, 3)
        d *= self.carries[:, :, None, None]
        J = np.empty((M, 3, 3 + 3 * K))
        J[:, :, :3] = np.eye(3)
        J[:, :, 3:] = np.transpose(d, (0, 3, 1, 2)).reshape(M, 3, 3 * K)
        return J.reshape(3 * M, 3 + 3 * K)
