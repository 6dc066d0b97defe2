"""Batches: one summary per trial, the summary table, and the same outputs whatever the number of processes."""
import csv
import hashlib
import io
from pathlib import Path

import numpy as np
import pytest

import mocaptutor as mt
from mocaptutor import batch, paths

LEG = str(paths.script_path("chapter_leg"))
SYNTHETIC = [str(p) for p in paths.shipped_trials("synthetic").values()]


def job(trial, out, **kw):
    return batch.Job(script=LEG, trial=str(trial), output=str(out), **kw)


def test_summary_counts_what_the_result_holds(tmp_path):
    trial = paths.trial_path("straight_leg")
    s = batch.process(job(trial, tmp_path / "s.csv"))
    assert s.ok and s.trial == "straight_leg" and (tmp_path / "s.csv").is_file()
    result = mt.run(mt.load_script(LEG), mt.read_c3d(trial))
    assert s.frames == result.n_frames == 200
    # the outputs are the joints with a parent (chapter_leg names no angles outputs)
    joints = [j.name for j in result.joints if j.parent is not None]
    assert list(s.undefined) == joints == ["rhips", "rknee", "rankle", "lhips", "lknee", "lankle"]
    bad_any = np.zeros(s.frames, bool)
    for j in result.joints:
        if j.parent is None:
            continue
        bad = np.zeros(s.frames, bool)
        for name in (j.parent, j.name):
            bad |= np.isnan(result.position(name)).any(axis=1) | np.isnan(result.orientation(name)).any(axis=(1, 2))
        assert s.undefined[j.name] == bad.sum(), j.name
        bad_any |= bad
    assert s.undefined_frames == bad_any.sum() == 84  # the knee straight: frames 59-142
    assert s.undefined["lknee"] == 0 and s.undefined["rknee"] == 84
    # one entry per orient of the script, keyed line:marker; the reports' frames where singular
    orients = [c for c in mt.load_script(LEG).commands if c.kind == "orient"]
    assert list(s.singular) == [f"{c.line}:{c.target}" for c in orients]
    assert {k: v for k, v in s.singular.items() if v} == {f"{r.line}:{r.marker}": len(r.frames) for r in result.reports}
    singular_notes = [n for n in s.notes if "is singular in" in n]
    assert len(singular_notes) == len(result.reports) == 2
    assert all(n.startswith("straight_leg: chapter_leg.mcs: line ") for n in singular_notes)
    # and a warning for each output undefined in more than 10% of the frames, naming the trial
    assert [n.split(" is undefined")[0] for n in s.notes if ": warning: " in n] == [
        f"straight_leg: warning: output {j}" for j in ("rhips", "rknee", "rankle")]
    assert s.line().startswith("straight_leg: 200 frames, 84 undefined, 168 singular (line 35, line 38) -> ")


def test_errors_are_recorded_and_name_the_trial(tmp_path):
    bad = tmp_path / "bad.c3d"
    bad.write_bytes(b"nonsense")
    s = batch.process(job(bad, tmp_path / "bad.c3d.bvh"))
    assert not s.ok and s.error_kind == "data" and "bad.c3d" in s.error and s.line().startswith("bad: failed: ")
    cmu = paths.trial_path("39_01")  # the chapter's leg markers are not in the CMU set
    s = batch.process(job(cmu, tmp_path / "c.c3d"))
    assert s.error_kind == "script" and "RHIP" in s.error
    assert not (tmp_path / "c.c3d").exists()
    with pytest.raises(mt.ScriptError):
        batch.process(job(cmu, tmp_path / "c.c3d"), raise_errors=True)


def test_summary_table(tmp_path):
    jobs = [job(paths.trial_path("walk"), tmp_path / "w.csv"), job(tmp_path / "none.c3d", tmp_path / "n.csv"),
            job(paths.trial_path("straight_leg"), tmp_path / "s.csv"), job(paths.trial_path("frankenstein"), tmp_path / "f.csv")]
    done = batch.run_batch(jobs)
    rows = list(csv.DictReader(io.StringIO(batch.summary_table(done))))
    assert [r["trial"] for r in rows] == ["walk", "none", "straight_leg", "frankenstein"]
    assert rows[0]["status"] == "ok" and rows[0]["frames"] == "220" and rows[0]["undefined:rknee"] == "0"
    assert rows[1]["status"].startswith("error: ") and rows[1]["frames"] == "0" and rows[1]["undefined:rknee"] == ""
    assert rows[2]["undefined_frames"] == "84" and rows[2]["singular:35:rknee"] == "84"
    assert rows[2]["undefined:rknee"] == "84" and rows[2]["undefined:lknee"] == "0"
    # the Frankenstein pose: legs straight in every frame, every output undefined: nothing written
    assert rows[3]["status"].startswith("error: ") and "in every frame" in rows[3]["status"]
    assert not (tmp_path / "f.csv").exists()
    assert float(rows[0]["seconds"]) > 0
    batch.write_summary(done, tmp_path / "summary.csv")
    assert (tmp_path / "summary.csv").read_text() == batch.summary_table(done)
    with pytest.raises(mt.DataError, match="refusing"):
        batch.write_summary(done, tmp_path / "summary.csv", inputs=[tmp_path / "summary.csv"])


def digest(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.mark.parametrize("ext", ["c3d", "bvh"])
def test_two_processes_write_the_same_bytes_as_one(tmp_path, ext):
    # the shipped synthetic trials but the Frankenstein pose (legs straight throughout: nothing
    # to write), and a squat of another performer: 8 trials
    extra = tmp_path / "squat_seed3.c3d"
    mt.synth.perform("squat", seconds=1.5, rate=100, noise_mm=1, seed=3).save(extra)
    trials = [t for t in SYNTHETIC if not t.endswith("frankenstein.c3d")] + [str(extra)]
    assert len(trials) == 8
    outs = {}
    for n in (1, 2):
        d = tmp_path / f"jobs{n}"
        d.mkdir()
        seen = []
        done = batch.run_batch([job(t, d / f"{i}.{ext}") for i, t in enumerate(trials)], n_jobs=n,
                               on_done=lambda s: seen.append(s.trial))
        assert [s.trial for s in done] == [Path(p).stem for p in trials] and all(s.ok for s in done)
        assert sorted(seen) == sorted(s.trial for s in done)  # every trial reported once, as it finished
        outs[n] = {p.name: digest(p) for p in sorted(d.iterdir())}
    assert len(outs[1]) == 8 and outs[1] == outs[2]


def test_n_jobs_must_be_positive():
    with pytest.raises(ValueError, match="at least 1"):
        batch.run_batch([], n_jobs=0)
