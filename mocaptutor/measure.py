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

#: Foot offsets further than this (radians) from the stored ones are "a different measurement".
OFFSET_AGREEMENT = 1e-3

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


# --------------------------------------------------------------------------- the static step of a run

class StaticStep:
    """What a script needs measured on a static trial before a motion trial runs.

    Attributes
    ----------
    outputs : tuple of str
        The parameters it measures.
    chosen : dict
        Settings it chose on the way (e.g. ``FlatFoot``), with ``why[name]`` saying why.
    """

    def __init__(self, outputs, func):
        self.outputs = tuple(outputs)
        self._func = func
        self.chosen, self.why = {}, {}

    def measure(self, script, static, motion, params, setup, param_units="rad") -> dict:
        """Measure on ``static``; notes and warnings go to ``setup`` (a parameters.Setup)."""
        return self._func(self, script, static, motion, dict(params), setup, param_units)


def static_step(script):
    """The static step the script needs, or None.

    - Plug-in Gait (``data/scripts/pig_lowerbody.mcs``: the four foot offsets, the static
      foot ``LSFOOT``/``RSFOOT``): :func:`static_foot_offsets`.
    - The chapter's method on Plug-in Gait markers (``chapter_on_pig_markers.mcs``):
      :func:`measure_pig_static`.
    """
    if set(FOOT_OFFSETS) <= set(script.param_defs) and {"LSFOOT", "RSFOOT"} <= set(script.defined()):
        return StaticStep(FOOT_OFFSETS, _pig_foot_step)
    chapter = {"IAD", "lkneeoff", "rkneeoff", "lankleoff", "rankleoff"} | set(PIG_BONES)
    if chapter <= set(script.param_defs):
        return StaticStep(sorted(chapter), _chapter_step)
    return None


def _chapter_step(step, script, static, motion, params, setup, param_units):
    return measure_pig_static(script, static, marker_diameter=params.get("MarkerDiameter"))


def _stored_offsets(script, trial, param_units):
    """The foot offsets a trial stores (radians), or None when it stores none (or only zeros)."""
    from .parameters import subject_values

    subj, _ = subject_values(script, trial.subject)
    if not all(k in subj for k in FOOT_OFFSETS) or not any(subj[k] for k in FOOT_OFFSETS):
        return None, False
    vals = {k: subj[k] for k in FOOT_OFFSETS}
    degrees = param_units == "deg" or any(abs(v) > np.pi for v in vals.values())
    if degrees:
        vals = {k: float(np.radians(v)) for k, v in vals.items()}
    return vals, degrees and param_units != "deg"


def _gap(a, b) -> float:
    return max(abs(a[k] - b[k]) for k in FOOT_OFFSETS)


def _fmt(vals) -> str:
    return ", ".join(f"{k}={vals[k]:.4f}" for k in FOOT_OFFSETS)


def _pig_foot_step(step, script, static, motion, params, setup, param_units):
    name = static.source or "the static trial"
    mname = motion.source or "the motion trial"
    given = params.get("FlatFoot")
    default = script.params.get("FlatFoot", 1.0)
    settings = [float(given)] if given is not None else [float(default), 1.0 - float(default)]
    measured = {}

    def measure(ff):
        if ff not in measured:
            measured[ff] = static_foot_offsets(script, static, params=dict(params, FlatFoot=ff))
        return measured[ff]

    use = settings[0]
    stored, in_degrees = _stored_offsets(script, static, param_units)
    if in_degrees:
        setup.warnings.append(f"the foot offsets stored in {name} are beyond ±π radians, so degrees "
                              f"({_fmt({k: float(np.degrees(v)) for k, v in stored.items()})}): they are "
                              "compared as degrees; --param-units deg says so")
    if stored is not None and "FlatFoot" in script.param_defs:
        agree = [ff for ff in (0.0, 1.0) if _gap(measure(ff), stored) < OFFSET_AGREEMENT]
        if given is None:
            if agree:
                use = agree[0]
                step.chosen["FlatFoot"] = use
                step.why["FlatFoot"] = f"reproduces the foot offsets stored in {name}"
            else:
                setup.warnings.append(
                    f"no FlatFoot setting reproduces the foot offsets stored in {name} ({_fmt(stored)}; "
                    f"re-measured with FlatFoot={use:g}: {_fmt(measure(use))}); the re-measure is used: "
                    "check the subject values (leg lengths, widths, marker diameter) given for the static trial")
        elif agree and use not in agree:
            setup.warnings.append(
                f"FlatFoot = {use:g} (--param) re-measures the foot offsets of {name} as {_fmt(measure(use))}, "
                f"but {name} stores {_fmt(stored)}, which FlatFoot={agree[0]:g} reproduces: rerun with "
                f"--param FlatFoot={agree[0]:g} if Nexus processed it that way")
    result = measure(use)
    moved, _ = _stored_offsets(script, motion, param_units)
    if moved is not None and _gap(result, moved) >= OFFSET_AGREEMENT:
        other = 1.0 - use
        if "FlatFoot" in script.param_defs and _gap(measure(other), moved) < OFFSET_AGREEMENT:
            setup.warnings.append(
                f"the foot offsets stored in {mname} ({_fmt(moved)}) differ from the re-measure on {name} "
                f"with FlatFoot={use:g} by up to {_gap(result, moved):.4f} rad; FlatFoot={other:g} reproduces "
                f"them: rerun with --param FlatFoot={other:g} if the motion was processed that way")
        else:
            setup.notes.append(
                f"the foot offsets stored in {mname} ({_fmt(moved)}) are not those re-measured on {name} "
                f"({_fmt(result)}; no FlatFoot setting reproduces them, so they are an older copy): the "
                "re-measure is used")
    return result
