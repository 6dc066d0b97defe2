"""OpenSim's TRC (markers) and MOT (angles) files: written whole, read back the same."""
import os

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import mocaptutor as mt
from mocaptutor.errors import DataError
from mocaptutor.io.opensim import mot_labels, read_mot, read_trc, write_mot, write_trc

SCRIPT = "data/scripts/full_body.mcs"


@pytest.fixture(scope="module")
def walk():
    perf = mt.synth.perform("walk", seconds=0.3, rate=50, seed=2, gaps={"RKNE": [(3, 6)]})
    return perf, mt.run(mt.load_script(SCRIPT), perf.trial)


def test_trc_header_by_hand(tmp_path):
    trial = mt.Trial.from_arrays({"A": [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]], "B": [[np.nan] * 3, [7.0, 8.0, 9.0]]},
                                 rate=50.0, units="mm")
    path = tmp_path / "t.trc"
    write_trc(trial, path)
    lines = path.read_text().split("\n")
    assert lines[0] == "PathFileType\t4\t(X/Y/Z)\tt.trc"
    assert lines[1].split("\t") == ["DataRate", "CameraRate", "NumFrames", "NumMarkers", "Units",
                                    "OrigDataRate", "OrigDataStartFrame", "OrigNumFrames"]
    assert lines[2].split("\t") == ["50", "50", "2", "2", "mm", "50", "1", "2"]
    assert lines[3].split("\t") == ["Frame#", "Time", "A", "", "", "B"]
    assert lines[4].split("\t") == ["", "", "X1", "Y1", "Z1", "X2", "Y2", "Z2"]
    assert lines[5] == ""
    assert lines[6].split("\t") == ["1", "0.000000", "1.000000", "2.000000", "3.000000", "", "", ""]
    assert lines[7].split("\t")[:2] == ["2", "0.020000"]


def test_trc_round_trip(walk, tmp_path):
    perf, _ = walk
    path = tmp_path / "walk.trc"
    write_trc(perf.trial, path)
    back = read_trc(path)
    assert back.rate == perf.trial.rate and back.units == perf.trial.units
    assert list(back.markers) == list(perf.trial.markers)
    for k, v in perf.trial.markers.items():
        np.testing.assert_allclose(back.markers[k], v, atol=1e-6, equal_nan=True)
    assert np.isnan(back.markers["RKNE"][3:6]).all() and np.isfinite(back.markers["RKNE"][6]).all()


def test_mot_round_trip_of_a_run_and_a_fit(walk, tmp_path):
    perf, result = walk
    fit = mt.ik.solve(mt.load_script(SCRIPT), perf.trial)
    for res in (result, fit):
        path = tmp_path / f"{res.engine}.mot"
        write_mot(res, path)
        header, cols = read_mot(path)
        assert header["inDegrees"] == "yes" and int(header["nRows"]) == res.n_frames
        assert int(header["nColumns"]) == len(cols)
        np.testing.assert_allclose(cols["time"], res.time, atol=1e-6)
        np.testing.assert_allclose(np.stack([cols[c] for c in ("root_tx", "root_ty", "root_tz")], 1),
                                   res.position("root") * 0.0254, atol=1e-6)
        for j in ("rknee", "lelbow"):
            got = np.stack([cols[c] for c in mot_labels(j, "ZXY")], axis=1)
            np.testing.assert_allclose(got, res.angles(j), atol=1e-5, equal_nan=True)


def test_mot_labels_of_proper_euler():
    assert mot_labels("rknee", "ZXY") == ["rknee_Z", "rknee_X", "rknee_Y"]
    assert mot_labels("rknee", "zxz") == ["rknee_Z1", "rknee_X", "rknee_Z3"]


def test_writers_refuse_their_input_and_leave_nothing_half_written(walk, tmp_path):
    perf, result = walk
    src = tmp_path / "walk.trc"
    write_trc(perf.trial, src)
    back = read_trc(src)
    with pytest.raises(DataError, match="refusing to overwrite"):
        write_trc(back, src)
    with pytest.raises(DataError, match="no marker 'NOPE'"):
        write_trc(perf.trial, tmp_path / "x.trc", markers=["NOPE"])
    assert not (tmp_path / "x.trc").exists()
    with pytest.raises(DataError, match="not a joint"):
        write_mot(result, tmp_path / "x.mot", joints=["nope"])
    assert sorted(os.listdir(tmp_path)) == ["walk.trc"]


def test_readers_name_file_and_line(tmp_path):
    bad = tmp_path / "bad.trc"
    bad.write_text("hello\n")
    with pytest.raises(DataError, match="bad.trc:1: not a TRC file"):
        read_trc(bad)
    mot = tmp_path / "bad.mot"
    mot.write_text("x\nnRows=2\nendheader\ntime\ta\n0\t1\n0.1\tz\n")
    with pytest.raises(DataError, match="bad.mot:6: a value is not a number"):
        read_mot(mot)
    mot.write_text("x\nversion=1\n")
    with pytest.raises(DataError, match="no endheader"):
        read_mot(mot)


def test_a_truncated_trc_is_an_error_not_fewer_frames(walk, tmp_path):
    """A TRC cut in the middle of a row read as 2 frames, the cut row's missing cells as gaps."""
    trial = walk[0].trial
    whole = tmp_path / "w.trc"
    write_trc(trial, whole)
    text = whole.read_text()
    cut = tmp_path / "cut.trc"
    cut.write_text(text[: len(text) // 3])
    with pytest.raises(DataError, match=rf"cut.trc: the header says NumFrames {trial.n_frames}, the file has \d+ rows \(truncated\?\)"):
        read_trc(cut)
    assert read_trc(whole).n_frames == trial.n_frames


@settings(max_examples=25, deadline=None)
@given(values=st.lists(st.floats(-1e4, 1e4, allow_nan=False), min_size=6, max_size=6),
       rate=st.sampled_from([30.0, 100.0, 120.0]))
def test_trc_round_trip_property(values, rate, tmp_path_factory):
    arr = np.array(values).reshape(2, 3)
    trial = mt.Trial.from_arrays({"M1": arr}, rate=rate, units="mm")
    path = tmp_path_factory.mktemp("trc") / "p.trc"
    write_trc(trial, path)
    back = read_trc(path)
    np.testing.assert_allclose(back.markers["M1"], arr, atol=5e-7)
    assert back.rate == rate
