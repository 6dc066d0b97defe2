"""Scripts written from the synthetic performer's own geometry.

:func:`cluster_script` writes ``data/scripts/cluster_exact.mcs``: with three
non-collinear markers rigidly fixed on every segment, the chapter's building
blocks (13.5.1) recover each joint frame exactly, one segment at a time:

.. code-block:: text

    position rknee RSKA RSKB 0       # origin at marker A (orientation: A's, unused)
    orient rknee RSKB y- RSKC z+     # the cluster's own frame
    rotate rknee y- 10               # undo the cluster's tilt on the segment
    move rknee -2.5 3 1              # from marker A back to the joint

No parameter is estimated and nothing is approximated, so on noise-free data
every angle and position equals the truth to round-off. It is the reference
against which the chapter's simplified scripts (``chapter_leg.mcs``,
``full_body.mcs``) are measured.
"""
from __future__ import annotations

from .body import Body
from .markers import clusters

__all__ = ["cluster_script"]


def _num(v: float) -> str:
    s = f"{v:.10g}"
    return "0" if s in ("-0", "0") else s


def cluster_script(body: Body | None = None) -> str:
    """The exact script for the ``cluster`` marker set on ``body`` (default performer).

    Returns
    -------
    str
        Script text (``units in``, one pass, joint lines).
    """
    body = body or Body.default()
    by_joint = {c.joint: c for c in clusters(body)}
    lines = [
        "# The exact script for the synthetic performer's cluster marker set.",
        "#",
        "# Every moving segment carries three markers (A, B, C) at known places in its frame:",
        "# B lies along axis a1 from A, C along axis a2, both tilted with the cluster. The",
        "# chapter's building blocks (13.5.1) then give each joint frame exactly: origin at A,",
        "# orient by B and C, undo the tilt, move back to the joint. On noise-free data every",
        "# joint angle and position equals the truth to round-off. Written by",
        "# mocaptutor.synth.scripts.cluster_script(); regenerate rather than edit.",
        "",
        "units in",
        "",
    ]
    for name, value in (("foot", body.dimensions["foot"]), ("head", body.dimensions["head"]),
                        ("hand", body.dimensions["hand"])):
        lines.append(f"param {name} {_num(value)}")
    lines += ["", "pass 1", ""]
    for j in body.joints:
        if j.end:
            off = " ".join(_num(v) for v in j.offset)
            length = {"rtoe": "0 0 (-foot)", "ltoe": "0 0 (-foot)", "headtop": "0 head 0",
                      "rfinger": "0 (-hand) 0", "lfinger": "0 (-hand) 0"}.get(j.name, off)
            lines += [f"# {j.segment}: end effector, fixed in the {j.parent} frame",
                      f"position {j.name} {j.parent} {j.parent} 0",
                      f"move {j.name} {length}", ""]
            continue
        c = by_joint.get(j.name)
        if c is None:
            raise ValueError(f"joint {j.name} has no cluster")
        A, B, C = (c.prefix + k for k in "ABC")
        lines += [f"# {j.segment}: {A} {B} {C}",
                  f"position {j.name} {A} {B} 0",
                  f"orient {j.name} {B} {c.a1} {C} {c.a2}"]
        if c.tilt_deg:
            lines.append(f"rotate {j.name} {c.tilt_axis}- {_num(c.tilt_deg)}")
        lines += [f"move {j.name} " + " ".join(_num(-v) for v in c.origin), ""]
    lines += ["# skeleton (phase 2, 13.5.5)"]
    for j in body.joints:
        lines.append(f"joint {j.name}" + (f" {j.parent}" if j.parent else "") + f" {j.sequence}")
    return "\n".join(lines) + "\n"
