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

from dataclasses import dataclass, field, replace

import numpy as np

from .errors import DataError


@dataclass(frozen=True)
class Joint:
    """One joint of a skeleton: a script's ``joint`` line, a synthetic body's joint, a node of a tree.

    Attributes
    ----------
    name : str
        The virtual marker (or the body's joint) it stands for, e.g. ``'rknee'``.
    parent : str or None
        None for the root.
    sequence : str
        Euler sequence of its angles (scipy convention), e.g. ``'ZXY'``.
    offset : tuple of 3 float
        Position in the parent's frame, relative to the parent joint (a synthetic body's).
    end : bool
        End effector: no rotation of its own, its frame is the parent's.
    segment : str
        What the joint's frame stands for (``'right shank'``).
    children : list of str
        Set by :func:`build_tree`.
    line, column : int
        Where a script declares it (0 when it comes from elsewhere).
    """

    name: str
    parent: str | None = None
    sequence: str = "ZXY"
    offset: tuple = (0.0, 0.0, 0.0)
    end: bool = False
    segment: str = ""
    children: list = field(default_factory=list)
    line: int = 0
    column: int = 0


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


def build_tree(joints) -> list:
    """Order the joints root first, each parent before its children.

    Parameters
    ----------
    joints : sequence of Joint

    Returns
    -------
    list of Joint
        With their ``children`` set.
        Depth-first order from the single root, children in script order.

    Raises
    ------
    DataError
        No joints, no root or more than one, an unknown parent, a repeated
        name or a cycle.
    """
    joints = list(joints or ())
    if not joints:
        raise DataError("the script declares no joints (add `joint NAME PARENT` lines)")
    children = {}
    for j in joints:
        if j.name in children:
            raise DataError(f"joint {j.name!r} is declared twice")
        children[j.name] = []
    roots = [j for j in joints if j.parent is None]
    if len(roots) != 1:
        names = ", ".join(r.name for r in roots) or "none"
        raise DataError(f"a skeleton needs exactly one root joint (a joint without parent); found {names}")
    for j in joints:
        if j.parent is not None:
            if j.parent not in children:
                raise DataError(f"joint {j.name!r} has parent {j.parent!r}, which is not a joint")
            children[j.parent].append(j.name)
    nodes = {j.name: replace(j, children=children[j.name]) for j in joints}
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
