"""The benchmark harness runs at its smallest size and prints complete tables (no timing checks)."""
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

pytest.importorskip("pythreejs")

from benchmarks import run as bench  # noqa: E402

THROUGHPUT_COLUMNS = ["frames", "seconds", "median s", "runs", "frames/s", "ns/frame", "peak RSS MB",
                      "run alloc MB", "trial MB", "result MB"]
FRAME_COLUMNS = ["frames", "frame s", "frames/s", "vector s", "vector/frame speed"]
SLIDER_COLUMNS = ["param", "frames", "changes", "run ms", "scene ms", "run+scene median ms",
                  "run+scene p95 ms", "plots median ms", "plots p95 ms", "total median ms"]
COMMAND_COLUMNS = ["command", "in script", "s per 1M (script)", "share of run", "ms per call per 1M"]


@pytest.fixture(scope="module")
def quick():
    args = bench.build_parser().parse_args(["--quick"])
    res = bench.collect(args, log=lambda msg: None)
    return res, bench.report(res), bench.report(res, markdown=True)


def _finite(*values):
    return all(isinstance(v, (int, float)) and math.isfinite(v) for v in values)


def _section(text, title):
    """The lines of one table of the plain-text report: title, header, rule, rows."""
    lines = text.splitlines()
    i = lines.index(title)
    out = []
    for line in lines[i + 1:]:
        if not line.strip():
            break
        out.append(line)
    return out


def test_machine_and_date_are_printed(quick):
    res, text, _ = quick
    m = res["machine"]
    for key in ("date:", "CPU:", "cores:", "RAM:", "Python:", "numpy:", "BLAS:", "load average:"):
        assert key in text
    assert m["cores"] >= 1 and m["numpy"] and m["python"]
    assert len(m["load"]) == 3


def test_throughput_table(quick):
    res, text, _ = quick
    (row,) = res["throughput"]
    assert row["frames"] == 1000 and row["runs"] >= 3
    assert _finite(row["best_s"], row["median_s"], row["fps"], row["peak_rss_mb"], row["run_alloc_mb"],
                   row["trial_mb"], row["result_mb"])
    assert row["best_s"] > 0 and row["best_s"] <= row["median_s"]
    assert row["peak_rss_mb"] > row["trial_mb"] > 0 and row["run_alloc_mb"] > 0
    head, rule, *rows = _section(text, bench.TABLES["throughput"][0])
    for col in THROUGHPUT_COLUMNS:
        assert col in head
    assert len(rows) == 1 and rows[0].split()[0] == "1,000"
    assert set(rule.replace(" ", "")) == {"-"}


def test_frame_engine_table(quick):
    res, text, _ = quick
    (row,) = res["frame_engine"]
    assert row["frames"] == 1000
    assert _finite(row["frame_s"], row["vector_s"], row["speedup"]) and row["speedup"] > 1
    head, _, *rows = _section(text, bench.TABLES["frame_engine"][0])
    for col in FRAME_COLUMNS:
        assert col in head
    assert len(rows) == 1 and rows[0].rstrip().endswith("x")


def test_slider_table(quick):
    res, text, _ = quick
    rows = res["slider"]
    assert [r["param"] for r in rows] == [name for name, _ in bench.SLIDER_CASES]
    for r in rows:
        assert r["frames"] == 500 and r["changes"] == 5
        assert _finite(r["run_ms"], r["scene_ms"], r["run_scene_median_ms"], r["run_scene_p95_ms"],
                       r["plots_median_ms"], r["plots_p95_ms"], r["total_median_ms"])
        assert r["run_scene_p95_ms"] >= r["run_scene_median_ms"] > 0
    head, _, *lines = _section(text, bench.TABLES["slider"][0])
    for col in SLIDER_COLUMNS:
        assert col in head
    assert [line.split()[0] for line in lines] == ["thigh", "knee_offset"]


def test_command_table(quick):
    res, text, _ = quick
    rows = res["commands"]["rows"]
    kinds = [r["kind"] for r in rows]
    assert kinds[:6] == list(bench.COMMAND_TYPES)
    assert kinds[6] == "other (runner)" and kinds[7].startswith("angles (")
    by = {r["kind"]: r for r in rows}
    # the full-body script uses these; copy and chord are timed alone
    for k in ("position", "move", "orient", "rotate"):
        assert by[k]["count"] > 0 and _finite(by[k]["script_s_per_M"], by[k]["share"]) and by[k]["script_s_per_M"] > 0
    for k in bench.COMMAND_TYPES:
        assert _finite(by[k]["call_ms_per_M"]) and by[k]["call_ms_per_M"] >= 0
    assert abs(sum(r["share"] for r in rows[:7]) - 1.0) < 1e-6
    head, _, *lines = _section(text, bench.TABLES["commands"][0])
    for col in COMMAND_COLUMNS:
        assert col in head
    assert [line.split()[0] for line in lines] == list(bench.COMMAND_TYPES) + ["other", "angles"]


def test_goals_are_listed_with_a_verdict(quick):
    res, text, _ = quick
    goals = res["goals"]
    assert len(goals) >= 5
    assert all(g["status"] in ("PASS", "MISS", "n/a") for g in goals)
    # the quick run has no 100k, 1M or 10k frame-engine figures and no 2,000-frame slider
    assert all(g["status"] == "n/a" for g in goals)
    assert "Goals" in text.splitlines()


def test_markdown_tables(quick):
    _, _, md = quick
    for title, cols in bench.TABLES.values():
        assert f"### {title}" in md
        assert "| " + " | ".join(c[1] for c in cols) + " |" in md
    assert "- **CPU**:" in md


def test_results_file_is_written_atomically(quick, tmp_path):
    res, _, _ = quick
    path = tmp_path / "RESULTS.md"
    path.write_text("old")
    bench.write_results(res, path)
    text = path.read_text()
    assert text.startswith("# mocaptutor benchmarks") and "### Goals" in text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["RESULTS.md"]


def test_goal_verdicts_from_figures():
    res = {
        "throughput": [
            {"frames": 10_000, "best_s": 0.02, "peak_rss_mb": 100.0},
            {"frames": 100_000, "best_s": 0.2, "peak_rss_mb": 400.0},
            {"frames": 1_000_000, "best_s": 3.5, "peak_rss_mb": 3000.0},
        ],
        "frame_engine": [{"frames": 10_000, "speedup": 250.0}],
        "slider": [{"param": "thigh", "frames": 2000, "run_scene_median_ms": 10.0, "run_scene_p95_ms": 40.0,
                    "plots_median_ms": 50.0}],
    }
    status = [g["status"] for g in bench.goals(res)]
    # 100k PASS, 1M time MISS, 1M memory PASS, linearity MISS (exponent 1.12), speed-up PASS,
    # slider median PASS, p95 MISS, plots PASS
    assert status == ["PASS", "MISS", "PASS", "MISS", "PASS", "PASS", "MISS", "PASS"]


@pytest.mark.parametrize("entry", [["-m", "benchmarks"], ["benchmarks/run.py"]])
def test_both_entry_points_parse_options(entry):
    out = subprocess.run([sys.executable, *entry, "--help"], cwd=ROOT, capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": ""}, timeout=120)
    assert out.returncode == 0, out.stderr
    for opt in ("--quick", "--sizes", "--markdown", "--write-results"):
        assert opt in out.stdout


# --- 4. start-up and 5. batches (benchmarks/startup.py) ---------------------------------------


def test_startup_table(quick):
    res, text, _ = quick
    rows = res["startup"]
    assert [r["what"] for r in rows] == ["python -c pass", "import numpy", "import mocaptutor",
                                         "import mocaptutor; read_c3d(walk)"]
    for r in rows:
        assert _finite(r["best_s"], r["median_s"], r["over_best_s"]) and 0 < r["best_s"] <= r["median_s"]
        assert r["runs"] == 5
    assert rows[0]["over_best_s"] == 0 and rows[3]["over_best_s"] == rows[3]["best_s"] - rows[0]["best_s"]
    assert rows[3]["cpu_over_best_s"] == rows[3]["cpu_best_s"] - rows[0]["cpu_best_s"]
    head, _, *lines = _section(text, bench.TABLES["startup"][0])
    assert "over `pass`, best" in head and "CPU over `pass`" in head and len(lines) == 4
    (goal,) = [g for g in res["goals"] if "read_c3d" in g["goal"]]
    assert goal["status"] == "n/a" and "a verdict needs 20" in goal["figure"]


def test_batch_table(quick):
    res, text, _ = quick
    rows = res["batch"]
    from mocaptutor import paths

    n_pig = len(paths.shipped_trials("btk_pig_lowerbody"))
    assert [(r["script"], r["n"], r["jobs"]) for r in rows] == [
        ("chapter_leg", 8, 1), ("chapter_leg", 8, 2), ("chapter_on_pig_markers", n_pig, 1),
        ("chapter_on_pig_markers", n_pig, 2)]
    for r in rows:
        assert _finite(r["best_s"], r["trials_per_s"], r["in_trials_s"]) and r["trials_per_s"] == r["n"] / r["best_s"]
        assert r["ok"] == (r["n"] - 1 if r["script"] == "chapter_leg" else r["n"])  # not the Frankenstein pose
        assert 0 < r["in_trials_s"] < r["best_s"] * r["jobs"]
    head, _, *lines = _section(text, bench.TABLES["batch"][0])
    assert "trials/s" in head and "--jobs" in head and len(lines) == 4


def test_startup_goal_verdict():
    from benchmarks import startup

    def verdict(over, runs=20):
        res = {"startup": [{"what": "import mocaptutor; read_c3d(walk)", "over_best_s": over, "over_median_s": over,
                            "cpu_over_best_s": over,
                            "runs": runs}]}
        out = []
        startup.goals(res, lambda text, figure, ok: out.append(ok))
        return out

    assert verdict(0.149) == [True] and verdict(0.151) == [False] and verdict(0.1, runs=5) == [None]
    assert not any("read_c3d" in g["goal"] for g in bench.goals({}))
