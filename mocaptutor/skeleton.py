"""The skeleton of a result: joint hierarchy and constant bone offsets.

A script's ``joint CHILD PARENT [SEQUENCE]`` lines (section 13.5.5) name a tree
of virtual markers. After pass 2 every bone has a constant length and, because
the child is placed by ``position child parent child 0`` and ``move child ...``,
a constant direction in the parent's frame too. That constant vector is the
bone *offset* a BVH file needs (``p_child = p_parent + R_parent · offset``).

:func:`bone_offsets` measures it as the per-component median over frames of
``R_parentᵀ (p_child − p_parent)`` and reports how constant it really is, so
that a pass-1 result (whose bones stretch) is noticed rather than written as if
it were rigid.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import DataError


@dataclass
class SkeletonJoint:
    """One joint of the tree.

    Attributes
    ----------
    name : str
    parent : str or None
        None for the root.
    sequence : str
        Euler sequence of its angles (scipy convention), e.g. ``'ZXY'``.
    children : list of str
    """

    name: str
    parent: str | None
    sequence: str = "ZXY"
    children: list = None

    def __post_init__(self):
        if self.children is None:
            self.children = []


@dataclass
class BoneOffset:
    """A bone's constant offset and how constant it is.

    Attributes
    ----------
    name, parent : str
    offset : ndarray, shape (3,)
        Median of ``R_parentᵀ (p_child − p_parent)`` over the good frames.
    length : float
        Norm of ``offset``.
    max_deviation : float
        Largest distance of a frame's vector from ``offset`` (units of the result).
    rms_deviation : float
    n_frames : int
        Frames used (both ends defined).
    """

    name: str
    parent: str
    offset: np.ndarray
    length: float
    max_deviation: float
    rms_deviation: float
    n_frames: int

    def is_constant(self, tol: float) -> bool:
        """True when no frame's bone vector is further than ``tol`` from the offset."""
        return bool(self.max_deviation <= tol)


def joint_fields(j):
    """``(name, parent, sequence)`` of a joint record (``Joint`` or tuple)."""
    name = getattr(j, "name", None) or getattr(j, "child", None)
    if name is None:
        t = tuple(j) + (None, None)
        name, parent, seq = t[0], t[1], t[2]
    else:
        parent, seq = getattr(j, "parent", None), getattr(j, "sequence", None)
    return str(name), (str(parent) if parent else None), (seq or "ZXY")


def build_tree(joints) -> list:
    """Order the joints root first, each parent before its children.

    Parameters
    ----------
    joints : sequence of Joint or (name, parent, sequence) tuples

    Returns
    -------
    list of SkeletonJoint
        Depth-first order from the single root, children in script order.

    Raises
    ------
    DataError
        No joints, no root or more than one, an unknown parent, a repeated
        name or a cycle.
    """
    joints = [joint_fields(j) for j in joints or ()]
    if not joints:
        raise DataError("the script declares no joints (add `joint NAME PARENT` lines)")
    nodes = {}
    for name, parent, seq in joints:
        if name in nodes:
            raise DataError(f"joint {name!r} is declared twice")
        nodes[name] = SkeletonJoint(name, parent, seq)
    roots = [n for n in nodes.values() if n.parent is None]
    if len(roots) != 1:
        names = ", ".join(r.name for r in roots) or "none"
        raise DataError(f"a skeleton needs exactly one root joint (a joint without parent); found {names}")
    for n in nodes.values():
        if n.parent is not None:
            if n.parent not in nodes:
                raise DataError(f"joint {n.name!r} has parent {n.parent!r}, which is not a joint")
            nodes[n.parent].children.append(n.name)
    order = []
    stack = [roots[0].name]
    while stack:
        name = stack.pop()
        order.append(nodes[name])
        stack.extend(reversed(nodes[name].children))
    if len(order) != len(nodes):
        missing = sorted(set(nodes) - {n.name for n in order})
        raise DataError(f"joints not connected to the root (a cycle?): {', '.join(missing)}")
    return order


def bone_vectors(p_parent, R_parent, p_child) -> np.ndarray:
    """The child's position in the parent's frame, per frame.

    Parameters
    ----------
    p_parent : array, shape (F, 3)
    R_parent : array, shape (F, 3, 3)
        Columns = the parent's axes in lab coordinates.
    p_child : array, shape (F, 3)

    Returns
    -------
    ndarray, shape (F, 3)
        ``R_parentᵀ (p_child − p_parent)``; NaN where an input is NaN.
    """
    d = np.asarray(p_child, float) - np.asarray(p_parent, float)
    return np.einsum("fji,fj->fi", np.asarray(R_parent, float), d)


def good_frames(result, name) -> np.ndarray:
    """Frames where a marker's position and orientation are defined, shape (F,) bool."""
    p = np.asarray(result.position(name), float)
    R = np.asarray(result.orientation(name), float)
    ok = ~np.isnan(p).any(axis=1) & ~np.isnan(R).any(axis=(1, 2))
    try:
        ok &= ~np.asarray(result.singular(name), bool)
    except (KeyError, AttributeError):
        pass
    return ok


def bone_offsets(result, joints=None) -> dict:
    """Constant offset of every non-root joint in its parent's frame.

    Parameters
    ----------
    result : Result
        Needs ``position``, ``orientation``, ``singular`` and ``joints``.
    joints : sequence, optional
        Defaults to ``result.joints``.

    Returns
    -------
    dict of str to BoneOffset
        In the tree order of :func:`build_tree`; the root is not included.

    Raises
    ------
    DataError
        A bone has no frame in which both of its ends are defined.
    """
    tree = build_tree(result.joints if joints is None else joints)
    out = {}
    for j in tree:
        if j.parent is None:
            continue
        ok = good_frames(result, j.name) & good_frames(result, j.parent)
        if not ok.any():
            raise DataError(f"bone {j.parent}->{j.name}: no frame where both ends are defined")
        v = bone_vectors(result.position(j.parent), result.orientation(j.parent), result.position(j.name))[ok]
        off = np.median(v, axis=0)
        dev = np.linalg.norm(v - off, axis=1)
        out[j.name] = BoneOffset(
            name=j.name,
            parent=j.parent,
            offset=off,
            length=float(np.linalg.norm(off)),
            max_deviation=float(dev.max()),
            rms_deviation=float(np.sqrt(np.mean(dev**2))),
            n_frames=int(ok.sum()),
        )
    return out


def offsets_report(offsets: dict, units: str = "") -> str:
    """A table of the bone offsets and how constant they are, one bone per line.

    Examples
    --------
    >>> b = BoneOffset("rknee", "rhips", np.array([0., -15, 0]), 15.0, 1e-9, 1e-9, 100)
    >>> print(offsets_report({"rknee": b}, "in"))  # doctest: +NORMALIZE_WHITESPACE
    bone            offset (in)                      length  max dev  rms dev  frames
    rhips->rknee    (0.0000, -15.0000, 0.0000)      15.0000   0.0000   0.0000     100
    """
    u = f" ({units})" if units else ""
    lines = [f"{'bone':<15} {'offset' + u:<32} {'length':>7} {'max dev':>8} {'rms dev':>8} {'frames':>7}"]
    for b in offsets.values():
        o = "(" + ", ".join(f"{x:.4f}" for x in b.offset) + ")"
        lines.append(
            f"{b.parent + '->' + b.name:<15} {o:<32} {b.length:7.4f} {b.max_deviation:8.4f} "
            f"{b.rms_deviation:8.4f} {b.n_frames:7d}"
        )
    return "\n".join(lines)
