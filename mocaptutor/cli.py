"""The ``mocaptutor`` command.

Sub-commands: ``run`` (a script over trials, to C3D, BVH or CSV), ``check``
(lint a script), ``info`` (what a trial holds) and ``synth`` (a synthetic
trial). Each sub-command is one function decorated with :func:`subcommand`
that adds its arguments and returns the function that carries it out; adding
one means writing one such function.

Exit status, one per condition: 0 ok (warnings included), 1 ``check`` found an
error (or a warning, with ``--strict``), 2 usage or script error, 3 data error
(unreadable trial, output refused, frames or outputs undefined: a singular frame
under ``--singular error``, ``--fill report``, an output undefined in every
frame), 4 internal error (a bug: rerun with ``--debug`` for the traceback).
Errors are one line on stderr.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import textwrap
from pathlib import Path

from .errors import DataError, MocaptutorError, ScriptError, SingularError

OK, FINDINGS, USAGE, DATA, INTERNAL = 0, 1, 2, 3, 4

EPILOG = textwrap.dedent(
    """\
    examples:
      mocaptutor info data/real/btk_pig_lowerbody/PiG_Motion3_FF.c3d
      mocaptutor check data/scripts/chapter_leg.mcs --trial data/synthetic/walk.c3d
      mocaptutor run data/scripts/chapter_leg.mcs data/synthetic/walk.c3d -o walk.bvh
      mocaptutor run data/scripts/chapter_leg.mcs data/synthetic/walk.c3d -o walk.c3d --param thigh=16
      mocaptutor run data/scripts/chapter_leg.mcs data/synthetic/*.c3d -o out/ --format csv
      mocaptutor synth walk -o walk.c3d --seconds 2 --noise-mm 1
      mocaptutor calibrate data/scripts/full_body.mcs data/synthetic/calibration.c3d --known truth --free root_tilt hip_width knee_offset -o fitted.mcs
      mocaptutor calibrate data/scripts/full_body.mcs data/synthetic/rom.c3d --method self -o fitted.mcs

    exit status: 0 ok, 1 check found an error (or a warning with --strict),
    2 usage or script error, 3 data error (also: frames or outputs undefined),
    4 internal error (rerun with --debug)
    """
)

_SUBCOMMANDS = []


def subcommand(func):
    """Register ``func(subparsers) -> handler``; ``handler(args) -> exit status``."""
    _SUBCOMMANDS.append(func)
    return func


class UsageError(MocaptutorError):
    """Wrong use of the command line (exit status 2)."""


def _say(args, msg):
    if not getattr(args, "quiet", False):
        print(msg, file=sys.stderr)


# --------------------------------------------------------------------------- run


def _param(text: str):
    name, sep, value = text.partition("=")
    if not sep or not name.strip():
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    try:
        return name.strip(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"value of {name.strip()} must be a number, got {value!r}") from None


def _number(kind):
    """An argparse type: a finite float that is ``positive``, ``nonneg`` (>= 0) or a ``sine`` in (0, 1)."""
    def parse(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        ok = {"positive": v > 0, "nonneg": v >= 0, "sine": 0 < v < 1}[kind] and math.isfinite(v)
        if not ok:
            want = {"positive": "a finite number > 0", "nonneg": "a finite number >= 0",
                    "sine": "a sine between 0 and 1 (e.g. 0.001); 0, negative or NaN would never "
                            "flag a singular frame"}[kind]
            raise argparse.ArgumentTypeError(f"expected {want}, got {text!r}")
        return v
    parse.__name__ = kind + " number"
    return parse


def _count(text):
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {text!r}")
    return v


@subcommand
def add_run(sub):
    p = sub.add_parser(
        "run",
        help="run a script over one or more trials and write the result",
        description="Run a script over trials. The output's extension picks the format "
        "(.c3d: the trial plus virtual markers, axes and angles; .bvh: skeleton and motion; "
        ".csv: one row per frame). With several trials, or when OUT is a directory, each "
        "result goes to OUT/<trial>-<script>.<format>.",
        epilog="examples:\n"
        "  mocaptutor run leg.mcs walk.c3d -o walk.bvh --order ZXY --up y\n"
        "  mocaptutor run leg.mcs a.c3d b.c3d -o results/ --format c3d --param thigh=16\n",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("script", help="script file (.mcs)")
    p.add_argument("trials", nargs="+", metavar="TRIAL", help="C3D trial(s)")
    p.add_argument("-o", "--output", required=True, metavar="OUT", help="output file, or a directory for several trials")
    p.add_argument("--format", choices=("c3d", "bvh", "csv"), default=None,
                   help="format of the files written into a directory (default c3d)")
    p.add_argument("--param", action="append", type=_param, default=[], metavar="NAME=VALUE",
                   help="set a script parameter (repeatable)")
    p.add_argument("--static", default=None, metavar="STATIC",
                   help="a static (standing) trial: what the script's static step needs (the Plug-in Gait "
                   "foot offsets, FlatFoot) is measured on it and used for every TRIAL; prints where each "
                   "parameter came from")
    p.add_argument("--param-units", choices=("rad", "deg"), default="rad",
                   help="unit of the angle parameters stored in the trials' PROCESSING groups (Vicon "
                   "Workstation stores the static foot offsets in degrees: deg; default rad)")
    p.add_argument("--singular", choices=("flag", "hold", "error"), default=None,
                   help="policy for singular orient frames, overriding the script's")
    p.add_argument("--tol", type=_number("sine"), default=None,
                   help="singular tolerance (a sine in (0, 1)), overriding the script's")
    p.add_argument("--order", default="ZXY", help="BVH rotation channel order (default ZXY)")
    p.add_argument("--up", choices=("y", "z"), default="y", help="the lab's up axis, for BVH (default y)")
    p.add_argument("--scale", type=_number("positive"), default=1.0, help="BVH length scale (default 1)")
    p.add_argument("--fill", choices=("hold", "interpolate", "report"), default="hold",
                   help="BVH frames with an undefined pose: hold the last good one, interpolate, "
                   "or report them as an error (default hold)")
    p.add_argument("--axis-length", type=_number("positive"), default=None,
                   help="length of the C3D axis-tip points in the script's units (default 100 mm)")
    return cmd_run


def _outputs(args, n_trials):
    out = Path(args.output)
    as_dir = n_trials > 1 or out.is_dir() or args.output.endswith(os.sep)
    if not as_dir:
        ext = out.suffix.lower()
        if ext not in (".c3d", ".bvh", ".csv"):
            raise UsageError(f"{args.output}: the output must end in .c3d, .bvh or .csv (or be a directory)")
        if args.format and ext != "." + args.format:
            raise UsageError(f"{args.output}: --format {args.format} does not match the extension {ext}")
        return [out], False
    if out.exists() and not out.is_dir():
        raise UsageError(f"{args.output}: several trials need a directory as output")
    if not out.is_dir() and not args.output.endswith(os.sep) and out.suffix.lower() in (".c3d", ".bvh", ".csv"):
        raise UsageError(f"{args.output}: {n_trials} trials cannot go to one {out.suffix} file; give a "
                         f"directory (e.g. -o results/ --format {out.suffix[1:].lower()}) or one trial")
    fmt = args.format or "c3d"
    stem = Path(args.script).stem
    names = [out / f"{Path(t).stem}-{stem}.{fmt}" for t in args.trials]
    dup = {n.name for n in names if names.count(n) > 1}
    if dup:
        raise UsageError(f"two trials would write the same output: {', '.join(sorted(dup))}")
    return names, True


def _write(result, path, args):
    from .io import write_bvh, write_c3d, write_csv

    ext = Path(path).suffix.lower()
    inputs = [args.script] + list(args.trials)
    if ext == ".bvh":
        try:
            write_bvh(result, path, order=args.order, scale=args.scale, up=args.up, fill=args.fill, inputs=inputs)
        except ValueError as exc:
            raise UsageError(str(exc)) from None
    elif ext == ".csv":
        write_csv(result, path, inputs=inputs)
    else:
        write_c3d(result, path, axis_length=args.axis_length, inputs=inputs)


def cmd_run(args) -> int:
    import mocaptutor as mt
    from .io import read_c3d

    script = _load_script(args.script)
    params = dict(args.param)
    unknown = [k for k in params if k not in script.params]
    if unknown:
        known = ", ".join(script.params) or "none"
        raise UsageError(f"{args.script}: no parameter {', '.join(unknown)} (the script has: {known})")
    outs, as_dir = _outputs(args, len(args.trials))
    if as_dir:
        try:
            Path(args.output).mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise DataError(f"{args.output}: cannot make the directory: {exc.strerror or exc}") from None
    pairs = list(zip(args.trials, outs))
    static = read_c3d(args.static) if args.static else None
    worst = OK
    bar = None
    if len(pairs) > 1 and not args.quiet:
        from tqdm import tqdm

        bar = tqdm(total=len(pairs), unit="trial", file=sys.stderr)
    try:
        for trial_path, out in pairs:
            try:
                trial = read_c3d(trial_path)
                result = mt.run(script, trial, params=params, singular=args.singular, tol=args.tol,
                                static=static, param_units=args.param_units)
                _report_run(args, result, trial_path, show_table=static is not None)
                _write(result, out, args)
                if not args.quiet and bar is None:
                    print(f"{out}", file=sys.stderr)
            except DataError as exc:
                if len(pairs) == 1:
                    raise
                _error(str(exc))
                worst = max(worst, DATA)
            finally:
                if bar is not None:
                    bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return worst


def _report_run(args, result, trial_path, show_table=False):
    """Print a run's parameter table (with --static), notes, warnings and singular reports; refuse
    a result with an output undefined in every frame (DataError), warn above 10% undefined."""
    from .undefined import WARN_FRACTION, undefined_outputs

    setup = result.setup
    if show_table:
        _say(args, f"{trial_path}: parameters\n" + textwrap.indent(setup.table_text(), "  "))
    for note in setup.notes:
        _say(args, f"{trial_path}: note: {note}")
    for w in setup.warnings:
        _say(args, f"{trial_path}: warning: {w}")
    for rep in result.reports:
        _say(args, f"{args.script}: {rep}")
    undefined = undefined_outputs(result)
    dead = [u for u in undefined if u.everywhere]
    for u in undefined:
        if not u.everywhere and u.fraction > WARN_FRACTION:
            _say(args, f"{trial_path}: warning: {u}")
    if dead:
        more = f" (and {len(dead) - 1} more output{'s' if len(dead) > 2 else ''})" if len(dead) > 1 else ""
        raise DataError(f"{trial_path}: {dead[0]}{more}; nothing written")


def _load_script(path):
    import mocaptutor as mt

    if not os.path.isfile(path):
        raise UsageError(f"{path}: no such script file")
    return mt.load_script(path)


# --------------------------------------------------------------------------- check


@subcommand
def add_check(sub):
    p = sub.add_parser(
        "check",
        help="lint a script: syntax, markers missing from a trial, unused parameters, book punctuation",
        description="Print one 'file:line:col: severity: message' line per finding. "
        "Exit status 1 when there is an error (the script does not parse, or the trial lacks a "
        "marker it reads), 0 when there are only warnings or nothing; with --strict warnings count too.",
        epilog="example:\n  mocaptutor check data/scripts/chapter_leg.mcs --trial data/synthetic/walk.c3d\n",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("script", help="script file (.mcs)")
    p.add_argument("--trial", default=None, help="C3D trial whose markers the script must find")
    p.add_argument("--strict", action="store_true", help="exit 1 on warnings too")
    return cmd_check


def cmd_check(args) -> int:
    import mocaptutor as mt
    from .io import read_c3d

    if not os.path.isfile(args.script):
        raise UsageError(f"{args.script}: no such script file")
    try:
        text = Path(args.script).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise UsageError(f"{args.script}: cannot read: {exc}") from None
    trial = read_c3d(args.trial) if args.trial else None
    findings = mt.lint(text, trial=trial, source=args.script)
    if trial is not None and not any(f.severity == "error" for f in findings):
        findings += _run_findings(mt.parse_script(text, source=args.script), trial)
    for f in findings:
        print(f"{args.script}:{f.line}:{f.column}: {f.severity}: {f.message}")
    failing = findings if args.strict else [f for f in findings if f.severity == "error"]
    return FINDINGS if failing else OK


def _run_findings(script, trial) -> list:
    """What running the script on the trial shows: implausible parameters, undefined outputs."""
    import mocaptutor as mt
    from .script.commands import Lint
    from .undefined import WARN_FRACTION, undefined_outputs

    try:
        result = mt.run(script, trial)
    except ScriptError as exc:
        return [Lint(exc.line, exc.column, exc.message, "error", script.source)]
    out = [Lint(0, 0, w, "warning", script.source) for w in result.setup.warnings]
    for u in undefined_outputs(result):
        if u.everywhere:
            out.append(Lint(u.line, 1, str(u), "error", script.source))
        elif u.fraction > WARN_FRACTION:
            out.append(Lint(u.line, 1, str(u), "warning", script.source))
    return out


# --------------------------------------------------------------------------- info


@subcommand
def add_info(sub):
    p = sub.add_parser(
        "info",
        help="what a trial holds: labels, frames, rate, units, gaps, subject parameters",
        epilog="example:\n  mocaptutor info data/real/cmu_39/39_01.c3d\n",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("trial", help="C3D file")
    return cmd_info


def cmd_info(args) -> int:
    from .io import read_c3d

    print(read_c3d(args.trial).info())
    return OK


# --------------------------------------------------------------------------- synth


@subcommand
def add_synth(sub):
    p = sub.add_parser(
        "synth",
        help="make a synthetic trial (with ground truth) and save it as C3D",
        epilog="example:\n  mocaptutor synth walk -o walk.c3d --seconds 2 --rate 100 --noise-mm 1 --seed 3\n",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("motion", help="motion name (walk, squat, straight_leg, ...)")
    p.add_argument("-o", "--output", required=True, help="C3D file to write")
    p.add_argument("--seconds", type=_number("positive"), default=None,
                   help="duration in seconds (default: the motion's own, e.g. 2 for walk)")
    p.add_argument("--rate", type=_number("positive"), default=120.0, help="frames per second (default 120)")
    p.add_argument("--noise-mm", type=_number("nonneg"), default=0.0,
                   help="Gaussian noise, standard deviation per coordinate, mm (default 0)")
    p.add_argument("--markers", choices=("full", "cluster", "both"), default="full",
                   help="marker set: full (one marker per landmark), cluster (rigid clusters) or both "
                   "(default full)")
    p.add_argument("--seed", type=_count, default=0,
                   help="random seed, a whole number >= 0 (default 0); the same seed gives the same trial")
    return cmd_synth


def cmd_synth(args) -> int:
    try:
        from .synth.motions import MOTIONS
        from .synth.perform import perform, save
    except ImportError:
        raise DataError("the synthetic performer (mocaptutor.synth) is not available in this installation") from None
    from .io.safe import atomic_output

    if args.motion not in MOTIONS:
        raise UsageError(f"unknown motion {args.motion!r}; choose one of {', '.join(sorted(MOTIONS))}")
    if not args.output.lower().endswith(".c3d"):
        raise UsageError(f"{args.output}: the output must be a .c3d file")
    perf = perform(args.motion, seconds=args.seconds, rate=args.rate, noise_mm=args.noise_mm,
                                markers=args.markers, seed=args.seed)
    with atomic_output(args.output, suffix=".c3d") as tmp:
        save(perf, tmp)
    _say(args, f"{args.output}: {perf}")
    return OK


# --------------------------------------------------------------------------- calibrate

from .calibrate_cli import add_calibrate_command  # noqa: E402  (section 13.5.6)

subcommand(add_calibrate_command)


# --------------------------------------------------------------------------- main


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every registered sub-command."""
    from . import __version__

    parser = argparse.ArgumentParser(
        prog="mocaptutor",
        description="The simple motion processor (Gleicher, section 13.5): scripts of building "
        "blocks turn motion-capture markers into virtual markers with frames, then joint angles.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"mocaptutor {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the traceback of an error")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bar or messages")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for add in _SUBCOMMANDS:
        before = set(sub.choices)
        handler = add(sub)
        (name,) = [n for n in sub.choices if n not in before]
        sub.choices[name].set_defaults(handler=handler)
        # -q/--debug also after the sub-command
        sub.choices[name].add_argument("-q", "--quiet", action="store_true", default=argparse.SUPPRESS,
                                       help="no progress bar or messages")
        sub.choices[name].add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                                       help="show the traceback of an error")
    return parser


def _error(msg: str) -> None:
    print(f"mocaptutor: error: {msg}", file=sys.stderr)


def main(argv=None) -> int:
    """Entry point of the ``mocaptutor`` command; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)  # exits with 2 on usage errors
    try:
        return int(args.handler(args) or OK)
    except SystemExit:
        raise
    except BrokenPipeError:  # e.g. `mocaptutor info x.c3d | head`
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass
        return OK
    except KeyboardInterrupt:
        _error("interrupted")
        return 130
    except Exception as exc:
        code, msg = _classify(exc)
        _error(msg)
        if getattr(args, "debug", False):
            import traceback

            traceback.print_exception(exc)
        return code


def _classify(exc: BaseException):
    """Exit status and one-line message of an exception."""
    if isinstance(exc, SingularError):  # undefined frames are a property of the data, as for --fill report
        return DATA, str(exc)
    if isinstance(exc, (UsageError, ScriptError)):
        return USAGE, str(exc)
    if isinstance(exc, DataError):
        return DATA, str(exc)
    if isinstance(exc, OSError):
        where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        return DATA, f"{where}{exc.strerror or exc}"
    return INTERNAL, f"internal error: {type(exc).__name__}: {exc} (rerun with --debug for the traceback)"


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
