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
        # the sequences as index arrays: the rotations in the order they multiply (an extrinsic
        # sequence multiplies its last letter first), and each rotation's axis letter
        self._perm = np.array([[0, 1, 2] if q.isupper() else [2, 1, 0] for q in self.sequence])
        letters = np.array([["XYZ".index(c) for c in q.upper()] for q in self.sequence]).reshape(K, 3)
        self._letters = np.take_along_axis(letters, self._perm, axis=1)
        cross = np.zeros((3, 3, 3))               # cross[a] @ v = e_a x v
        for a in range(3):
            cross[a] = np.cross(np.eye(3)[a], -np.eye(3))
        self._cross = cross[self._letters]            # (K, 3, 3, 3)
        self._cross2 = self._cross @ self._cross
        self._unit = np.eye(3)[self._letters]         # (K, 3, 3): axis of each rotation
        depth = np.zeros(K, int)
        for k in range(1, K):
            depth[k] = depth[self.parent[k]] + 1
        self._levels = [np.flatnonzero(depth == d) for d in range(1, int(depth.max(initial=0)) + 1)]

    def local(self, q):
        """Every joint's rotation from its parent and the axes of its angles, all joints at once.

        The batch form of :func:`local_rotation` (Rodrigues' formula per elementary turn).

        Parameters
        ----------
        q : array, shape (K, 3)
            Radians.

        Returns
        -------
        L : array, shape (K, 3, 3)
        axes : array, shape (K, 3, 3)
            Column n: the axis of angle n in the parent's frame.
        """
        a = np.take_along_axis(np.asarray(q, float), self._perm, axis=1)
        E = np.eye(3) + np.sin(a)[..., None, None] * self._cross + (1 - np.cos(a))[..., None, None] * self._cross2
        A01 = E[:, 0] @ E[:, 1]
        ax = np.empty((len(a), 3, 3))
        ax[:, :, 0] = self._unit[:, 0]
        ax[:, :, 1] = np.einsum("kij,kj->ki", E[:, 0], self._unit[:, 1])
        ax[:, :, 2] = np.einsum("kij,kj->ki", A01, self._unit[:, 2])
        axes = np.empty_like(ax)
        np.put_along_axis(axes, np.broadcast_to(self._perm[:, None, :], ax.shape), ax, axis=2)
        return A01 @ E[:, 2], axes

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
        L, ax = self.local(q)
        p = np.empty((len(L), 3))
        R = np.empty_like(L)
        axes = np.empty_like(ax)
        p[0], R[0], axes[0] = root, L[0], ax[0]
        for ks in self._levels:                      # one depth of the tree at a time
            Rp = R[self.parent[ks]]
            p[ks] = p[self.parent[ks]] + np.einsum("kij,kj->ki", Rp, self.offset[ks])
            R[ks] = Rp @ L[ks]
            axes[ks] = Rp @ ax[ks]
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
