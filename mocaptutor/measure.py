"""Measuring a script's parameters on a trial (a small part of section 13.5.6).

Section 13.5.6 of the chapter says that the skeleton's parameters (bone lengths, joint-centre
offsets, rotational offsets) cannot be read off the body; they are estimated, and statistics
taken over many frames give good estimates. This module holds the few measurements the
bundled scripts need:

- :func:`mean_distance`: mean distance between two markers (e.g. a pelvis width).
- :func:`bone_lengths`: run the first pass of a script (joint positions from markers, no bone
  lengths yet) and average each joint-to-parent distance over the frames. This is how the
  chapter's two-pass scripts get their ``thigh`` / ``shin`` parameters.
- :func:`measure_pig_static`: every parameter of ``data/scripts/chapter_on_pig_markers.mcs``
  from a Plug-in Gait static (standing) trial.
- :func:`static_foot_offsets`: Plug-in Gait's two static foot offsets (plantar flexion and
  rotation, in radians as Vicon Nexus stores them), measured on a static trial with
  ``data/scripts/pig_lowerbody.mcs``; a motion trial then runs with ``params=`` set to them.
"""
from __future__ import annotations

import numpy as np

from .errors import DataError
from .runner import run
from .trial import unit_scale

#: Plug-in Gait's foot offset parameters, in the order L/R plantar flexion, L/R rotation.
FOOT_OFFSETS = ("LStaticPlantFlex", "RStaticPlantFlex", "LStaticRotOff", "RStaticRotOff")


def _mean(x, what):
    x = np.asarray(x, dtype=float)
    good = np.isfinite(x)
    if not good.any():
        raise DataError(f"cannot measure {what}: no frame has it")
    return float(x[good].mean())


def _mean_distance(a, b, what):
    return _mean(np.linalg.norm(np.asarray(a, float) - np.asarray(b, float), axis=-1), what)


def mean_distance(trial, a, b) -> float:
    """Mean distance between markers ``a`` and ``b`` over the frames that have both (trial units)."""
    for m in (a, b):
        if m not in trial.markers:
            raise DataError(f"the trial has no marker {m!r}")
    return _mean_distance(trial.markers[a], trial.markers[b], f"the distance {a}-{b}")


def bone_lengths(script, trial, params=None, passes="1") -> dict:
    """Mean distance of every joint from its parent, over the frames of ``trial``.

    The script is run with only ``passes`` (default: pass 1, which places the joints from the
    markers without using any bone length), and each ``joint CHILD PARENT`` line whose two
    markers were made gives ``{CHILD: mean |CHILD - PARENT|}``, in the script's units.
    Frames where a marker is missing (NaN) are left out of the mean.
    """
    result = run(script, trial, params=params, passes=passes, trace=False)
    return {name: _mean(d, f"the length of bone {name!r}") for name, d in result.bone_lengths().items()}


#: Parameters of chapter_on_pig_markers.mcs that are bone lengths: parameter -> joint (child).
PIG_BONES = {"lthigh": "lknee", "rthigh": "rknee", "lshin": "lankle", "rshin": "rankle"}


def measure_pig_static(script, trial, marker_diameter=None, bones=None) -> dict:
    """Parameters of the chapter's method on Plug-in Gait markers, measured on a static trial.

    - ``IAD``: mean distance between the two ASIS markers (the script derives the hip
      offsets from it, as proportions of the pelvis width).
    - ``lkneeoff`` ... ``rankleoff``: half the knee / ankle width plus the marker radius, the
      distance from the KNE / ANK marker to the joint centre. The widths are the calliper
      measurements stored with the trial (``L/RKneeWidth``, ``L/RAnkleWidth`` in
      ``trial.subject``); the marker diameter is ``marker_diameter`` if given, else
      ``trial.subject['MarkerDiameter']`` if stored, else 14 mm.
    - the bone lengths (``lthigh`` ... ``rshin``, see ``bones``): :func:`bone_lengths` of
      pass 1 run with the offsets above.

    Returns a dict for ``mt.run(script, motion_trial, params=...)``. Lengths are in the
    script's units (the trial is converted by the run); widths are taken to be in mm.
    """
    bones = PIG_BONES if bones is None else bones
    subj = trial.subject or {}
    need = ["LKneeWidth", "RKneeWidth", "LAnkleWidth", "RAnkleWidth"]
    missing = [k for k in need if not subj.get(k)]
    if missing:
        raise DataError(f"the static trial has no subject measurement {', '.join(missing)}")
    for m in ("LASI", "RASI"):
        if m not in trial.markers:
            raise DataError(f"the static trial has no {m} marker")
    diameter = marker_diameter or subj.get("MarkerDiameter") or 14.0
    r = float(diameter) / 2
    units = script.units or trial.units
    to_script = unit_scale(trial.units, units)      # marker distances
    mm = unit_scale("mm", units)                    # calliper widths and marker diameter
    params = {"IAD": to_script * _mean_distance(trial.markers["LASI"], trial.markers["RASI"],
                                                "the inter-ASIS distance")}
    for side in "lr":
        S = side.upper()
        params[side + "kneeoff"] = mm * (float(subj[S + "KneeWidth"]) / 2 + r)
        params[side + "ankleoff"] = mm * (float(subj[S + "AnkleWidth"]) / 2 + r)
    lengths = bone_lengths(script, trial, params=params)
    for p, joint in bones.items():
        if joint not in lengths:
            raise DataError(f"pass 1 of the script made no bone {joint!r} (for parameter {p!r})")
        params[p] = lengths[joint]
    return params


def static_foot_offsets(script, trial, params=None) -> dict:
    """Plug-in Gait's static foot offsets, measured on a static trial.

    ``script`` is ``data/scripts/pig_lowerbody.mcs`` (or one that makes the same ``LFOOT`` /
    ``RFOOT`` dynamic foot and ``LSFOOT`` / ``RSFOOT`` static foot). It is run on ``trial``
    with the four offsets set to 0, so that ``xFOOT`` is the uncorrected foot (long axis from
    toe to ankle centre). The static foot's long axis z, written in the uncorrected foot's
    frame, is then turned into two angles per frame: plantar flexion about y
    (``-atan2(z_x, z_z)``) and rotation about x (``asin(z_y)`` on the left, ``-asin(z_y)`` on
    the right, matching the script's ``rotate`` senses). Their means over the frames are
    returned in radians, as ``{LStaticPlantFlex, RStaticPlantFlex, LStaticRotOff,
    RStaticRotOff}``; with them the script's dynamic foot points the way the static foot
    did in the standing trial. ``params`` (other parameters, e.g. ``FlatFoot``) are passed on.
    """
    p = dict(params or {})
    for k in FOOT_OFFSETS:
        p[k] = 0.0
    result = run(script, trial, params=p, trace=False)
    out = {}
    for side, sense in (("L", 1.0), ("R", -1.0)):
        R_unc = result.orientation(side + "FOOT")
        R_sta = result.orientation(side + "SFOOT")
        z = np.einsum("fji,fj->fi", R_unc, R_sta[:, :, 2])      # static z in the uncorrected frame
        out[side + "StaticPlantFlex"] = -_mean(np.arctan2(z[:, 0], z[:, 2]), "the foot plantar flexion")
        out[side + "StaticRotOff"] = sense * _mean(np.arcsin(np.clip(z[:, 1], -1, 1)), "the foot rotation")
    return {k: out[k] for k in FOOT_OFFSETS}
