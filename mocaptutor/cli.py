"""The ``mocaptutor`` command.

Sub-commands: ``run`` (a script over trials, to C3D, BVH or CSV, in several
processes with ``--jobs``), ``check`` (lint a script), ``info`` (what a trial
holds), ``synth`` (a synthetic trial), ``calibrate`` (section 13.5.6) and
``lessons`` (copy the notebooks, start JupyterLab). A SCRIPT or TRIAL that is
not a file here may name a shipped one; a file always wins. Each sub-command is one function decorated with :func:`subcommand`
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
    examples: (a name that is not a file here is a shipped script or trial)
      mocaptutor lessons                        # copy the lessons to ./mocaptutor-lessons, open JupyterLab
      mocaptutor info PiG_Motion3_FF
      mocaptutor check chapter_leg --trial walk
      mocaptutor run chapter_leg walk -o walk.bvh
      mocaptutor run chapter_leg walk -o walk.c3d --param thigh=16
      mocaptutor run chapter_leg synthetic -o out/ --format csv --jobs 2
      mocaptutor synth walk -o walk.c3d --seconds 2 --noise-mm 1
      mocaptutor calibrate full_body calibration --known truth --free root_tilt hip_width knee_offset -o fitted.mcs
      mocaptutor calibrate full_body rom --method self -o fitted.mcs

    environment: MOCAPTUTOR_DATA=DIR uses DIR (laid out like the shipped data: scripts/,
    synthetic/, real/) instead of the data inside the package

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
    """An argparse type: a finite float that is ``positive`` or ``nonneg`` (>= 0)."""
    def parse(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        ok = {"positive": v > 0, "nonneg": v >= 0}[kind] and math.isfinite(v)
        if not ok:
            want = {"positive": "a finite number > 0", "nonneg": "a finite number >= 0"}[kind]
            raise argparse.ArgumentTypeError(f"expected {want}, got {text!r}")
        return v
    parse.__name__ = kind + " number"
    return parse


def _tol(text):
    """An argparse type: the singular tolerance, checked as every tolerance is (:func:`tokens.check_tol`)."""
    from .tokens import check_tol

    try:
        return check_tol(float(text), "the tolerance")
    except ValueError as exc:
        msg = f"expected a number, got {text!r}" if "convert" in str(exc) else str(exc)
        raise argparse.ArgumentTypeError(msg) from None


def _count(text, least=0):
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if v < least:
        raise argparse.ArgumentTypeError(f"expected a whole number >= {least}, got {text!r}")
    return v


def _command(sub, name, **kw):
    """A subcommand's parser; its ``epilog`` (the examples) keeps its line breaks."""
    return sub.add_parser(name, formatter_class=argparse.RawDescriptionHelpFormatter, **kw)


@subcommand
def add_run(sub):
    p = _command(
        sub, "run",
        help="run a script over one or more trials and write the result",
        description="Run a script over trials. The output's extension picks the format "
        "(.c3d: the trial plus virtual markers, axes and angles; .bvh: skeleton and motion; "
        ".csv: one row per frame). With several trials, or when OUT is a directory, each "
        "result goes to OUT/<trial>-<script>.<format>, with OUT/summary.csv (one row per trial: "
        "frames, undefined frames per virtual marker, singular frames per command, time). "
        "SCRIPT and TRIAL may name shipped ones where no such file exists; a TRIAL may be a "
        "directory (its .c3d files) or a shipped group (synthetic, real, btk_pig_lowerbody, cmu_39).",
        epilog="examples:\n"
        "  mocaptutor run leg.mcs walk.c3d -o walk.bvh --order ZXY --up y\n"
        "  mocaptutor run leg.mcs a.c3d b.c3d -o results/ --format c3d --param thigh=16\n"
        "  mocaptutor run chapter_leg walk -o walk.bvh\n"
        "  mocaptutor run chapter_leg trials/ synthetic -o results/ --jobs 2\n",
    )
    p.add_argument("script", help="script file (.mcs), or a shipped script's name")
    p.add_argument("trials", nargs="+", metavar="TRIAL",
                   help="C3D trial(s), directories of them, shipped trials' names or groups")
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
    p.add_argument("--tol", type=_tol, default=None,
                   help="singular tolerance (a sine in (0, 1)), overriding the script's")
    p.add_argument("--order", default="ZXY", help="BVH rotation channel order (default ZXY)")
    p.add_argument("--up", choices=("y", "z"), default="y", help="the lab's up axis, for BVH (default y)")
    p.add_argument("--scale", type=_number("positive"), default=1.0, help="BVH length scale (default 1)")
    p.add_argument("--fill", choices=("hold", "interpolate", "report"), default="hold",
                   help="BVH frames with an undefined pose: hold the last good one, interpolate, "
                   "or report them as an error (default hold)")
    p.add_argument("--axis-length", type=_number("positive"), default=None,
                   help="length of the C3D axis-tip points in the script's units (default 100 mm)")
    add_batch_options(p)
    return cmd_run


def _outputs(args, trials, stem, force_dir=False):
    out = Path(args.output)
    as_dir = force_dir or len(trials) > 1 or out.is_dir() or args.output.endswith(os.sep)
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
        raise UsageError(f"{args.output}: {len(trials)} trials cannot go to one {out.suffix} file; give a "
                         f"directory (e.g. -o results/ --format {out.suffix[1:].lower()}) or one trial")
    fmt = args.format or "c3d"
    names = [out / f"{Path(t).stem}-{stem}.{fmt}" for t in trials]
    dup = {n.name for n in names if names.count(n) > 1}
    if dup:
        raise UsageError(f"two trials would write the same output: {', '.join(sorted(dup))}")
    return names, True


def cmd_run(args) -> int:
    script_file = resolve_script(args, args.script)
    script = _load_script(script_file)
    params = dict(args.param)
    unknown = [k for k in params if k not in script.params]
    if unknown:
        known = ", ".join(script.params) or "none"
        raise UsageError(f"{args.script}: no parameter {', '.join(unknown)} (the script has: {known})")
    trials, several = resolve_trials(args, args.trials)
    outs, as_dir = _outputs(args, trials, Path(script_file).stem, force_dir=several)
    if as_dir:
        try:
            Path(args.output).mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise DataError(f"{args.output}: cannot make the directory: {exc.strerror or exc}") from None
    return run_trials(args, script_file, trials, outs, params, summary=_summary_path(args, as_dir))


def _load_script(path):
    import mocaptutor as mt

    if not os.path.isfile(path):
        raise UsageError(f"{path}: no such script file")
    return mt.load_script(path)


# --------------------------------------------------------------------------- check


@subcommand
def add_check(sub):
    p = _command(
        sub, "check",
        help="lint a script: syntax, markers missing from a trial, unused parameters, book punctuation",
        description="Print one 'file:line:col: severity: message' line per finding. "
        "Exit status 1 when there is an error (the script does not parse, or the trial lacks a "
        "marker it reads), 0 when there are only warnings or nothing; with --strict warnings count too.",
        epilog="example:\n  mocaptutor check chapter_leg --trial walk\n",
    )
    p.add_argument("script", help="script file (.mcs), or a shipped script's name")
    p.add_argument("--trial", default=None, help="C3D trial (or a shipped trial's name) whose markers the script must find")
    p.add_argument("--strict", action="store_true", help="exit 1 on warnings too")
    return cmd_check


def cmd_check(args) -> int:
    import mocaptutor as mt
    from .io import read_c3d

    args.script = resolve_script(args, args.script)
    if not os.path.isfile(args.script):
        raise UsageError(f"{args.script}: no such script file")
    try:
        text = Path(args.script).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise UsageError(f"{args.script}: cannot read: {exc}") from None
    trial = read_c3d(resolve_trial(args, args.trial)) if args.trial else None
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
    p = _command(
        sub, "info",
        help="what a trial holds: labels, frames, rate, units, gaps, subject parameters",
        epilog="example:\n  mocaptutor info 39_01\n",
    )
    p.add_argument("trial", help="C3D file, or a shipped trial's name")
    return cmd_info


def cmd_info(args) -> int:
    from .io import read_c3d

    print(read_c3d(resolve_trial(args, args.trial)).info())
    return OK


# --------------------------------------------------------------------------- synth


@subcommand
def add_synth(sub):
    p = _command(
        sub, "synth",
        help="make a synthetic trial (with ground truth) and save it as C3D",
        epilog="example:\n  mocaptutor synth walk -o walk.c3d --seconds 2 --rate 100 --noise-mm 1 --seed 3\n",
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


# --------------------------------------------------------------------------- shipped names
# A SCRIPT or TRIAL argument that is not a file here may name a shipped script or trial
# (mocaptutor.paths); a file always wins, and the command says which one it used.


def resolve_script(args, text) -> str:
    """The script file for a SCRIPT argument: the file, else the shipped script of that name."""
    return _resolve(args, text, "script")


def resolve_trial(args, text) -> str:
    """The trial file for a TRIAL argument: the file, else the shipped trial of that name."""
    return _resolve(args, text, "trial")


def _resolve(args, text, kind):
    from . import paths

    text = str(text)
    if not paths.is_name(text):  # a path: the reader says if it is missing
        return text
    try:
        found = (paths.script_path if kind == "script" else paths.trial_path)(text)
    except DataError as exc:  # no shipped one of that name
        if os.path.exists(text):
            return text
        raise (UsageError(str(exc)) if kind == "script" else exc) from None
    if os.path.exists(text):
        _say(args, f"{text}: using the file here, not the shipped {kind} of that name")
        return text
    _say(args, f"{text}: no such file here; using the shipped {kind} {found}")
    return str(found)


def resolve_trials(args, items):
    """Trial files for TRIAL arguments that may also be directories or shipped groups.

    Returns
    -------
    list of str, bool
        The files, and whether some argument stood for several (a directory or a group).
    """
    from . import paths

    files, several = [], False
    for text in map(str, items):
        if os.path.isdir(text):
            found = sorted(str(p) for p in Path(text).glob("*.c3d"))
            if not found:
                raise DataError(f"{text}: no .c3d files in this directory")
            files += found
            several = True
        elif not os.path.exists(text) and paths.is_name(text) and text in paths.trial_groups():
            found = [str(p) for p in paths.shipped_trials(text).values()]
            _say(args, f"{text}: no such directory here; using the {len(found)} shipped trials of "
                       f"{text} in {paths.data_dir()}")
            files += found
            several = True
        else:
            files.append(resolve_trial(args, text))
    return files, several


# --------------------------------------------------------------------------- batches
# `mocaptutor run` over many trials: worker processes (mocaptutor.batch), one progress bar,
# one line per trial, a summary CSV.


def add_batch_options(p):
    p.add_argument("-j", "--jobs", type=_positive_int, default=1, metavar="N",
                   help="process the trials in N processes (default 1)")
    p.add_argument("--summary", default=None, metavar="CSV",
                   help="write the summary table here (default OUT/summary.csv when OUT is a directory)")


def _positive_int(text):
    return _count(text, least=1)


def _summary_path(args, as_dir):
    if args.summary:
        return args.summary
    return str(Path(args.output) / "summary.csv") if as_dir else None


def run_trials(args, script_file, trials, outs, params, summary=None) -> int:
    """Process ``trials`` into ``outs`` (mocaptutor.batch) and print one line per trial; exit status."""
    from .batch import Job, process, run_batch, write_summary

    from .io import read_c3d

    options = (("order", args.order), ("scale", args.scale), ("up", args.up), ("fill", args.fill),
               ("axis_length", args.axis_length))
    static = None
    if args.static:
        static = resolve_trial(args, args.static)
        read_c3d(static)  # a static trial that cannot be read is the command's error, not each trial's
    jobs = [Job(script=str(script_file), trial=str(t), output=str(o), params=tuple(params.items()),
                singular=args.singular, tol=args.tol, options=options, static=static,
                param_units=args.param_units) for t, o in zip(trials, outs)]
    inputs = [script_file] + list(trials) + ([static] if static else [])
    if summary is not None:
        from .io.safe import refuse_overwrite

        refuse_overwrite(summary, inputs)
    if len(jobs) == 1:  # one trial: its error is the command's error (after its notes)
        done = [process(jobs[0])]
        s = done[0]
        if not s.ok:
            for line in [] if args.quiet else s.notes:
                print(line, file=sys.stderr)
            raise (UsageError if s.error_kind == "script" else DataError)(s.error)
        _report_trial(args, s, None)
        if summary is not None:
            write_summary(done, summary, inputs=inputs)
        return OK
    bar = None
    if not args.quiet:
        from tqdm import tqdm

        bar = tqdm(total=len(jobs), unit="trial", file=sys.stderr)
    try:
        done = run_batch(jobs, n_jobs=args.jobs, on_done=lambda s: _report_trial(args, s, bar))
    finally:
        if bar is not None:
            bar.close()
    if summary is not None:
        write_summary(done, summary, inputs=inputs)
        _say(args, f"{summary}: {len(done)} trials, {sum(s.ok for s in done)} ok")
    worst = OK
    for s in done:
        if not s.ok:
            worst = max(worst, USAGE if s.error_kind == "script" else DATA)
    return worst


def _report_trial(args, s, bar):
    """Print one trial's singular notes and summary line (through the bar, so they never cut it)."""
    lines = [] if args.quiet else list(s.notes)
    lines.append(s.line() if s.ok else f"mocaptutor: error: {s.trial}: {s.error}")
    if s.ok and args.quiet:
        lines = []
    for line in lines:
        if bar is not None:
            bar.write(line, file=sys.stderr)
        else:
            print(line, file=sys.stderr)
    if bar is not None:
        bar.update(1)


# --------------------------------------------------------------------------- lessons


@subcommand
def add_lessons(sub):
    p = _command(
        sub, "lessons",
        help="copy the lesson notebooks into a folder and open them in JupyterLab",
        description="Copy the lesson notebooks into DIR (default ./mocaptutor-lessons) and start "
        "JupyterLab there. A notebook you changed is never overwritten: a later run copies nothing "
        "and says what --update would do; --update adds new lessons and refreshes the ones you "
        "have not changed. As root, Jupyter is given --allow-root. Options after -- go to Jupyter: "
        "mocaptutor lessons [DIR] [options] -- [JUPYTER_OPTIONS].",
        epilog="examples:\n"
        "  mocaptutor lessons\n"
        "  mocaptutor lessons ~/course --notebook\n"
        "  mocaptutor lessons ~/course --update --no-launch\n"
        "  mocaptutor lessons ~/course -- --no-browser --ip=0.0.0.0 --port=8888   # in a container\n",
    )
    p.add_argument("directory", nargs="?", default="mocaptutor-lessons", metavar="DIR",
                   help="where the notebooks go (default ./mocaptutor-lessons)")
    p.add_argument("--update", action="store_true",
                   help="add new lessons and refresh those you have not changed")
    p.add_argument("--no-launch", action="store_true", help="only copy; do not start Jupyter")
    p.add_argument("--notebook", action="store_true", help="open Notebook 7 instead of JupyterLab")
    p.set_defaults(jupyter_args=[])  # what follows `--` (split off in main: see jupyter_options)
    return cmd_lessons


def jupyter_options(argv):
    """``(argv, options for Jupyter)``: for ``mocaptutor lessons``, what follows ``--`` goes to Jupyter."""
    if "lessons" in argv and "--" in argv[argv.index("lessons"):]:
        i = argv.index("--", argv.index("lessons"))
        return argv[:i], argv[i + 1:]
    return argv, []


def cmd_lessons(args) -> int:
    from . import workspace

    report = workspace.copy_lessons(args.directory, update=args.update)
    for line in report.lines():
        _say(args, line)
    if args.no_launch:
        return OK
    return workspace.launch(args.directory, notebook=args.notebook, first=report.first, extra=args.jupyter_args)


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
    argv, jupyter = jupyter_options(list(sys.argv[1:] if argv is None else argv))
    args = parser.parse_args(argv)  # exits with 2 on usage errors
    if jupyter:
        args.jupyter_args = jupyter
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
