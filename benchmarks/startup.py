"""Start-up and batch figures: how long until the first trial is read, and trials per second.

6. *Start-up*: wall time of a fresh ``python -c`` that imports mocaptutor and
   reads one shipped trial (``mt.read_c3d`` on the synthetic walk), against
   ``python -c pass`` on the same interpreter; also ``import numpy`` (which
   any reading of a trial needs) and ``import mocaptutor`` alone. Each is run many times in turn; the figures are the best (the rest
   were slowed by something else) and the median. The goal is on the best
   difference of wall times; the CPU time of the child (user + system, from
   ``os.wait4``) is shown beside it, since on a busy machine it says more.
7. *Batches*: ``mocaptutor -q run SCRIPT GROUP -o DIR --jobs N``, the command
   as a user types it (start-up and worker processes included), on the shipped
   synthetic trials (``chapter_leg``, 8 trials) and the shipped Plug-in Gait
   trials (``chapter_on_pig_markers``, 4 trials), at ``--jobs`` 1 and 2:
   trials per second from the best wall time, the trials written (the
   Frankenstein pose is refused: no output is defined in any of its frames),
   and the time spent in the trials themselves (the ``seconds`` column of the
   summary CSV, added up).
"""
from __future__ import annotations

import csv
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

GOAL_IMPORT_READ_S = 0.15  # import mocaptutor + first read_c3d, over python -c pass

#: (label, script, group of shipped trials)
BATCHES = (("synthetic", "chapter_leg", "synthetic"), ("real (Plug-in Gait)", "chapter_on_pig_markers",
                                                       "btk_pig_lowerbody"))

TABLES = {
    "startup": ("6. Start-up: a fresh Python that imports mocaptutor and reads a trial", [
        ("what", "command", "{}"), ("best_s", "best s", "{:.3f}"), ("median_s", "median s", "{:.3f}"),
        ("over_best_s", "over `pass`, best", "{:.3f}"), ("over_median_s", "over `pass`, median", "{:.3f}"),
        ("cpu_best_s", "CPU s, best", "{:.3f}"), ("cpu_over_best_s", "CPU over `pass`", "{:.3f}"),
        ("runs", "runs", "{}")]),
    "batch": ("7. Batches: mocaptutor run over the shipped trials", [
        ("set", "trials", "{}"), ("script", "script", "{}"), ("n", "n", "{}"), ("ok", "written", "{}"),
        ("jobs", "--jobs", "{}"),
        ("best_s", "wall s", "{:.2f}"), ("trials_per_s", "trials/s", "{:.2f}"),
        ("in_trials_s", "in the trials s", "{:.2f}"), ("runs", "runs", "{}")]),
}


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    env.pop("MOCAPTUTOR_DATA", None)
    return env


def _wall(cmd, env, cwd, ok=(0,)) -> float:
    return _timed(cmd, env, cwd, ok)[0]


def _timed(cmd, env, cwd, ok=(0,)):
    """(wall seconds, CPU seconds: user + system) of a child process run to its end."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, env=env, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if hasattr(os, "wait4"):
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
        proc.returncode = os.waitstatus_to_exitcode(status)
        cpu = usage.ru_utime + usage.ru_stime
    else:  # no rusage of a child here: CPU time unknown
        proc.wait()
        wall, cpu = time.perf_counter() - t0, float("nan")
    if proc.returncode not in ok:
        raise subprocess.CalledProcessError(proc.returncode, cmd)
    return wall, cpu


def startup(runs: int = 20, log=print) -> list:
    """Rows of table 4: ``python -c pass``, ``import mocaptutor``, import + first ``read_c3d``."""
    env, cwd = _env(), tempfile.gettempdir()  # not the source tree: nothing found by accident
    walk = str(ROOT / "data" / "synthetic" / "walk.c3d")
    cases = [("python -c pass", "pass"), ("import numpy", "import numpy"), ("import mocaptutor", "import mocaptutor"),
             ("import mocaptutor; read_c3d(walk)", f"import mocaptutor as mt; mt.read_c3d({walk!r})")]
    times = {label: [] for label, _ in cases}
    cpu = {label: [] for label, _ in cases}
    for code in (c for _, c in cases):  # warm the file cache and the .pyc files
        _wall([sys.executable, "-c", code], env, cwd)
    for _ in range(runs):  # interleaved, so a busy moment slows all alike
        for label, code in cases:
            w, c = _timed([sys.executable, "-c", code], env, cwd)
            times[label].append(w)
            cpu[label].append(c)
    base, cbase = times["python -c pass"], cpu["python -c pass"]
    rows = []
    for label, _ in cases:
        t = times[label]
        rows.append({"what": label, "best_s": min(t), "median_s": statistics.median(t),
                     "over_best_s": min(t) - min(base), "over_median_s": statistics.median(t) - statistics.median(base),
                     "cpu_best_s": min(cpu[label]), "cpu_over_best_s": min(cpu[label]) - min(cbase), "runs": runs})
    log(f"start-up: import + read_c3d {rows[-1]['over_best_s']:.3f} s over python -c pass (best of {runs})")
    return rows


def batches(runs: int = 3, jobs=(1, 2), log=print) -> list:
    """Rows of table 5: each shipped set at each ``--jobs``."""
    from mocaptutor import paths

    env, rows = _env(), []
    with tempfile.TemporaryDirectory() as tmp:
        for label, script, group in BATCHES:
            n = len(paths.shipped_trials(group))
            for j in jobs:
                walls, inside = [], []
                for k in range(runs):
                    out = Path(tmp) / f"{group}-{j}-{k}"
                    cmd = [sys.executable, "-m", "mocaptutor.cli", "-q", "run", script, group, "-o", str(out),
                           "--jobs", str(j)]
                    walls.append(_wall(cmd, env, tmp, ok=(0, 3)))  # 3: some trial refused (see "ok")
                    with open(out / "summary.csv", newline="") as f:
                        table = list(csv.DictReader(f))
                    inside.append(sum(float(r["seconds"]) for r in table))
                    written = sum(r["status"] == "ok" for r in table)
                best = min(walls)
                rows.append({"set": label, "script": script, "n": n, "ok": written, "jobs": j, "best_s": best,
                             "trials_per_s": n / best, "in_trials_s": min(inside), "runs": runs})
                log(f"batch {label} --jobs {j}: {n / best:.2f} trials/s")
    return rows


#: runs of the start-up measurement that a verdict needs (the quick run makes fewer)
GOAL_RUNS = 20


def goals(res, add) -> None:
    """Add this module's goals through ``add(text, figure, ok)`` (none when start-up was not measured)."""
    rows = res.get("startup") or []
    r = next((x for x in rows if "read_c3d" in x["what"]), None)
    if r is None:
        return
    text = f"import mocaptutor + first read_c3d <= {GOAL_IMPORT_READ_S:g} s over python -c pass"
    figure = f"{r['over_best_s']:.3f} s (median {r['over_median_s']:.3f} s; CPU {r['cpu_over_best_s']:.3f} s)"
    if r["runs"] < GOAL_RUNS:
        add(text, figure + f", {r['runs']} runs (a verdict needs {GOAL_RUNS})", None)
    else:
        add(text, figure, r["over_best_s"] <= GOAL_IMPORT_READ_S)
