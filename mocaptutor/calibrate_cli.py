"""The ``mocaptutor calibrate`` sub-command: find script parameters (section 13.5.6), write a new script.

Two methods:

``pose`` (default)
    The trial is a known pose: all angles zero (``--known zero``), the ground truth
    stored in a synthetic C3D file (``--known truth``), or given angles
    (``--known rknee=0,-8,0`` ...). The ``--free`` parameters are fitted by
    :func:`mocaptutor.calibrate.fit_pose`.
``self``
    The trial is any motion (best a range of motion): bone lengths from the pass-1
    joint distances and, with ``--centre JOINT=M1,M2,M3``, joint offsets from
    functional centres (:func:`mocaptutor.calibrate.self_calibrate`). ``--free``
    limits which parameters are written.

The output script has the new values in its ``param`` lines and a comment block at
the top saying how they were found (no date, so that a rerun gives the same file).
It is written atomically and never over the script or the trial.
"""
from __future__ import annotations

import argparse
import math
import os
import re
import sys

from .errors import DataError

EXAMPLES = """\
examples:
  mocaptutor calibrate full_body calibration --known truth \\
      --free root_tilt hip_width knee_offset ankle_offset -o fitted.mcs
  mocaptutor calibrate full_body rom --method self \\
      --centre rhips=RKNE,RTHI,RTHA,RTHB,RTHC --centre lhips=LKNE,LTHI,LTHA,LTHB,LTHC -o fitted.mcs
"""


#: A pose fit whose RMS angle error stays above this (degrees) is reported: the pose is not the known one.
POSE_RMS_WARN_DEG = 5.0


def _pair(text: str, what: str):
    name, sep, value = text.partition("=")
    if not sep or not name.strip() or not value.strip():
        raise argparse.ArgumentTypeError(f"expected NAME={what}, got {text!r}")
    return name.strip(), value.strip()


def _param(text):
    name, value = _pair(text, "VALUE")
    try:
        return name, float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"value of {name} must be a number, got {value!r}") from None


def _bounds(text):
    name, value = _pair(text, "LO:HI")
    lo, sep, hi = value.partition(":")
    try:
        lo = float(lo) if lo.strip() else -math.inf
        hi = float(hi) if hi.strip() else math.inf
    except ValueError:
        raise argparse.ArgumentTypeError(f"bounds of {name} must be LO:HI numbers, got {value!r}") from None
    if not sep or not lo < hi:
        raise argparse.ArgumentTypeError(f"bounds of {name} must be LO:HI with LO < HI, got {value!r}")
    return name, (lo, hi)


def _centre(text):
    name, value = _pair(text, "M1,M2,...")
    markers = [m.strip() for m in value.split(",") if m.strip()]
    if len(markers) < 1:
        raise argparse.ArgumentTypeError(f"--centre {name} needs markers")
    return name, markers


def plain_text(rst: str) -> str:
    """reStructuredText markup (````code````, ``:func:`name```) as plain text, for ``--help``."""
    text = re.sub(r":[a-z]+:`~?([^`]+)`", r"\1", rst)
    return text.replace("``", "")


def add_calibrate_command(subparsers):
    """Add ``calibrate`` to an argparse sub-parsers object; returns the handler ``handler(args) -> int``."""
    p = subparsers.add_parser(
        "calibrate",
        help="find script parameters from a known pose or from motion (13.5.6) and write a fitted script",
        description=plain_text(__doc__.split("\n\n", 1)[1]),
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("script", help="the script (.mcs) whose parameters to find")
    p.add_argument("trial", help="the trial (.c3d): a known pose, or a motion for --method self")
    p.add_argument("-o", "--output", required=True, help="the fitted script to write (.mcs)")
    p.add_argument("--method", choices=("pose", "self"), default="pose",
                   help="pose: fit a known pose (default); self: self-calibration from motion")
    p.add_argument("--free", nargs="+", default=None, metavar="NAME",
                   help="parameters to find (pose: default all; self: default all it can find)")
    p.add_argument("--known", action="append", default=None, metavar="zero|truth|JOINT=A,B,C",
                   help="the known pose: zero (default), truth (stored in a synthetic C3D) or one "
                        "joint's three angles in degrees (repeatable)")
    p.add_argument("--joints", nargs="+", default=None, metavar="JOINT",
                   help="joints whose angles to match (default: all the known pose gives)")
    p.add_argument("--bounds", action="append", type=_bounds, default=[], metavar="NAME=LO:HI",
                   help="bounds of a free parameter (repeatable; either side may be empty)")
    p.add_argument("--loss", choices=("linear", "soft_l1", "huber", "cauchy"), default="linear",
                   help="least-squares loss (robust losses down-weight bad frames)")
    p.add_argument("--centre", action="append", type=_centre, default=[], metavar="JOINT=M1,M2,M3",
                   help="self: distal markers for the functional centre of JOINT (repeatable)")
    p.add_argument("--param", action="append", type=_param, default=[], metavar="NAME=VALUE",
                   help="start value of a parameter (repeatable)")
    p.set_defaults(handler=cmd_calibrate)
    return cmd_calibrate


def _known(args, trial_path, n_frames):
    from .calibrate.pose import known_pose

    return known_pose(args.known or ["zero"], trial_path)


def _notes_pose(fit, args):
    import numpy as np

    notes = [
        "Parameters fitted so that the processed angles match a known pose",
        "(least squares over frames and joints, scipy.optimize.least_squares).",
        f"script: {os.path.basename(args.script)}",
        f"trial: {os.path.basename(args.trial)} ({fit.frames} frames)",
        f"known pose: {' '.join(args.known or ['zero'])}",
        f"RMS angle error after the fit: {fit.rms:.4f} deg",
        "parameter        start -> fitted    (change for a "
        f"{fit.pose_error_deg:g} deg error in the pose)",
    ]
    for n, v in fit.values.items():
        if n in fit.undetermined:
            notes.append(f"  {n:14s} {fit.start[n]:.4f} -> {v:.4f}    undetermined by this pose")
        else:
            w, (j, c) = fit.pose_error_worst[n]
            notes.append(f"  {n:14s} {fit.start[n]:.4f} -> {v:.4f}    {w:+.4f} ({j}[{c}])")
    worst = sorted(fit.residual.items(), key=lambda kv: -float(np.nanmax(kv[1])))[:6]
    notes.append("largest residuals, RMS deg: " + ", ".join(f"{j} {np.nanmax(r):.3f}" for j, r in worst))
    for comb in fit.null_space:
        notes.append("not separable: " + " ".join(f"{w:+.2f}*{k}" for k, w in comb.items() if abs(w) > 0.05))
    return notes


def _notes_self(sc, args):
    from . import calibrate as C

    notes = [
        "Parameters found from motion (self-calibration):",
        f"script: {os.path.basename(args.script)}",
        f"trial: {os.path.basename(args.trial)}",
    ]
    for e in sc.lengths.values():
        notes.append(f"  {e.param}: median of pass-1 distances {e.value:.4f} (spread {e.spread:.4f}, "
                     f"{e.n} values)")
    for j, c in sc.centres.items():
        notes.append(f"  {j}: functional centre in the {c.proximal} frame, sphere "
                     f"{C.vec(c.sphere)}"
                     + (f", SCoRE {C.vec(c.score)}" if c.score is not None else ""))
    offs = [k for k in sc.values if k not in sc.lengths]
    if offs:
        notes.append(f"  offsets from the {sc.method} centres: "
                     + ", ".join(f"{k} = {sc.values[k]:.4f}" for k in offs))
    return notes


def cmd_calibrate(args) -> int:
    """Carry out ``mocaptutor calibrate``; returns the exit status."""
    import mocaptutor as mt

    from . import calibrate as C
    from .io import read_c3d
    from .io.safe import refuse_overwrite

    from .cli import resolve_script, resolve_trial  # shipped names, where no such file exists

    args.script = resolve_script(args, args.script)
    args.trial = resolve_trial(args, args.trial)
    if not os.path.isfile(args.script):
        raise mt.ScriptError("no such script file", source=args.script)
    refuse_overwrite(args.output, [args.script, args.trial])
    script = mt.load_script(args.script)
    for name in list(dict(args.param)) + list(dict(args.bounds)) + list(args.free or []):
        if name not in script.params:
            raise mt.ScriptError(f"no parameter {name!r} (the script has: "
                                 f"{', '.join(script.params) or 'none'})", source=args.script)
    trial = read_c3d(args.trial)
    start = dict(args.param)
    if args.method == "pose":
        if args.centre:
            raise DataError("--centre is for --method self")
        fit = C.fit_pose(script, trial, _known(args, args.trial, trial.n_frames), free=args.free,
                         start=start, bounds=dict(args.bounds) or None, joints=args.joints, loss=args.loss)
        values = {k: v for k, v in fit.values.items() if k not in fit.undetermined}
        notes = _notes_pose(fit, args)
        summary = str(fit)
    else:
        sc = C.self_calibrate(script, trial, centres=dict(args.centre) or None, params=start, free=args.free)
        if not sc.values:
            raise DataError(f"{args.script}: self-calibration found no parameter "
                            "(no pass-2 bone lengths, no --centre)")
        values = sc.values
        notes = _notes_self(sc, args)
        summary = str(sc)
    C.write_fitted_script(args.output, script, values, notes, inputs=[args.trial])
    print(summary)
    if args.method == "pose" and not fit.rms <= POSE_RMS_WARN_DEG and not getattr(args, "quiet", False):
        print(f"warning: {os.path.basename(args.trial)}: after the fit the angles still differ from the "
              f"known pose by {fit.rms:.1f} deg RMS, so the trial is probably not in the pose --known "
              f"names ({' '.join(args.known or ['zero'])}); a static standing trial is the script's zero "
              "pose only if the script's frames are zero when standing in that lab. Give the pose with "
              "--known JOINT=A,B,C, or use --method self; the parameters written are not to be trusted",
              file=sys.stderr)
    if not getattr(args, "quiet", False):
        print(f"{args.output}: {len(values)} parameter(s) written", file=sys.stderr)
    return 0
