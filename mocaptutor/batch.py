"""A script over many trials, in several processes, with one summary per trial.

:func:`run_batch` reads each trial, runs the script (:func:`mocaptutor.run`),
writes the result and hands back a :class:`TrialSummary`: frames, undefined
frames of each virtual marker, singular frames of each ``orient``/``chord``
command, the time it took and, when it failed, the error. With ``jobs > 1`` the
trials go to a pool of processes (:mod:`concurrent.futures`); each trial's
output is the same file, byte for byte, whatever the number of processes.
:func:`write_summary` writes the summaries as a CSV table. The ``mocaptutor run``
command is a thin layer over both.
"""
from __future__ import annotations

import concurrent.futures
import csv
import io
import multiprocessing
import time
from dataclasses import dataclass, field
from pathlib import Path


from .errors import DataError, MocaptutorError, ScriptError, SingularError

__all__ = ["Job", "TrialSummary", "run_batch", "process", "write_summary"]


@dataclass(frozen=True)
class Job:
    """One trial to process: everything a worker process needs, as plain values.

    Attributes
    ----------
    script : str
        Path of the script file.
    trial : str
        Path of the C3D trial.
    output : str
        File to write; its extension picks the format (``.c3d``, ``.bvh``, ``.csv``).
    params : tuple of (str, float)
        Parameter values replacing the script's and the trial's.
    singular, tol : str or None, float or None
        Singular policy and tolerance overriding the script's.
    options : tuple of (str, value)
        Writer options: ``order``, ``scale``, ``up``, ``fill`` (BVH), ``axis_length`` (C3D).
    static : str or None
        Path of a static trial for the script's static step (:func:`mocaptutor.run`'s ``static=``);
        the summary's notes then start with the parameter table.
    param_units : str
        Unit of the angle parameters stored in the trials (``'rad'`` or ``'deg'``).
    """

    script: str
    trial: str
    output: str
    params: tuple = ()
    singular: str | None = None
    tol: float | None = None
    options: tuple = ()
    static: str | None = None
    param_units: str = "rad"

    @property
    def name(self) -> str:
        """The trial's name: its file name without the extension."""
        return Path(self.trial).stem


@dataclass
class TrialSummary:
    """What processing one trial gave.

    Attributes
    ----------
    trial : str
        The trial's name (file name without extension).
    source, output : str
        Paths of the trial read and of the file written.
    frames : int
        Frames in the trial (0 when it could not be read).
    seconds : float
        Wall time to read, run and write.
    undefined : dict of str to int
        Per output (each joint with a parent and each named ``angles`` output; the
        virtual markers when the script has neither: :mod:`mocaptutor.undefined`),
        the frames where it is undefined (NaN).
    singular : dict of str to int
        Per ``orient`` or ``chord`` command, keyed ``'LINE:MARKER'``, the frames it
        found singular (whatever the policy then did with them).
    undefined_frames : int
        Frames where any output is undefined.
    notes : list of str
        What to print before the summary line, each naming the trial: the parameter
        table (with a static trial), the parameters' notes and warnings, one line per
        singular report (:class:`~mocaptutor.result.SingularReport`), and a warning for
        each output undefined in more than 10% of the frames.
    error : str or None
        The error message when the trial failed (nothing was written).
    error_kind : str or None
        ``'script'`` (the script, its parameters or an option does not fit the
        trial) or ``'data'`` (the trial cannot be read, the output cannot be written).
    """

    trial: str
    source: str
    output: str
    frames: int = 0
    seconds: float = 0.0
    undefined: dict = field(default_factory=dict)
    singular: dict = field(default_factory=dict)
    undefined_frames: int = 0
    notes: list = field(default_factory=list)
    error: str | None = None
    error_kind: str | None = None

    @property
    def ok(self) -> bool:
        return self.error is None

    def line(self) -> str:
        """One line naming the trial: what happened to it."""
        if not self.ok:
            return f"{self.trial}: failed: {self.error}"
        sing = sum(self.singular.values())
        where = ", ".join(f"line {k.split(':')[0]}" for k, v in self.singular.items() if v)
        s = f"{self.trial}: {self.frames} frames, {self.undefined_frames} undefined"
        s += f", {sing} singular ({where})" if sing else ", 0 singular"
        return s + f" -> {self.output} ({self.seconds:.2f} s)"


class _OptionError(ScriptError):
    """A writer option that cannot be (an impossible BVH rotation order): a usage error."""

    def __str__(self):
        return self.message


def _write(result, job: Job) -> None:
    from .io import write_bvh, write_c3d, write_csv

    opts = dict(job.options)
    ext = Path(job.output).suffix.lower()
    inputs = [job.script, job.trial]
    if ext == ".bvh":
        bvh = {k: opts[k] for k in ("order", "scale", "up", "fill") if k in opts}
        try:
            write_bvh(result, job.output, inputs=inputs, **bvh)
        except ValueError as exc:  # an impossible rotation order: the option, not the data
            raise _OptionError(str(exc)) from None
    elif ext == ".csv":
        write_csv(result, job.output, inputs=inputs)
    elif ext == ".c3d":
        write_c3d(result, job.output, axis_length=opts.get("axis_length"), inputs=inputs)
    else:
        raise DataError(f"{job.output}: unknown output format; use .c3d, .bvh or .csv")


def _summarise(result, script, summary: TrialSummary, show_table: bool) -> None:
    """Fill in the summary from the result; DataError when an output is undefined in every frame."""
    import textwrap

    from .undefined import WARN_FRACTION, undefined_counts, undefined_outputs

    name = summary.trial
    summary.frames = result.n_frames
    summary.undefined, bad_any = undefined_counts(result)
    summary.undefined_frames = int(bad_any.sum())
    for c in script.commands:
        if c.kind in ("orient", "chord"):
            summary.singular.setdefault(f"{c.line}:{c.target}", 0)
    setup = result.setup
    if show_table:
        summary.notes.append(f"{name}: parameters\n" + textwrap.indent(setup.table_text(), "  "))
    summary.notes += [f"{name}: note: {n}" for n in setup.notes]
    summary.notes += [f"{name}: warning: {w}" for w in setup.warnings]
    for rep in result.reports:
        key = f"{rep.line}:{rep.marker}"
        summary.singular[key] = summary.singular.get(key, 0) + len(rep.frames)
        summary.notes.append(f"{name}: {Path(script.source).name}: {rep}")
    undefined = undefined_outputs(result)
    summary.notes += [f"{name}: warning: {u}" for u in undefined if not u.everywhere and u.fraction > WARN_FRACTION]
    dead = [u for u in undefined if u.everywhere]
    if dead:
        more = f" (and {len(dead) - 1} more output{'s' if len(dead) > 2 else ''})" if len(dead) > 1 else ""
        raise DataError(f"{summary.source}: {dead[0]}{more}; nothing written")


def process(job: Job, raise_errors: bool = False) -> TrialSummary:
    """Read, run and write one trial.

    Parameters
    ----------
    job : Job
    raise_errors : bool
        Raise a mocaptutor error instead of recording it in the summary.

    Returns
    -------
    TrialSummary
    """
    from .io import read_c3d
    from .runner import run
    from .script import load_script

    summary = TrialSummary(trial=job.name, source=job.trial, output=job.output)
    t0 = time.perf_counter()
    try:
        script = load_script(job.script)
        static = read_c3d(job.static) if job.static else None
        trial = read_c3d(job.trial)
        result = run(script, trial, params=dict(job.params), singular=job.singular, tol=job.tol,
                     static=static, param_units=job.param_units)
        _summarise(result, script, summary, show_table=static is not None)
        _write(result, job)
    except (MocaptutorError, OSError) as exc:
        if raise_errors:
            raise
        summary.error = str(exc) if not isinstance(exc, OSError) else f"{exc.filename or job.output}: {exc.strerror or exc}"
        # a singular frame under the error policy is a property of the data, as for --fill report
        summary.error_kind = "script" if isinstance(exc, ScriptError) and not isinstance(exc, SingularError) else "data"
    summary.seconds = time.perf_counter() - t0
    return summary


def run_batch(jobs, n_jobs: int = 1, on_done=None) -> list:
    """Process every job, in ``n_jobs`` processes.

    Parameters
    ----------
    jobs : sequence of Job
    n_jobs : int
        Number of worker processes; 1 processes the trials here, one after another.
    on_done : callable, optional
        Called with each :class:`TrialSummary` as soon as its trial is done (in
        the order they finish), in this process: the place to print.

    Returns
    -------
    list of TrialSummary
        In the order of ``jobs``.
    """
    jobs = list(jobs)
    if n_jobs < 1:
        raise ValueError(f"n_jobs must be at least 1, got {n_jobs}")
    out = [None] * len(jobs)
    if n_jobs == 1 or len(jobs) < 2:
        for i, job in enumerate(jobs):
            out[i] = process(job)
            if on_done:
                on_done(out[i])
        return out
    # spawn: the workers start clean (no copy of this process's threads, e.g. a progress bar's)
    ctx = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(max_workers=min(n_jobs, len(jobs)), mp_context=ctx) as pool:
        futures = {pool.submit(process, job): i for i, job in enumerate(jobs)}
        try:
            for fut in concurrent.futures.as_completed(futures):
                i = futures[fut]
                out[i] = fut.result()
                if on_done:
                    on_done(out[i])
        except BaseException:
            for fut in futures:
                fut.cancel()
            raise
    return out


def summary_table(summaries) -> str:
    """The summaries as CSV text: one row per trial.

    Columns: ``trial, source, output, status, frames, seconds, undefined_frames``,
    then ``undefined:MARKER`` for every virtual marker and ``singular:LINE:MARKER``
    for every ``orient``/``chord`` command (in the order first met; empty where a
    trial failed).
    """
    summaries = list(summaries)
    und, sing = {}, {}
    for s in summaries:
        und.update(dict.fromkeys(s.undefined))
        sing.update(dict.fromkeys(s.singular))
    head = ["trial", "source", "output", "status", "frames", "seconds", "undefined_frames"]
    head += [f"undefined:{k}" for k in und] + [f"singular:{k}" for k in sing]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(head)
    for s in summaries:
        row = [s.trial, s.source, s.output if s.ok else "", "ok" if s.ok else f"error: {s.error}",
               s.frames, f"{s.seconds:.4f}", s.undefined_frames if s.ok else ""]
        row += [s.undefined.get(k, "") if s.ok else "" for k in und]
        row += [s.singular.get(k, "") if s.ok else "" for k in sing]
        w.writerow(row)
    return buf.getvalue()


def write_summary(summaries, path, inputs=()) -> None:
    """Write :func:`summary_table` to ``path`` (atomically; never over one of ``inputs``)."""
    from .io.safe import write_text

    write_text(path, summary_table(summaries), inputs=inputs)
