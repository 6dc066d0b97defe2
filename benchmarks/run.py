"""Speed and memory of mocaptutor on the full-body script and the synthetic performer.

Run from the repository root::

    python -m benchmarks                    # every measurement (a few minutes)
    python -m benchmarks --quick            # smallest sizes (what the tests run)
    python -m benchmarks --sizes 1000,10000 --markdown
    python -m benchmarks --write-results    # also write benchmarks/RESULTS.md

``python benchmarks/run.py`` takes the same options.

What is measured
----------------
1. Throughput of ``mt.run(script, trial, trace=False)`` (the batch setting) for
   each size. Each size runs in a fresh Python process, so the memory figures
   are that size's alone:

   * *peak RSS*: the child's maximum resident set size (``ru_maxrss`` from
     ``os.wait4``): interpreter, numpy, the input trial and the run;
   * *run alloc*: the peak of numpy's allocations during one run, from
     :mod:`tracemalloc` (numpy reports its buffers to it), in a separate run
     so that tracing does not slow the timed ones;
   * *trial*: the bytes of the input trial's marker arrays.

   Seconds are the best of several runs (``timeit``'s rule: the others were
   slowed down by something else); the median is shown next to it. Big trials
   are made by tiling a 1,000-frame synthetic walk, not by simulating them.
   The frame-at-a-time engine runs once at each of its sizes, in this process.
2. Latency of a parameter slider: :class:`mocaptutor.widgets.Explorer` on a
   walk with its truth, :meth:`~mocaptutor.widgets.Explorer.set_param`
   alternating two values; ``run + scene`` (re-run with ``previous=`` and the
   scene's buffers) and ``plots`` (the angle plots redrawn) from
   :attr:`~mocaptutor.widgets.Explorer.history`.
3. Cost of each command type per million frames: the script runs with a
   timer around each command (the runner's own code path) and the times are
   added up by type and scaled to 1M frames. Types the script does not use
   (copy, chord) and the primitives themselves are timed by calling
   :mod:`mocaptutor.frames` on arrays of the same shape. ``angles`` is
   :meth:`Result.angles` for every joint of the script.
4. The PNG encoder of the angle plots: the slider of section 2 (``thigh``) with
   :class:`mocaptutor.widgets.BandedPNG` (shipped) and with matplotlib's own
   ways to make the PNG from the same rendered figure (Pillow, which
   ``savefig`` uses, at its fastest level; ``matplotlib.image.imsave``;
   ``Figure.savefig``, which also redraws the whole figure). The hand-written
   encoder is kept only while these miss the plots goal.
5. The whole-skeleton fit, :func:`mocaptutor.ik.solve`, on the same tiled walk
   (1 mm noise, the full marker set; marker offsets from the synthetic
   calibration pose): frames per second, and how many times slower than the
   vector engine on the same trial. One run: it takes seconds per thousand frames.
6. and 7. Start-up (import and the first ``read_c3d``) and batch throughput of
   ``mocaptutor run --jobs N``: see :mod:`benchmarks.startup`.
"""
from __future__ import annotations

import argparse
import contextlib
import datetime as _dt
import io
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:  # ``python benchmarks/run.py`` from anywhere
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from benchmarks import startup  # noqa: E402  (tables 6 and 7)

SCRIPT = ROOT / "data" / "scripts" / "full_body.mcs"
RESULTS = Path(__file__).resolve().parent / "RESULTS.md"
BASE_FRAMES = 1000  # the synthetic walk that is tiled to make big trials
RATE = 100.0

DEFAULT_SIZES = (1_000, 10_000, 100_000, 1_000_000)
DEFAULT_FRAME_SIZES = (1_000, 10_000)
QUICK_SIZES = (1_000,)
QUICK_FRAME_SIZES = (1_000,)

# --- goals (a 2-core machine) -----------------------------------------------------------------
GOAL_100K_S = 0.25
GOAL_1M_S = 3.0
GOAL_1M_GB = 4.0
GOAL_LINEAR_EXPONENT = 1.10  # fitted exponent of seconds against frames, 10k..1M
GOAL_SPEEDUP_10K = 200.0
GOAL_SLIDER_MEDIAN_MS = 15.0
GOAL_SLIDER_P95_MS = 30.0
GOAL_PLOTS_MEDIAN_MS = 80.0

#: 1-minute load average above which the report says the machine was busy
BUSY_LOAD = 1.5

COMMAND_TYPES = ("position", "move", "orient", "rotate", "copy", "chord")


# --- the machine ------------------------------------------------------------------------------


def _read(path):
    try:
        return Path(path).read_text()
    except OSError:
        return ""


def machine() -> dict:
    """CPU, cores, RAM, Python, numpy, BLAS, the load average and the date."""
    cpu = platform.processor() or platform.machine()
    for line in _read("/proc/cpuinfo").splitlines():
        if line.lower().startswith("model name"):
            cpu = line.split(":", 1)[1].strip()
            break
    ram = None
    for line in _read("/proc/meminfo").splitlines():
        if line.startswith("MemTotal:"):
            ram = int(line.split()[1]) * 1024
            break
    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        usable = os.cpu_count()
    blas = "unknown"
    try:
        cfg = np.show_config(mode="dicts")["Build Dependencies"]["blas"]
        blas = f"{cfg.get('name', '?')} {cfg.get('version', '')}".strip()
    except Exception:  # older numpy: no dict mode
        pass
    try:
        import threadpoolctl

        pools = threadpoolctl.threadpool_info()
        if pools:
            blas += " (" + ", ".join(f"{p.get('internal_api')} {p.get('num_threads')} threads"
                                     for p in pools) + ")"
    except ImportError:
        pass
    import mocaptutor

    return {
        "date": _dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z"),
        "cpu": cpu,
        "cores": os.cpu_count(),
        "usable_cores": usable,
        "ram_gb": ram / 2**30 if ram else float("nan"),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "blas": blas,
        "mocaptutor": mocaptutor.__version__,
        "platform": platform.platform(),
        "load": load_average(),
    }


def load_average() -> tuple:
    try:
        return tuple(round(x, 2) for x in os.getloadavg())
    except OSError:
        return (float("nan"),) * 3


# --- the inputs -------------------------------------------------------------------------------


def base_performance(frames: int = BASE_FRAMES, seed: int = 1):
    """A synthetic walk with 1 mm noise (the full marker set) and its truth."""
    from mocaptutor import synth

    return synth.perform("walk", seconds=frames / RATE, rate=RATE, noise_mm=1.0, seed=seed)


def tiled_trial(n_frames: int, base=None):
    """A trial of ``n_frames`` frames: the base walk repeated (each marker a fresh C array)."""
    import mocaptutor as mt

    base = base or base_performance().trial
    F0 = base.n_frames
    reps = -(-n_frames // F0)
    markers = {k: np.ascontiguousarray(np.tile(v, (reps, 1))[:n_frames]) for k, v in base.markers.items()}
    return mt.Trial.from_arrays(markers, rate=base.rate, units=base.units)


def load_script():
    import mocaptutor as mt

    return mt.load_script(SCRIPT)


def _repeats(n_frames: int) -> int:
    return int(min(20, max(3, 2e6 // max(n_frames, 1))))


# --- 1. throughput ----------------------------------------------------------------------------


def _vector_child(n_frames: int, repeats: int) -> dict:
    """Body of the child process: build the trial, time the runs, trace one run's allocations."""
    import tracemalloc

    import mocaptutor as mt

    script = load_script()
    trial = tiled_trial(n_frames)
    trial_bytes = sum(v.nbytes for v in trial.markers.values())
    mt.run(script, tiled_trial(min(n_frames, 100)), trace=False)  # warm up imports and caches
    times = []
    result = None
    for _ in range(repeats):
        result = None  # free the last run before the next (one result alive at a time)
        t0 = time.perf_counter()
        result = mt.run(script, trial, trace=False)
        times.append(time.perf_counter() - t0)
    n_virtual = len(result.names)
    result = None
    tracemalloc.start()
    tracemalloc.reset_peak()
    result = mt.run(script, trial, trace=False)
    _, alloc_peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    kept = _unique_bytes(a for n in result.names for a in result.marker(n))
    return {"frames": n_frames, "times": times, "trial_bytes": trial_bytes, "alloc_peak": alloc_peak,
            "result_bytes": kept, "virtual_markers": n_virtual}


def _unique_bytes(arrays) -> int:
    """Bytes of distinct buffers (shared orientations once; broadcast identities not at all)."""
    seen = {}
    for a in arrays:
        if 0 in a.strides:
            continue
        seen[a.__array_interface__["data"][0]] = a.nbytes
    return sum(seen.values())


def run_child(n_frames: int, repeats: int) -> dict:
    """Run one throughput size in a fresh interpreter; add its peak RSS (``ru_maxrss``)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    cmd = [sys.executable, "-m", "benchmarks.run", "--child-vector", str(n_frames), "--repeats", str(repeats)]
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=out, stderr=err)
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        text, errors = out.read(), err.read()
    if proc.returncode != 0:
        raise RuntimeError(f"benchmark child for {n_frames} frames failed ({proc.returncode}):\n{errors}")
    rec = json.loads(text.strip().splitlines()[-1])
    rec["peak_rss"] = usage.ru_maxrss * 1024  # kilobytes on Linux
    return rec


def throughput(sizes, log=print) -> list:
    rows = []
    for n in sizes:
        log(f"  vector engine, {n:,} frames (fresh process) ...")
        rec = run_child(n, _repeats(n))
        best = min(rec["times"])
        rows.append({
            "frames": n,
            "best_s": best,
            "median_s": statistics.median(rec["times"]),
            "runs": len(rec["times"]),
            "fps": n / best,
            "ns_per_frame": best / n * 1e9,
            "peak_rss_mb": rec["peak_rss"] / 2**20,
            "run_alloc_mb": rec["alloc_peak"] / 2**20,
            "trial_mb": rec["trial_bytes"] / 2**20,
            "result_mb": rec["result_bytes"] / 2**20,
        })
    return rows


def frame_engine(sizes, vector_rows, log=print) -> list:
    import mocaptutor as mt

    script = load_script()
    base = base_performance().trial
    vec = {r["frames"]: r["best_s"] for r in vector_rows}
    rows = []
    for n in sizes:
        trial = tiled_trial(n, base)
        if n not in vec:  # not in the throughput sizes: time the vector engine here too
            mt.run(script, trial, trace=False)
            vec[n] = min(_timed(lambda: mt.run(script, trial, trace=False)) for _ in range(_repeats(n)))
        log(f"  frame engine, {n:,} frames ...")
        t = _timed(lambda: mt.run(script, trial, engine="frame", trace=False))
        rows.append({"frames": n, "frame_s": t, "frame_fps": n / t, "vector_s": vec[n],
                     "speedup": t / vec[n]})
    return rows


def _timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


# --- 2. slider latency ------------------------------------------------------------------------


SLIDER_CASES = (("thigh", (15.5, 15.0)), ("knee_offset", (2.25, 2.0)))


def slider(n_frames: int, changes: int, log=print) -> list:
    from mocaptutor.widgets import Explorer

    perf = base_performance(n_frames)
    script = load_script()
    rows = []
    for name, values in SLIDER_CASES:
        log(f"  slider {name}, {changes} changes on {n_frames:,} frames ...")
        ex = Explorer(script, perf.trial, truth=perf.truth)
        for i in range(2):  # warm up (first redraws build caches)
            ex.set_param(name, values[i % 2])
        start = len(ex.history)
        for i in range(changes):
            ex.set_param(name, values[i % 2])
        recs = [r for r in ex.history[start:] if r["kind"] == "param"]
        if len(recs) != changes:
            raise RuntimeError(f"expected {changes} parameter updates, the explorer recorded {len(recs)}")
        run_scene = [1e3 * (r["run"] + r["scene"]) for r in recs]
        rows.append({
            "param": name,
            "frames": n_frames,
            "changes": changes,
            "run_ms": _median([1e3 * r["run"] for r in recs]),
            "scene_ms": _median([1e3 * r["scene"] for r in recs]),
            "run_scene_median_ms": _median(run_scene),
            "run_scene_p95_ms": _p95(run_scene),
            "plots_median_ms": _median([1e3 * r["plots"] for r in recs]),
            "plots_p95_ms": _p95([1e3 * r["plots"] for r in recs]),
            "total_median_ms": _median([1e3 * r["total"] for r in recs]),
        })
    return rows


def _png_pillow(fig):
    from PIL import Image

    out = io.BytesIO()
    Image.fromarray(np.asarray(fig.canvas.buffer_rgba())[..., :3]).save(out, format="png", compress_level=1)
    return out.getvalue()


def _png_imsave(fig):
    import matplotlib.image

    out = io.BytesIO()
    matplotlib.image.imsave(out, np.asarray(fig.canvas.buffer_rgba()), format="png")
    return out.getvalue()


def _png_savefig(fig):
    out = io.BytesIO()
    fig.savefig(out, format="png")
    return out.getvalue()


#: label -> how to make the plots' PNG from their figure (None: the shipped BandedPNG)
PNG_ENCODERS = {"BandedPNG (shipped)": None, "Pillow, compress_level=1": _png_pillow,
                "matplotlib.image.imsave": _png_imsave, "Figure.savefig (full redraw)": _png_savefig}


def png_encoders(n_frames: int, changes: int, log=print) -> list:
    """Plots latency of the ``thigh`` slider with each way of making the PNG (see section 4)."""
    from mocaptutor.widgets import Explorer
    from mocaptutor.widgets.plots import AnglePlots

    perf = base_performance(n_frames)
    script = load_script()
    name, values = SLIDER_CASES[0]
    shipped = AnglePlots._encode
    rows = []
    for label, encode in PNG_ENCODERS.items():
        n = changes if encode is not _png_savefig else max(2, changes // 10)
        log(f"  plots with {label}, {n} changes ...")
        if encode is not None:
            AnglePlots._encode = lambda self, encode=encode: encode(self.figure)
        try:
            ex = Explorer(script, perf.trial, truth=perf.truth)
            for i in range(2):
                ex.set_param(name, values[i % 2])
            start = len(ex.history)
            for i in range(n):
                ex.set_param(name, values[i % 2])
            plots = [1e3 * r["plots"] for r in ex.history[start:] if r["kind"] == "param"]
        finally:
            AnglePlots._encode = shipped
        rows.append({"encoder": label, "frames": n_frames, "changes": n, "plots_median_ms": _median(plots),
                     "plots_p95_ms": _p95(plots)})
    return rows


def _median(xs):
    return float(np.median(xs))


def _p95(xs):
    return float(np.percentile(xs, 95))


# --- 3. cost of each command type -------------------------------------------------------------


@contextlib.contextmanager
def _command_timer(times: dict):
    """Time every command of the vector runner (wraps the blocks of ``runner.BLOCKS``)."""
    from mocaptutor import runner

    inner = dict(runner.BLOCKS)

    def timed(block):
        def call(plan, markers):
            t0 = time.perf_counter()
            try:
                return block(plan, markers)
            finally:
                times.setdefault(id(plan.command), [plan.command, 0.0])[1] += time.perf_counter() - t0
        return call

    runner.BLOCKS.update({k: timed(b) for k, b in inner.items()})
    try:
        yield
    finally:
        runner.BLOCKS.update(inner)


def _primitive_costs(F: int, repeats: int) -> dict:
    """Seconds of one call of each building block on F frames (as the runner calls them)."""
    from mocaptutor import frames as fr

    rng = np.random.default_rng(0)

    def marker(R=None):
        p = np.asfortranarray(rng.normal(size=(F, 3)) * 10.0)
        return fr.Marker(p, fr.identity(F) if R is None else R, np.zeros(F, bool))

    m1, m2, m3 = marker(), marker(), marker()
    y_minus, z_plus, x_plus = fr.parse_axis("y-"), fr.parse_axis("z+"), fr.parse_axis("x+")
    R = fr.orient(m1, m2, y_minus, m3, z_plus)[0].orientation
    m1, m2 = m1._replace(orientation=R), m2._replace(orientation=R)
    calls = {
        "position": lambda: fr.position(m2, m3, 0.5),
        "move": lambda: fr.move(m1, (1.0, -2.0, 0.5)),
        "orient": lambda: fr.orient(m1, m2, y_minus, m3, z_plus, tol=0.01),
        "rotate": lambda: fr.rotate(m1, x_plus, 45.0),
        "copy": lambda: fr.copy(m2),
        "chord": lambda: fr.chord(m1, m2, m3, 1.5),
    }
    out = {}
    for k, fn in calls.items():
        fn()
        out[k] = min(_timed(fn) for _ in range(repeats))
    return out


def command_costs(n_frames: int, repeats: int = 5, log=print) -> dict:
    import mocaptutor as mt

    script = load_script()
    trial = tiled_trial(n_frames)
    scale = 1e6 / n_frames
    log(f"  per-command timing on {n_frames:,} frames ...")
    mt.run(script, trial, trace=False)
    best = None  # the commands' times in the fastest run (so that they add up to its total)
    best_total = math.inf
    result = None
    for _ in range(repeats):
        times = {}
        result = None
        with _command_timer(times):
            t0 = time.perf_counter()
            result = mt.run(script, trial, trace=False)
            total = time.perf_counter() - t0
        if total < best_total:
            best, best_total = times, total
    by_kind = {k: {"count": 0, "seconds": 0.0} for k in COMMAND_TYPES}
    for c, t in best.values():
        d = by_kind.setdefault(c.kind, {"count": 0, "seconds": 0.0})
        d["count"] += 1
        d["seconds"] += t
    log(f"  building blocks alone on {n_frames:,} frames ...")
    prim = _primitive_costs(n_frames, repeats)
    joints = [j.name for j in result.joints]
    angle_times = []
    for _ in range(repeats):
        result._angles = {}  # the result caches angles; time the computation, not the cache
        angle_times.append(_timed(lambda: [result.angles(j) for j in joints]))
    commands_total = sum(d["seconds"] for d in by_kind.values())
    rows = []
    for k, d in by_kind.items():
        rows.append({
            "kind": k,
            "count": d["count"],
            "script_s_per_M": d["seconds"] * scale,
            "share": d["seconds"] / best_total if best_total else float("nan"),
            "call_ms_per_M": 1e3 * prim.get(k, float("nan")) * scale,
        })
    rows.append({"kind": "other (runner)", "count": 0, "script_s_per_M": (best_total - commands_total) * scale,
                 "share": (best_total - commands_total) / best_total, "call_ms_per_M": float("nan")})
    ang = min(angle_times)
    rows.append({"kind": f"angles ({len(joints)} joints)", "count": len(joints), "script_s_per_M": ang * scale,
                 "share": float("nan"), "call_ms_per_M": 1e3 * ang / max(len(joints), 1) * scale})
    return {"frames": n_frames, "run_s_per_M": best_total * scale, "rows": rows,
            "slowest": sorted(((t, c.text, c.line) for c, t in best.values()), reverse=True)[:5]}


# --- goals ------------------------------------------------------------------------------------


def _row(rows, key, value):
    for r in rows:
        if r.get(key) == value:
            return r
    return None


def goals(res) -> list:
    out = []
    tp, fe, sl = res.get("throughput", []), res.get("frame_engine", []), res.get("slider", [])

    def add(text, figure, ok):
        out.append({"goal": text, "figure": figure, "status": "n/a" if ok is None else ("PASS" if ok else "MISS")})

    r = _row(tp, "frames", 100_000)
    add(f"100k frames <= {GOAL_100K_S:g} s", f"{r['best_s']:.3f} s" if r else "not measured",
        None if r is None else r["best_s"] <= GOAL_100K_S)
    r = _row(tp, "frames", 1_000_000)
    add(f"1M frames <= {GOAL_1M_S:g} s", f"{r['best_s']:.2f} s" if r else "not measured",
        None if r is None else r["best_s"] <= GOAL_1M_S)
    add(f"1M frames peak RSS <= {GOAL_1M_GB:g} GB", f"{r['peak_rss_mb'] / 1024:.2f} GB" if r else "not measured",
        None if r is None else r["peak_rss_mb"] / 1024 <= GOAL_1M_GB)
    big = [x for x in tp if x["frames"] >= 10_000]
    if len(big) >= 2:
        slope = float(np.polyfit(np.log([x["frames"] for x in big]), np.log([x["best_s"] for x in big]), 1)[0])
        add(f"linear in frames: exponent <= {GOAL_LINEAR_EXPONENT:.2f} (fit over "
            f"{big[0]['frames']:,}..{big[-1]['frames']:,})", f"{slope:.3f}", slope <= GOAL_LINEAR_EXPONENT)
    else:
        add(f"linear in frames: exponent <= {GOAL_LINEAR_EXPONENT:.2f}", "needs two sizes >= 10k", None)
    r = _row(fe, "frames", 10_000)
    add(f"vector >= {GOAL_SPEEDUP_10K:g}x frame-at-a-time at 10k", f"{r['speedup']:.0f}x" if r else "not measured",
        None if r is None else r["speedup"] >= GOAL_SPEEDUP_10K)
    for r in sl:
        if r["frames"] != 2000:
            add(f"slider ({r['param']}) on 2,000 frames", f"measured on {r['frames']:,} frames", None)
            continue
        add(f"slider {r['param']}: run + scene median <= {GOAL_SLIDER_MEDIAN_MS:g} ms",
            f"{r['run_scene_median_ms']:.1f} ms", r["run_scene_median_ms"] <= GOAL_SLIDER_MEDIAN_MS)
        add(f"slider {r['param']}: run + scene p95 <= {GOAL_SLIDER_P95_MS:g} ms",
            f"{r['run_scene_p95_ms']:.1f} ms", r["run_scene_p95_ms"] <= GOAL_SLIDER_P95_MS)
        add(f"slider {r['param']}: plots median <= {GOAL_PLOTS_MEDIAN_MS:g} ms",
            f"{r['plots_median_ms']:.1f} ms", r["plots_median_ms"] <= GOAL_PLOTS_MEDIAN_MS)
    for r in res.get("png") or ():
        ok = r["plots_median_ms"] <= GOAL_PLOTS_MEDIAN_MS if r["frames"] == 2000 else None
        add(f"plots median <= {GOAL_PLOTS_MEDIAN_MS:g} ms with {r['encoder']}",
            f"{r['plots_median_ms']:.1f} ms" + ("" if ok is not None else f" on {r['frames']:,} frames"), ok)
    startup.goals(res, add)
    return out


# --- 5. the whole-skeleton fit ----------------------------------------------------------------

DEFAULT_IK_FRAMES = 10_000
QUICK_IK_FRAMES = 200


def ik_fit(n_frames: int, log=print) -> list:
    """Time :func:`mocaptutor.ik.solve` against :func:`mocaptutor.run` on one tiled walk."""
    import mocaptutor as mt

    script = load_script()
    trial = tiled_trial(n_frames)
    calibration = ROOT / "data" / "synthetic" / "calibration.c3d"
    log(f"  whole-skeleton fit, {n_frames:,} frames ...")
    t0 = time.perf_counter()
    model = mt.ik.build_model(script, trial, calibration=calibration, known="truth")
    t_model = time.perf_counter() - t0
    t0 = time.perf_counter()
    fit = mt.ik.solve(script, trial, model=model)
    t_fit = time.perf_counter() - t0
    t_run = min(_timed(lambda: mt.run(script, trial, trace=False)) for _ in range(_repeats(n_frames)))
    return [{"frames": n_frames, "markers": len(fit.markers), "model_s": t_model, "fit_s": t_fit,
             "fit_fps": n_frames / t_fit, "run_s": t_run, "ratio": t_fit / t_run,
             "nfev": float(np.mean(fit.nfev)), "residual_mm": float(np.nanmedian(fit.residual)) * 25.4}]


# --- tables -----------------------------------------------------------------------------------

TABLES = {
    "throughput": ("1. Vector engine throughput (trace=False)", [
        ("frames", "frames", "{:,}"), ("best_s", "seconds", "{:.4f}"), ("median_s", "median s", "{:.4f}"),
        ("runs", "runs", "{}"), ("fps", "frames/s", "{:,.0f}"), ("ns_per_frame", "ns/frame", "{:,.0f}"),
        ("peak_rss_mb", "peak RSS MB", "{:,.0f}"), ("run_alloc_mb", "run alloc MB", "{:,.0f}"),
        ("trial_mb", "trial MB", "{:,.0f}"), ("result_mb", "result MB", "{:,.0f}")]),
    "frame_engine": ("1b. Frame-at-a-time engine", [
        ("frames", "frames", "{:,}"), ("frame_s", "frame s", "{:.2f}"), ("frame_fps", "frames/s", "{:,.0f}"),
        ("vector_s", "vector s", "{:.4f}"), ("speedup", "vector/frame speed", "{:,.0f}x")]),
    "slider": ("2. Parameter slider latency (Explorer.set_param)", [
        ("param", "param", "{}"), ("frames", "frames", "{:,}"), ("changes", "changes", "{}"),
        ("run_ms", "run ms", "{:.1f}"), ("scene_ms", "scene ms", "{:.1f}"),
        ("run_scene_median_ms", "run+scene median ms", "{:.1f}"), ("run_scene_p95_ms", "run+scene p95 ms", "{:.1f}"),
        ("plots_median_ms", "plots median ms", "{:.1f}"), ("plots_p95_ms", "plots p95 ms", "{:.1f}"),
        ("total_median_ms", "total median ms", "{:.1f}")]),
    "commands": ("3. Cost of each command type, scaled to 1M frames", [
        ("kind", "command", "{}"), ("count", "in script", "{}"), ("script_s_per_M", "s per 1M (script)", "{:.3f}"),
        ("share", "share of run", "{:.0%}"), ("call_ms_per_M", "ms per call per 1M", "{:.1f}")]),
    "png": ("4. PNG of the angle plots (thigh slider)", [
        ("encoder", "encoder", "{}"), ("frames", "frames", "{:,}"), ("changes", "changes", "{}"),
        ("plots_median_ms", "plots median ms", "{:.1f}"), ("plots_p95_ms", "plots p95 ms", "{:.1f}")]),
    "ik": ("5. Whole-skeleton fit (mt.ik.solve) beside the processor", [
        ("frames", "frames", "{:,}"), ("markers", "markers", "{}"), ("model_s", "model s", "{:.2f}"),
        ("fit_s", "fit s", "{:.1f}"), ("fit_fps", "fit frames/s", "{:,.0f}"), ("run_s", "processor s", "{:.4f}"),
        ("ratio", "fit / processor", "{:,.0f}x"), ("nfev", "evaluations per frame", "{:.1f}"),
        ("residual_mm", "median marker RMS mm", "{:.2f}")]),
    "goals": ("Goals", [("goal", "goal", "{}"), ("figure", "figure", "{}"), ("status", "", "{}")]),
}
TABLES.update(startup.TABLES)


def _fmt(fmt, v):
    if isinstance(v, float) and not math.isfinite(v):
        return "-"
    return fmt.format(v)


def table(key, rows, markdown=False) -> str:
    title, cols = TABLES[key]
    head = [c[1] for c in cols]
    body = [[_fmt(c[2], r.get(c[0])) for c in cols] for r in rows]
    if markdown:
        lines = [f"### {title}", "", "| " + " | ".join(head) + " |",
                 "|" + "|".join("---" if i == 0 else "---:" for i in range(len(head))) + "|"]
        lines += ["| " + " | ".join(b) + " |" for b in body]
        return "\n".join(lines)
    w = [max([len(h)] + [len(b[i]) for b in body]) for i, h in enumerate(head)]
    left = {0} | ({1} if key == "goals" else set())
    def line(cells):
        return "  ".join(c.ljust(w[i]) if i in left else c.rjust(w[i]) for i, c in enumerate(cells)).rstrip()
    return "\n".join([title, line(head), line(["-" * x for x in w])] + [line(b) for b in body])


def machine_text(m, markdown=False) -> str:
    items = [("date", m["date"]), ("CPU", m["cpu"]), ("cores", f"{m['cores']} ({m['usable_cores']} usable)"),
             ("RAM", f"{m['ram_gb']:.1f} GB"), ("Python", m["python"]), ("numpy", m["numpy"]),
             ("BLAS", m["blas"]), ("mocaptutor", m["mocaptutor"]),
             ("load average", " ".join(f"{x:g}" for x in m["load"]) + " (1, 5, 15 min)")]
    if "load_after" in m:
        items.append(("load average after", " ".join(f"{x:g}" for x in m["load_after"])))
    if max(m["load"][0], m.get("load_after", m["load"])[0]) > BUSY_LOAD:
        items.append(("note", f"the machine was busy (1-minute load above {BUSY_LOAD:g}): "
                              "times are slower than on an idle machine"))
    if markdown:
        return "\n".join(f"- **{k}**: {v}" for k, v in items)
    return "\n".join(f"{k + ':':<20} {v}" for k, v in items)


def report(res, markdown=False) -> str:
    parts = [("## Machine\n\n" if markdown else "") + machine_text(res["machine"], markdown)]
    for key in ("throughput", "frame_engine", "slider"):
        if res.get(key):
            parts.append(table(key, res[key], markdown))
    if res.get("commands"):
        c = res["commands"]
        parts.append(table("commands", c["rows"], markdown))
        note = (f"measured on {c['frames']:,} frames; the whole run {c['run_s_per_M']:.3f} s per 1M frames; "
                "slowest commands: " + "; ".join(f"line {ln} `{t}` {s * 1e6 / c['frames']:.3f} s/1M"
                                                 for s, t, ln in c["slowest"]))
        parts.append(note)
    if res.get("png"):
        parts.append(table("png", res["png"], markdown))
    if res.get("ik"):
        parts.append(table("ik", res["ik"], markdown))
    for key in ("startup", "batch"):
        if res.get(key):
            parts.append(table(key, res[key], markdown))
    parts.append(table("goals", res["goals"], markdown))
    return "\n\n".join(parts) + "\n"


def write_results(res, path=RESULTS) -> None:
    text = ("# mocaptutor benchmarks\n\n"
            "Made by `python -m benchmarks --write-results` on the full-body script "
            "(`data/scripts/full_body.mcs`) and the synthetic walk. See `benchmarks/run.py` for what "
            "each figure measures: peak RSS is the maximum resident set size of a fresh process per size "
            "(`ru_maxrss`), run alloc the tracemalloc peak of numpy's allocations during one run; seconds "
            "are the best of the runs.\n\n" + report(res, markdown=True))
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=".RESULTS.", suffix=".md", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


# --- the command line -------------------------------------------------------------------------


def _sizes(text):
    try:
        sizes = [int(float(x)) for x in text.replace("_", "").split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"sizes must be numbers separated by commas, not {text!r}") from None
    if not sizes or min(sizes) < 1:
        raise argparse.ArgumentTypeError("sizes must be positive")
    return sizes


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true",
                   help="smallest sizes: 1k frames, 1k frame-at-a-time, 5 slider changes on 500 frames")
    p.add_argument("--sizes", type=_sizes, help="frames for the vector engine (default 1000,10000,100000,1000000)")
    p.add_argument("--frame-sizes", type=_sizes, help="frames for the frame-at-a-time engine (default 1000,10000)")
    p.add_argument("--slider-frames", type=int, help="frames of the slider trial (default 2000)")
    p.add_argument("--changes", type=int, help="slider changes per parameter (default 50)")
    p.add_argument("--command-frames", type=int, help="frames for the per-command timing (default 100000)")
    p.add_argument("--ik-frames", type=int, help="frames for the whole-skeleton fit (default 10000)")
    p.add_argument("--skip", default="",
                   help="comma-separated sections to leave out: throughput,frame,slider,commands,png,ik,startup,batch")
    p.add_argument("--markdown", action="store_true", help="print Markdown tables")
    p.add_argument("--json", metavar="PATH", help="also write the figures as JSON")
    p.add_argument("--write-results", action="store_true", help="write benchmarks/RESULTS.md")
    p.add_argument("--child-vector", type=int, help=argparse.SUPPRESS)
    p.add_argument("--repeats", type=int, default=3, help=argparse.SUPPRESS)
    return p


def collect(args, log=print) -> dict:
    quick = args.quick
    sizes = args.sizes or (QUICK_SIZES if quick else DEFAULT_SIZES)
    frame_sizes = args.frame_sizes or (QUICK_FRAME_SIZES if quick else DEFAULT_FRAME_SIZES)
    slider_frames = args.slider_frames or (500 if quick else 2000)
    changes = args.changes or (5 if quick else 50)
    command_frames = args.command_frames or (min(sizes) if quick else 100_000)
    skip = {s.strip() for s in args.skip.split(",") if s.strip()}
    res = {"machine": machine()}
    res["throughput"] = [] if "throughput" in skip else throughput(sizes, log)
    res["frame_engine"] = [] if "frame" in skip else frame_engine(frame_sizes, res["throughput"], log)
    res["slider"] = [] if "slider" in skip else slider(slider_frames, changes, log)
    res["commands"] = None if "commands" in skip else command_costs(command_frames, log=log)
    res["png"] = [] if "png" in skip else png_encoders(slider_frames, changes, log)
    ik_frames = args.ik_frames or (QUICK_IK_FRAMES if quick else DEFAULT_IK_FRAMES)
    res["ik"] = [] if "ik" in skip else ik_fit(ik_frames, log)
    res["startup"] = [] if "startup" in skip else startup.startup(runs=5 if quick else 20, log=log)
    res["batch"] = [] if "batch" in skip else startup.batches(runs=1 if quick else 3, log=log)
    res["machine"]["load_after"] = load_average()
    res["goals"] = goals(res)
    return res


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    if args.child_vector is not None:
        print(json.dumps(_vector_child(args.child_vector, args.repeats)))
        return 0

    def log(msg):
        print(msg, file=sys.stderr, flush=True)

    load = load_average()[0]
    if load > BUSY_LOAD:
        log(f"note: the 1-minute load average is {load:g} on {os.cpu_count()} cores; the figures will be "
            "slower than on an idle machine")
    res = collect(args, log)
    print(report(res, markdown=args.markdown), end="")
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=1, default=str))
    if args.write_results:
        write_results(res)
        log(f"wrote {RESULTS}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
