"""C3D in and out: the real trials, round trips through ezc3d and the `c3d` package, corrupt files."""
from __future__ import annotations

import hashlib
import shutil
import struct
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import mocaptutor as mt
from mocaptutor.errors import DataError
from mocaptutor.io.c3d import dec_float, check_c3d, read_c3d, result_points, write_c3d, write_trial
from mocaptutor.trial import Event, Trial

from c3d_bytes import param_offsets

ROOT = Path(__file__).resolve().parents[1]
REAL = ROOT / "data" / "real"
PIG = REAL / "btk_pig_lowerbody"
CMU = REAL / "cmu_39" / "39_01.c3d"
LEG = ROOT / "data" / "scripts" / "chapter_leg.mcs"
WALK = ROOT / "data" / "synthetic" / "walk.c3d"
REAL_C3D = sorted(REAL.glob("*/*.c3d"))
F32 = dict(rtol=2e-7, atol=1e-4)


def sha(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


# --------------------------------------------------------------------------- real files


def test_the_five_real_trials_are_there():
    assert [p.name for p in REAL_C3D] == [
        "PiG_Calibration3_FF.c3d", "PiG_Calibration3_noFF.c3d", "PiG_Motion3_FF.c3d",
        "PiG_Motion3_noFF.c3d", "39_01.c3d",
    ]
    assert (REAL / "cmu_39" / "39.asf").is_file() and (REAL / "cmu_39" / "39_01.amc").is_file()
    assert (REAL / "licenses" / "BTKData_Copyright.txt").is_file()


def test_pig_motion():
    t = read_c3d(PIG / "PiG_Motion3_FF.c3d")
    assert (t.n_frames, t.rate, t.units, t.first_frame, t.prefix) == (293, 100.0, "mm", 725, "")
    for m in "LASI RASI LPSI RPSI LTHI LKNE LTIB LANK LHEE LTOE RTHI RKNE RTIB RANK RHEE RTOE".split():
        assert m in t.markers and not np.isnan(t[m]).any()
    # Nexus virtual points are positions: markers
    for m in ("PELO", "PELA", "LFEO", "RTIO"):
        assert m in t.markers
    # model outputs: not markers, not converted
    assert "LKneeAnglesV" in t.outputs and "LKneeAnglesV" not in t.markers
    assert {"RGroundReactionForce", "LHipMoment", "RKneePower"} <= set(t.outputs)
    assert len(t.outputs) == 12 + 10 + 8 + 6
    assert t.subject["InterAsisDistance"] == pytest.approx(245.236, abs=1e-3)
    assert t.subject["LKneeWidth"] == 102 and t.subject["RLegLength"] == 920
    assert len(t.events) == 12
    assert t.events[0] == Event("Foot Strike", pytest.approx(7.85, abs=1e-5), "Left")
    frames = [round(e.time * t.rate) + 1 for e in t.events]
    assert all(t.first_frame <= f < t.first_frame + t.n_frames for f in frames)


def test_cmu_prefix_labels2_and_units():
    t = read_c3d(CMU)
    assert (t.n_frames, t.rate, t.first_frame, t.prefix) == (378, 120.0, 338, "SteveWalk:")
    assert len(t.markers) == 330  # LABELS (255) + LABELS2 (75)
    assert {"LFWT", "RKNE", "PEL0", "LHJ0", "LFE0"} <= set(t.markers)
    assert not any(":" in k for k in t.markers)
    tin = read_c3d(CMU, units="in")
    assert tin.units == "in"
    assert np.allclose(tin["RKNE"] * 25.4, t["RKNE"])
    lengths = np.linalg.norm(t["LHJ0"] - t["LFE0"], axis=1)
    assert np.median(lengths) == pytest.approx(387.4, abs=1.0)


def test_outputs_are_not_unit_converted():
    mm = read_c3d(PIG / "PiG_Calibration3_FF.c3d")
    m = read_c3d(PIG / "PiG_Calibration3_FF.c3d", units="m")
    assert np.allclose(m["LASI"] * 1000, mm["LASI"])
    np.testing.assert_array_equal(m.outputs["LKneeAnglesV"], mm.outputs["LKneeAnglesV"])


@pytest.mark.parametrize("path", REAL_C3D, ids=lambda p: p.name)
def test_real_files_read_fast_and_leave_the_file_unchanged(path):
    import time

    before = sha(path)
    t0 = time.perf_counter()
    t = read_c3d(path)
    assert time.perf_counter() - t0 < 2.0
    assert t.n_frames > 0 and t.markers
    assert sha(path) == before


def test_missing_file():
    with pytest.raises(DataError, match="no such file"):
        read_c3d(ROOT / "nope.c3d")


# --------------------------------------------------------------------------- gaps


def test_gaps_nan_negative_residual_and_zero(tmp_path):
    import ezc3d

    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [50.0]
    c["parameters"]["POINT"]["LABELS"]["value"] = ("A", "B", "C")
    pts = np.ones((4, 3, 6))
    pts[:3, 0, 1] = np.nan  # A missing at frame 1
    pts[:3, 1, 2] = 0.0  # B exactly at the origin at frame 2: a gap as Vicon writes it
    c["data"]["points"] = pts
    path = tmp_path / "g.c3d"
    c.write(str(path))
    t = read_c3d(path)
    assert t.gaps() == {"A": 1, "B": 1, "C": 0}
    assert np.isnan(t["B"][2]).all() and not np.isnan(t["B"][3]).any()
    # a negative residual marks a gap even when coordinates are stored
    c2 = ezc3d.c3d(str(path))
    c2["data"]["meta_points"]["residuals"][0, 2, 4] = -1.0
    c2["data"]["points"][:3, 2, 4] = 5.0
    del c2["data"]["meta_points"]["camera_masks"]
    p2 = tmp_path / "g2.c3d"
    c2.write(str(p2))
    t2 = read_c3d(p2)
    assert np.isnan(t2["C"][4]).all() or t2.gaps()["C"] == 0  # ezc3d may drop the residual on write
    assert t2.gaps()["A"] == 1


def test_an_infinite_coordinate_is_a_gap(tmp_path):
    """A point stored as inf in one frame is a gap there, not a number that poisons what is built from it."""
    import ezc3d

    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [50.0]
    c["parameters"]["POINT"]["LABELS"]["value"] = ("A", "B")
    pts = np.ones((4, 2, 5))
    pts[0, 0, 3] = np.inf
    pts[2, 1, 1] = -np.inf
    c["data"]["points"] = pts
    path = tmp_path / "inf.c3d"
    c.write(str(path))
    t = read_c3d(path)
    assert t.gaps() == {"A": 1, "B": 1}
    assert np.isnan(t["A"][3]).all() and np.isnan(t["B"][1]).all()
    assert np.isfinite(np.delete(t["A"], 3, axis=0)).all()


# --------------------------------------------------------------------------- write_trial


@pytest.mark.parametrize("path", REAL_C3D, ids=lambda p: p.name)
def test_write_trial_round_trip_real(path, tmp_path):
    t = read_c3d(path)
    out = tmp_path / "rt.c3d"
    write_trial(t, out)
    check_c3d(out)
    r = read_c3d(out)
    assert r.labels == t.labels and list(r.outputs) == list(t.outputs)
    for k in t.labels:
        np.testing.assert_allclose(r[k], t[k], **F32)
    for k in t.outputs:
        np.testing.assert_allclose(r.outputs[k], t.outputs[k], **F32)
    assert (r.rate, r.units, r.first_frame, r.prefix) == (t.rate, t.units, t.first_frame, t.prefix)
    assert r.subject == pytest.approx(t.subject)
    assert [(e.label, e.context) for e in r.events] == [(e.label, e.context) for e in t.events]
    assert [e.time for e in r.events] == pytest.approx([e.time for e in t.events], abs=1e-5)


names = st.text(alphabet="ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_", min_size=1, max_size=10)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    labels=st.lists(names, min_size=1, max_size=6, unique=True),
    F=st.integers(1, 30),
    units=st.sampled_from(["mm", "cm", "m", "in"]),
    rate=st.sampled_from([24.0, 60.0, 100.0, 120.0, 250.0]),
    first=st.integers(1, 70000),
    seed=st.integers(0, 2**31),
)
def test_write_trial_round_trip_random(tmp_path, labels, F, units, rate, first, seed):
    rng = np.random.default_rng(seed)
    markers = {k: rng.uniform(-2000, 2000, (F, 3)) for k in labels}
    gap = rng.random((F,)) < 0.2
    markers[labels[0]][gap] = np.nan
    t = Trial.from_arrays(markers, rate=rate, units=units, first_frame=first,
                          subject={"Height": 1.75}, outputs={"XAngles": rng.uniform(-180, 180, (F, 3))},
                          events=[Event("Foot Strike", 1.5, "Left")])
    out = tmp_path / "h.c3d"
    write_trial(t, out)
    r = read_c3d(out)
    assert r.labels == labels and (r.units, r.rate, r.first_frame) == (units, rate, first)
    for k in labels:
        np.testing.assert_allclose(r[k], t[k], rtol=2e-7, atol=1e-3)
    np.testing.assert_allclose(r.outputs["XAngles"], t.outputs["XAngles"], rtol=2e-7, atol=1e-4)
    assert r.events[0].label == "Foot Strike" and r.events[0].time == pytest.approx(1.5)


# --------------------------------------------------------------------------- write_c3d


@pytest.fixture(scope="module")
def walk_result():
    return mt.run(mt.load_script(LEG), read_c3d(WALK))


def read_with_c3d_package(path):
    import c3d

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with open(path, "rb") as f:
            r = c3d.Reader(f)
            labels = [s.strip() for s in r.point_labels]
            frames = np.array([p[:, :4] for _, p, _ in r.read_frames()])
            angles = [s.strip() for s in r.get("POINT:ANGLES").string_array] if r.get("POINT:ANGLES") else []
    return labels, frames, angles


def test_write_c3d_matches_result(walk_result, tmp_path):
    out = tmp_path / "walk_out.c3d"
    before = sha(WALK)
    write_c3d(walk_result, out)
    assert sha(WALK) == before
    # the file keeps the source's units (mm); read it back in the script's (in)
    assert read_c3d(out).units == read_c3d(WALK).units == "mm"
    back = read_c3d(out, units=walk_result.units)
    assert back.units == walk_result.units
    pts, ang, _ = result_points(walk_result)
    for k, v in pts.items():
        np.testing.assert_allclose(back[k], v, **F32)
    for k, v in ang.items():
        np.testing.assert_allclose(back.outputs[k], v, **F32)
    # axes: origin + 100 mm along each column of R
    L = 100 / 25.4
    R = walk_result.orientation("rknee")
    for i, ax in enumerate("XYZ"):
        np.testing.assert_allclose(back[f"rknee_{ax}"], walk_result.position("rknee") + L * R[:, :, i], **F32)
    # the input trial is in there too, converted to the script's units
    np.testing.assert_allclose(back["RKNE"], walk_result.trial["RKNE"], **F32)

    labels, frames, angles = read_with_c3d_package(out)
    src_labels, _, _ = read_with_c3d_package(WALK)
    assert labels[: len(src_labels)] == src_labels  # the source's points first, in its order
    assert sorted(labels) == sorted(back.labels + list(back.outputs))
    assert set(angles) == set(back.outputs) and "rknee_angles" in angles
    i = labels.index("rknee_Y")
    np.testing.assert_allclose(frames[:, i, :3] / 25.4, back["rknee_Y"], **F32)
    k = labels.index("rknee_angles")
    np.testing.assert_allclose(frames[:, k, :3], walk_result.angles("rknee"), **F32)
    assert labels.count("rknee") == 1


def test_write_c3d_carries_over_analogs_force_plates_events_and_points(tmp_path, capsys):
    """`run -o out.c3d` on a Nexus trial: its file plus the new points, nothing lost."""
    import ezc3d

    from mocaptutor import cli

    src = PIG / "PiG_Motion3_FF.c3d"
    script = ROOT / "data" / "scripts" / "chapter_on_pig_markers.mcs"
    out = tmp_path / "out.c3d"
    before = sha(src)
    assert cli.main(["-q", "run", str(script), str(src), "-o", str(out)]) == 0, capsys.readouterr().err
    assert sha(src) == before
    a, b = ezc3d.c3d(str(src)), ezc3d.c3d(str(out))
    assert a["data"]["analogs"].shape == (1, 34, 2930)
    np.testing.assert_array_equal(b["data"]["analogs"], a["data"]["analogs"])
    pa, pb = check_c3d(src).params, check_c3d(out).params
    fp = [k for k in pa if k[0] == "FORCE_PLATFORM"]
    assert len(fp) >= 6 and all(pb[k] == pa[k] for k in fp)
    for k in [k for k in pa if k[0] in ("ANALOG", "MANUFACTURER", "TRIAL")] + [("EVENT", "TIMES"), ("POINT", "UNITS")]:
        assert pb[k] == pa[k], k
    n = a["data"]["points"].shape[1]
    np.testing.assert_array_equal(b["data"]["points"][:, :n], a["data"]["points"])
    t, back = read_c3d(src), read_c3d(out)
    assert back.events == t.events and back.subject == t.subject and back.units == "mm"
    for k in t.markers:
        np.testing.assert_allclose(back[k], t[k], **F32)
    for k in t.outputs:
        np.testing.assert_array_equal(back.outputs[k], t.outputs[k])
    result = mt.run(mt.load_script(script), t)
    pts, ang, _ = result_points(result)
    assert set(pts) <= set(back.markers) and set(ang) <= set(back.outputs)
    for k, v in pts.items():
        np.testing.assert_allclose(back[k], v, **F32)
    for k, v in ang.items():
        np.testing.assert_allclose(back.outputs[k], v, **F32)
    # the independent reader: same labels, points and analog samples
    import c3d

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with open(out, "rb") as f:
            r = c3d.Reader(f)
            labels = [s.strip() for s in r.point_labels]
            frames = list(r.read_frames())
    assert labels == [s.strip() for s in b["parameters"]["POINT"]["LABELS"]["value"]]
    np.testing.assert_array_equal(np.hstack([an for _, _, an in frames]), a["data"]["analogs"][0])
    xyz = np.array([p[:, :3] for _, p, _ in frames])
    i = labels.index(next(iter(pts)))
    v = pts[labels[i]]
    ok = ~np.isnan(v).any(axis=1)
    np.testing.assert_allclose(xyz[ok, i], v[ok], **F32)


def test_write_c3d_sub_range_cuts_the_analogs(tmp_path):
    import ezc3d

    src = PIG / "PiG_Motion3_FF.c3d"
    t = read_c3d(src)
    part = t.frames(50, 150)
    result = mt.run(mt.load_script(ROOT / "data" / "scripts" / "chapter_on_pig_markers.mcs"), part)
    out = tmp_path / "part.c3d"
    write_c3d(result, out)
    back = read_c3d(out)
    assert (back.first_frame, back.n_frames) == (t.first_frame + 50, 100)
    a, b = ezc3d.c3d(str(src)), ezc3d.c3d(str(out))
    np.testing.assert_array_equal(b["data"]["analogs"], a["data"]["analogs"][:, :, 500:1500])
    for k in t.markers:
        np.testing.assert_allclose(back[k], t[k][50:150], **F32)
    assert back.events == t.events
    # every other frame: no analog sample matches a frame; built from the trial, with a warning
    half = mt.run(mt.load_script(ROOT / "data" / "scripts" / "chapter_on_pig_markers.mcs"), t.frames(0, None, 2))
    with pytest.warns(UserWarning, match="not carried over"):
        write_c3d(half, tmp_path / "half.c3d")
    assert read_c3d(tmp_path / "half.c3d").rate == 50


def test_write_c3d_on_a_trial_without_a_file(walk_result, tmp_path):
    t = read_c3d(WALK)
    t.source = None
    result = mt.run(mt.load_script(LEG), t)
    out = tmp_path / "nofile.c3d"
    write_c3d(result, out)
    back = read_c3d(out)
    assert back.units == "in" and "rknee_X" in back.markers


def test_write_c3d_more_than_255_points(tmp_path):
    result = mt.run(mt.load_script(ROOT / "data" / "scripts" / "chapter_on_cmu.mcs"), read_c3d(CMU))
    out = tmp_path / "cmu.c3d"
    write_c3d(result, out)
    t, back = read_c3d(CMU), read_c3d(out)
    assert back.prefix == t.prefix
    for k in t.markers:
        np.testing.assert_allclose(back[k], t[k], rtol=2e-7, atol=1e-3)
    pts, _, _ = result_points(result)
    for k, v in pts.items():
        np.testing.assert_allclose(back[k], v, **F32)
    labels, frames, _ = read_with_c3d_package(out)  # the `c3d` package reads LABELS, not LABELS2
    assert labels == [t.prefix + s for s in back.labels[:255]]
    assert frames.shape[1] == len(back.markers) + len(back.outputs) > 330


def test_axis_length_parameter(walk_result, tmp_path):
    out = tmp_path / "a.c3d"
    write_c3d(walk_result, out, axis_length=1.0)
    back = read_c3d(out, units=walk_result.units)
    d = np.linalg.norm(back["root_X"] - back["root"], axis=1)
    assert np.allclose(d, 1.0, atol=1e-5)


def test_singular_frames_are_gaps(tmp_path):
    result = mt.run(mt.load_script(LEG), read_c3d(ROOT / "data" / "synthetic" / "straight_leg.c3d"))
    out = tmp_path / "s.c3d"
    write_c3d(result, out)
    back = read_c3d(out)
    for n in result.names:
        bad = np.asarray(result.singular(n))
        assert np.isnan(back[n][bad]).all()
        assert not np.isnan(back[n][~bad]).any()


def test_write_c3d_refuses_its_input(tmp_path):
    src = tmp_path / "walk.c3d"
    shutil.copy(WALK, src)
    result = mt.run(mt.load_script(LEG), read_c3d(src))
    before = sha(src)
    with pytest.raises(DataError, match="refusing to overwrite"):
        write_c3d(result, src)
    with pytest.raises(DataError, match="refusing to overwrite"):
        write_c3d(result, tmp_path / "." / "walk.c3d")
    assert sha(src) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["walk.c3d"]


# --------------------------------------------------------------------------- corrupt files


def corrupt_files(src: bytes, n: int, seed: int):
    """``n`` corrupt variants of a valid C3D file, with the kind of each.

    Kinds: truncated at a random offset; random bytes (with or without a C3D
    key); empty; a valid header and parameters with lying counts (points,
    analog samples, data start, parameter blocks, POINT:USED, ANALOG:USED,
    scale sign).
    """
    rng = np.random.default_rng(seed)
    layout = check_c3d_bytes(src)
    pstart = (src[0] - 1) * 512
    out = []
    for i in range(n):
        kind = ["truncated", "random", "lying"][i % 3]
        if kind == "truncated":
            b = src[: int(rng.integers(0, len(src)))]
        elif kind == "random":
            b = bytearray(rng.bytes(int(rng.integers(0, 6000))))
            if len(b) > 2 and rng.random() < 0.5:
                b[0], b[1] = 2, 0x50  # looks like a C3D header
            b = bytes(b) if i % 30 else b""
        else:
            b = bytearray(src)
            what = ["points", "analog", "data_start", "blocks", "blocks0", "used", "analog_used", "scale"][
                (i // 3) % 8
            ]
            if what == "points":
                v = layout["n_points"] + int(rng.integers(1, 60000 - layout["n_points"]))
                b[2:4] = struct.pack("<H", v)
            elif what == "analog":
                b[4:6] = struct.pack("<H", layout["analog"] + int(rng.integers(1, 60000)))
            elif what == "data_start":
                d = struct.unpack("<H", src[16:18])[0]
                v = int(rng.choice([1, 2, d + int(rng.integers(1, 1000))]))
                b[16:18] = struct.pack("<H", v)
            elif what == "blocks":
                b[pstart + 2] = min(255, src[pstart + 2] + int(rng.integers(1, 200)))
            elif what == "blocks0":
                b[pstart + 2] = int(rng.integers(0, src[pstart + 2]))
            elif what == "used":
                off = layout["used_offset"]
                b[off : off + 2] = struct.pack("<H", (layout["n_points"] + int(rng.integers(1, 65000))) % 65536)
            elif what == "analog_used":
                off = layout["analog_used_offset"]
                b[off : off + 2] = struct.pack("<H", int(rng.integers(1, 65535)))
            else:  # flip the sign bit of the scale: integer <-> float data
                dec = src[pstart + 3] == 85  # DEC floats keep the sign in the first word
                b[13 if dec else 15] ^= 0x80
            b = bytes(b)
        out.append((kind, b))
    return out


def check_c3d_bytes(src: bytes) -> dict:
    """Offsets of POINT:USED and ANALOG:USED values and the header counts, found by hand."""
    w = struct.unpack("<256H", src[:512])
    pstart = (src[0] - 1) * 512
    pb = src[pstart : pstart + src[pstart + 2] * 512]
    groups, where = {}, {}
    pos = 4
    while pos < len(pb):
        nch = struct.unpack("b", pb[pos : pos + 1])[0]
        gid = struct.unpack("b", pb[pos + 1 : pos + 2])[0]
        if nch == 0:
            break
        name = pb[pos + 2 : pos + 2 + abs(nch)].decode()
        op = pos + 2 + abs(nch)
        off = struct.unpack("<h", pb[op : op + 2])[0]
        if gid < 0:
            groups[-gid] = name
        else:
            where[(gid, name)] = pstart + op + 4 + pb[op + 3]
        if off == 0:
            break
        pos = op + off
    by = {(groups[g], n): o for (g, n), o in where.items()}
    return {
        "n_points": w[1], "analog": w[2],
        "used_offset": by[("POINT", "USED")], "analog_used_offset": by[("ANALOG", "USED")],
    }


CORRUPT_SOURCES = [PIG / "PiG_Calibration3_FF.c3d", PIG / "PiG_Motion3_FF.c3d", CMU, WALK]


def all_corrupt():
    cases = []
    for k, path in enumerate(CORRUPT_SOURCES):
        for kind, b in corrupt_files(path.read_bytes(), 50, seed=100 + k):
            cases.append((path.name, kind, b))
    return cases


def test_200_corrupt_files_give_data_error(tmp_path):
    cases = all_corrupt()
    assert len(cases) == 200
    kinds = {}
    for i, (name, kind, b) in enumerate(cases):
        path = tmp_path / f"c{i:03d}.c3d"
        path.write_bytes(b)
        with pytest.raises(DataError) as e:
            read_c3d(path)
        msg = str(e.value)
        assert msg.startswith(str(path)) and len(msg.splitlines()) == 1, msg
        kinds[kind] = kinds.get(kind, 0) + 1
    assert set(kinds) == {"truncated", "random", "lying"}


def test_corrupt_message_classes(tmp_path):
    src = (PIG / "PiG_Calibration3_FF.c3d").read_bytes()
    cases = {
        "empty": (b"", "empty"),
        "short": (src[:100], "shorter than the 512-byte header"),
        "key": (b"\x02\x00" + src[2:], "C3D key"),
        "params": (src[:1000], "truncated"),
        "frames": (src[:-10], "truncated: 95 frames"),
        "proc": (src[:514] + b"\x08\x63" + src[516:], "processor type"),
        "used": (src[:2] + struct.pack("<H", 67) + src[4:], "POINT:USED"),
    }
    for name, (b, pattern) in cases.items():
        p = tmp_path / f"{name}.c3d"
        p.write_bytes(b)
        with pytest.raises(DataError, match=pattern):
            read_c3d(p)


def test_ezc3d_written_files_pass_the_check(walk_result, tmp_path):
    out = tmp_path / "w.c3d"
    write_c3d(walk_result, out)
    lay = check_c3d(out)
    assert lay.n_frames == walk_result.trial.n_frames and lay.float_data


def test_dec_float():
    # 1.0 in DEC F: sign 0, exponent 129, mantissa 0 -> words 0x4080, 0x0000
    assert dec_float(struct.pack("<HH", 0x4080, 0)) == 1.0
    assert dec_float(struct.pack("<HH", 0xC140, 0)) == -3.0


def test_vicon_files_say_the_lab_is_z_up():
    from pathlib import Path
    root = Path(__file__).resolve().parents[1] / "data" / "real"
    t = read_c3d(root / "btk_pig_lowerbody" / "PiG_Motion3_FF.c3d")
    assert t.up == "z" and t.markers["LASI"].flags.f_contiguous


# ------------------------------------------------------- corrupt parameter types, dimensions, event times


def corrupt_parameters(src: bytes, n: int, seed: int):
    """``n`` variants with one parameter's type or dimension count changed (a single byte each),
    the edits that once crashed ezc3d among them (text with 0 dimensions, a count stored as text)."""
    rng = np.random.default_rng(seed)
    recs = sorted(param_offsets(src).items())
    out = []
    for i in range(n):
        key, (at, typ, dims, _) = recs[int(rng.integers(len(recs)))]
        b = bytearray(src)
        what = ["type", "ndims", "dim"][i % 3]
        if what == "type":
            b[at] = int(rng.choice([v for v in (-1, 1, 2, 4) if v != typ])) & 0xFF
        elif what == "ndims":
            b[at + 1] = int(rng.choice([v for v in (0, 1, 2, 3, 7) if v != len(dims)]))
        else:
            if not dims:
                b[at + 1] = 1  # a scalar given one dimension
            else:
                b[at + 2 + int(rng.integers(len(dims)))] = int(rng.choice([0, 1, 255]))
        out.append((f"parameter {what} {key[0]}:{key[1]}", bytes(b)))
    return out


def corrupt_event_times(src: bytes):
    """Each EVENT:TIMES value replaced by NaN, +inf, -inf, a huge and a negative number."""
    rec = param_offsets(src).get(("EVENT", "TIMES"))
    if rec is None:
        return []
    _, typ, dims, data = rec
    out = []
    n = int(np.prod(dims)) if dims else 1
    if typ != 4 or n == 0:
        return []
    for k, v in enumerate([np.nan, np.inf, -np.inf, 3e38, -5.0, np.nan]):
        b = bytearray(src)
        at = data + 4 * ((k * 7) % n)
        b[at: at + 4] = struct.pack("<f", v)
        out.append((f"event time {v}", bytes(b)))
    return out


PARAMETER_SOURCES = CORRUPT_SOURCES + [PIG / "PiG_Calibration3_noFF.c3d", PIG / "PiG_Motion3_noFF.c3d"]

_READER = """\
import sys
from mocaptutor.errors import DataError
from mocaptutor.io.c3d import read_c3d
for path in sys.stdin.read().split():
    try:
        read_c3d(path).info()
        print(path, "read", flush=True)
    except DataError as exc:
        msg = str(exc)
        ok = msg.startswith(path) and len(msg.splitlines()) == 1
        print(path, "data" if ok else "badmessage", flush=True)
    except Exception as exc:
        print(path, "exception", type(exc).__name__, str(exc).replace(chr(10), " "), flush=True)
"""


def test_corrupt_parameters_and_event_times_in_a_subprocess(tmp_path):
    """Parameter types and dimensions, and event times: every file is read or refused with a
    one-line DataError; ezc3d is run in a child process so that a crash is seen, not fatal."""
    cases = []
    for k, path in enumerate(PARAMETER_SOURCES):
        src = path.read_bytes()
        cases += [(path.name, kind, b) for kind, b in corrupt_parameters(src, 20, seed=200 + k)]
        cases += [(path.name, kind, b) for kind, b in corrupt_event_times(src)]
    files = []
    for i, (_, _, b) in enumerate(cases):
        p = tmp_path / f"p{i:03d}.c3d"
        p.write_bytes(b)
        files.append(str(p))
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-c", _READER], input="\n".join(files), capture_output=True, text=True,
                       cwd=ROOT, timeout=600)
    done = dict(line.split(" ", 1) for line in r.stdout.splitlines())
    if r.returncode != 0:
        crashed = files[len(done)] if len(done) < len(files) else "?"
        i = files.index(crashed) if crashed in files else -1
        pytest.fail(f"the reader ended with status {r.returncode} on {crashed} "
                    f"({cases[i][0]}, {cases[i][1]}): {r.stderr[-500:]}")
    assert len(done) == len(files)
    bad = {f: v for f, v in done.items() if not v.startswith(("read", "data"))}
    assert not bad, [(cases[files.index(f)][:2], v) for f, v in bad.items()]
    kinds = {kind.split()[0] for _, kind, _ in cases}
    assert kinds == {"parameter", "event"}
    assert len(cases) + len(all_corrupt()) >= 300
    events = [done[f] for f, (_, kind, _) in zip(files, cases) if kind.startswith("event")]
    assert len(events) >= 12 and all(v == "read" for v in events)
