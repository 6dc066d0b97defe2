"""Running scripts: the chapter's leg by hand, both engines agree, policies, step-through, re-use."""
import itertools

import numpy as np
import pytest
from hypothesis import example, given, settings, strategies as st, HealthCheck

import mocaptutor as mt
from mocaptutor.singular import singular_measure
from mocaptutor.angles import matrix_from_euler

LEG = """\
units in
param hip 6
param knee 2
param thigh 15
param shin 14
pass 1
position root RHIP LHIP .5
orient root RHIP x+ LBAK z+,
rotate root x+ 45.
position rhips root RHIP 0
move rhips hip 0 0
position rknee RKNE RANK 0
orient rknee RANK Y- RHIP Z+
move rknee -knee 0 0
position rankle RANK RKNE 0
orient rankle RKNE Y+ RHIP Z+
move rankle -knee 0 0.
pass 2
orient rhips rknee Y- rankle Z+
position rknee rhips rknee 0
move rknee 0 -thigh 0,
orient rknee rankle Y- rhips Z-
position rankle rknee rankle 0
move rankle 0 -shin 0.
joint root
joint rhips root
joint rknee rhips
joint rankle rknee
"""


def hand_trial(F=3, units="in"):
    """Root at the origin in the lab's axes, hip joint (6,0,0), knee (6,-12,-9), ankle (6,-26,-9)."""
    m = {
        "RHIP": [8, 0, 0], "LHIP": [-8, 0, 0], "LBAK": [0, 1, 1],
        "RKNE": [8, -12, -9], "RANK": [8, -26, -9],
    }
    s = 25.4 if units == "mm" else 1.0
    return mt.Trial.from_arrays({k: np.tile(np.array(v, float) * s, (F, 1)) for k, v in m.items()},
                                rate=120.0, units=units)


def test_chapter_leg_by_hand():
    r = mt.run(LEG, hand_trial())
    # root: x at RHIP, z towards LBAK (45 deg up-back), turned 45 down: the lab's own axes
    np.testing.assert_allclose(r.orientation("root")[0], np.eye(3), atol=1e-15)
    np.testing.assert_allclose(r.position("root")[0], [0, 0, 0])
    # pass 1 (after 11 commands): markers displaced 2 in medially
    st1 = r.state("1")
    np.testing.assert_allclose(st1["rhips"][0][0], [6, 0, 0])
    np.testing.assert_allclose(st1["rknee"][0][0], [6, -12, -9])
    np.testing.assert_allclose(st1["rknee"][1][0], np.eye(3), atol=1e-15)
    np.testing.assert_allclose(st1["rankle"][0][0], [6, -26, -9])
    # pass 2: thigh aimed at the knee: y = (0, .8, .6), z = (0, -.6, .8)
    Rh = r.orientation("rhips")[0]
    np.testing.assert_allclose(Rh, [[1, 0, 0], [0, .8, -.6], [0, .6, .8]], atol=1e-15)
    np.testing.assert_allclose(r.position("rknee")[0], [6, -12, -9], atol=1e-14)
    # the second pass's Z- flips the knee's z and x (semantics note)
    np.testing.assert_allclose(r.orientation("rknee")[0], np.diag([-1.0, 1, -1]), atol=1e-15)
    np.testing.assert_allclose(r.position("rankle")[0], [6, -26, -9], atol=1e-14)
    # hip flexion 36.87 deg about x (cos = .8), in ZXY
    np.testing.assert_allclose(r.angles("rhips")[0], [0, np.degrees(np.arctan2(.6, .8)), 0], atol=1e-12)
    # bone lengths are the parameters
    bl = r.bone_lengths()
    np.testing.assert_allclose(bl["rknee"], 15) and np.testing.assert_allclose(bl["rankle"], 14)
    np.testing.assert_allclose(bl["rhips"], 6)
    # the relative knee frame: R_hips^T R_knee
    Rk = r.orientation("rknee")[0]
    np.testing.assert_allclose(matrix_from_euler("ZXY", r.angles("rknee")[0]), Rh.T @ Rk, atol=1e-12)


def test_units_are_converted_on_reading():
    a = mt.run(LEG, hand_trial(units="in"))
    b = mt.run(LEG, hand_trial(units="mm"))
    assert b.units == "in"
    for n in a.names:
        np.testing.assert_allclose(b.position(n), a.position(n), atol=1e-12)


def test_params_override_defaults():
    r = mt.run(LEG, hand_trial(), params={"thigh": 10})
    np.testing.assert_allclose(r.bone_lengths()["rknee"], 10)
    assert r.params["thigh"] == 10 and r.params["shin"] == 14


def test_step_through_and_passes():
    s = mt.parse_script(LEG)
    t = hand_trial()
    r3 = mt.run(s, t, stop=3)
    assert r3.names == ["root"] and len(r3.trace) == 3
    full = mt.run(s, t)
    np.testing.assert_array_equal(r3.orientation("root"), full.step(2).marker.orientation)
    # the state after command k equals a run stopped at k
    for k in range(len(s.commands) + 1):
        rk = mt.run(s, t, stop=k)
        st = full.state(k)
        assert sorted(st) == sorted(rk.names)
        for n in rk.names:
            np.testing.assert_array_equal(st[n][0], rk.position(n))
    p1 = mt.run(s, t, passes="1")
    np.testing.assert_allclose(p1.position("rknee"), full.position("rknee", after="1"))
    with pytest.raises(mt.ScriptError, match="does not exist at this point"):
        mt.run(s, t, passes="2")
    with pytest.raises(mt.ScriptError, match="no pass"):
        mt.run(s, t, passes="3")


def test_missing_marker_names_the_closest_labels():
    t = hand_trial()
    t.markers["RKNEE"] = t.markers.pop("RKNE")
    with pytest.raises(mt.ScriptError) as info:
        mt.run(LEG, t)
    e = info.value
    assert "no marker 'RKNE'" in e.message and "did you mean RKNEE" in e.message
    assert e.line == 12 and e.column == 16


def test_captured_marker_cannot_be_overwritten():
    with pytest.raises(mt.ScriptError, match="captured marker"):
        mt.run("position RKNE RHIP LHIP .5", hand_trial())


def straight_leg_trial(F=21):
    """The knee straightens at frame 10: RKNE, RANK and RHIP fall on one line there."""
    ang = np.radians(np.linspace(-20, 20, F))  # knee marker swings forward and back through the line
    rhip = np.tile([8.0, 0, 0], (F, 1))
    rank = np.tile([8.0, -29, 0], (F, 1))
    rkne = np.stack([np.full(F, 8.0), -15 * np.cos(ang), -15 * np.sin(ang)], axis=1)
    rthi = rkne + [0, 5, -2]
    return mt.Trial.from_arrays({"RHIP": rhip, "RANK": rank, "RKNE": rkne, "RTHI": rthi}, units="in")


KNEE = "units in\nposition rknee RKNE RANK 0\norient rknee RANK Y- RHIP Z+ {opt}\nmove rknee -2 0 0\n" \
       "copy shin rknee\n"


def test_straight_leg_is_flagged_in_exactly_that_frame():
    r = mt.run(KNEE.format(opt=""), straight_leg_trial())
    assert np.flatnonzero(r.singular("rknee")).tolist() == [10]
    assert np.isnan(r.orientation("rknee")[10]).all()
    assert np.isnan(r.position("rknee")[10]).all()  # the move needed that frame
    assert r.singular("shin")[10]  # propagated
    assert np.isfinite(r.orientation("rknee")[np.arange(21) != 10]).all()
    (rep,) = r.reports
    assert rep.line == 3 and rep.frames.tolist() == [10] and "line 3" in str(rep) and "frame" in str(rep)


def test_tolerance_widens_and_is_settable():
    t = straight_leg_trial()
    measure = singular_measure(t["RKNE"], t["RANK"], t["RHIP"])
    for opt, tol in [("tol=0.05", None), ("", 0.2), ("tol=0.2", 0.01)]:
        r = mt.run(KNEE.format(opt=opt), t, tol=tol)
        want = 0.05 if opt == "tol=0.05" else (0.2 if opt == "tol=0.2" else tol)  # per command beats run
        expect = np.flatnonzero(measure < want).tolist()
        assert np.flatnonzero(r.singular("rknee")).tolist() == expect
        assert 10 in expect
    assert len(np.flatnonzero(measure < 0.2)) > len(np.flatnonzero(measure < 0.05))


def test_hold_policy_keeps_last_good_second_axis():
    t = straight_leg_trial()
    r = mt.run(KNEE.format(opt="policy=hold"), t)
    assert r.singular("rknee")[10]
    R = r.orientation("rknee")
    assert np.isfinite(R).all()
    # frame 10's z is frame 9's z made square to frame 10's own y (which still aims at the ankle)
    y, z9 = R[10][:, 1], R[9][:, 2]
    v = z9 - (z9 @ y) * y
    np.testing.assert_allclose(R[10][:, 2], v / np.linalg.norm(v), atol=1e-12)
    np.testing.assert_allclose(-y, (t["RANK"][10] - t["RKNE"][10]) / np.linalg.norm(t["RANK"][10] - t["RKNE"][10]))
    (rep,) = r.reports
    assert rep.policy == "hold" and rep.resolved == 1


def test_fallback_marker_in_singular_frames_only():
    t = straight_leg_trial()
    r = mt.run(KNEE.format(opt="fallback=RTHI"), t)
    base = mt.run(KNEE.format(opt=""), t)
    R = r.orientation("rknee")
    assert np.isfinite(R).all()
    ok = np.arange(21) != 10
    np.testing.assert_array_equal(R[ok], base.orientation("rknee")[ok])
    at = mt.frames.Marker.captured
    expect, _ = mt.frames.orient(at(t["RKNE"][10:11]), at(t["RANK"][10:11]), mt.frames.parse_axis("Y-"),
                                 at(t["RTHI"][10:11]), mt.frames.parse_axis("Z+"))
    np.testing.assert_allclose(R[10], expect.orientation[0])


def test_error_policy_names_line_and_first_frame():
    t = straight_leg_trial()
    for engine in ("vector", "frame"):
        with pytest.raises(mt.SingularError) as info:
            mt.run(KNEE.format(opt="policy=error"), t, engine=engine)
        assert info.value.line == 3 and info.value.frame == 11  # frames are numbered from 1
    with pytest.raises(mt.SingularError):
        mt.run(KNEE.format(opt=""), t, singular="error")


def test_script_wide_policy():
    r = mt.run("singular hold\n" + KNEE.format(opt=""), straight_leg_trial())
    assert np.isfinite(r.orientation("rknee")).all() and r.reports[0].policy == "hold"


def test_coincident_points_flagged():
    t = straight_leg_trial()
    t.markers["RANK"] = t.markers["RANK"].copy()
    t.markers["RANK"][4] = t.markers["RKNE"][4]
    r = mt.run(KNEE.format(opt=""), t)
    assert np.flatnonzero(r.singular("rknee")).tolist() == [4, 10]


@pytest.mark.parametrize("policy", ["", "policy=hold", "fallback=RTHI"])
def test_engines_agree_on_singular_policies(policy):
    t = straight_leg_trial()
    a = mt.run(KNEE.format(opt=policy), t)
    b = mt.run(KNEE.format(opt=policy), t, engine="frame")
    _assert_same(a, b)
    assert [r.frames.tolist() for r in a.reports] == [r.frames.tolist() for r in b.reports]


def test_gaps_propagate_as_nan_but_are_not_singular():
    t = hand_trial(F=4)
    t.markers["RKNE"] = t.markers["RKNE"].copy()
    t.markers["RKNE"][2] = np.nan
    r = mt.run(LEG, t)
    assert np.isnan(r.position("rankle")[2]).all() and not r.singular("rankle").any()
    assert np.isfinite(r.position("rankle")[[0, 1, 3]]).all()
    _assert_same(r, mt.run(LEG, t, engine="frame"))


def test_previous_run_is_reused_where_nothing_changed():
    s = mt.parse_script(LEG)
    t = hand_trial()
    r1 = mt.run(s, t)
    r2 = mt.run(s, t, params={"shin": 12}, previous=r1)
    # everything before the shin's move is the very same array
    for a, b in zip(r1.trace, r2.trace):
        same = a.marker.position is b.marker.position
        assert same == (a.index < 16), a.command.text
    fresh = mt.run(s, t, params={"shin": 12})
    _assert_same(r2, fresh)


def _assert_same(a, b, atol=1e-12):
    assert a.names == b.names
    for n in a.names:
        np.testing.assert_allclose(a.position(n), b.position(n), atol=atol, rtol=0, err_msg=n)
        np.testing.assert_allclose(a.orientation(n), b.orientation(n), atol=atol, rtol=0, err_msg=n)
        np.testing.assert_array_equal(a.singular(n), b.singular(n), err_msg=n)


# --- random scripts over all five operations and all 24 axis pairs ------------------------------------

AXES = [a + s for a in "xyz" for s in "+-"]
PAIRS = [(a, b) for a, b in itertools.product(AXES, AXES) if a[0] != b[0]]
REAL = ["M0", "M1", "M2", "M3", "M4"]


@st.composite
def random_script(draw):
    lines = ["units in"]
    made = []
    n = draw(st.integers(1, 14))
    for k in range(n):
        ops = ["position"] + (["move", "orient", "rotate", "copy"] if made else [])
        op = draw(st.sampled_from(ops))
        names = REAL + made
        if op == "position":
            target = draw(st.sampled_from(made + [f"v{len(made)}"])) if made else "v0"
            a, b = draw(st.sampled_from(names)), draw(st.sampled_from(names))
            t = draw(st.sampled_from(["0", ".5", "1", "-0.25", "2"]))
            lines.append(f"position {target} {a} {b} {t}")
            if target not in made:
                made.append(target)
        elif op == "move":
            xyz = draw(st.lists(st.integers(-9, 9), min_size=3, max_size=3))
            lines.append(f"move {draw(st.sampled_from(made))} {xyz[0]} {xyz[1]} {xyz[2]}")
        elif op == "orient":
            a1, a2 = draw(st.sampled_from(PAIRS))
            m = draw(st.sampled_from(made))
            # aim and towards: real markers, so the three points are in general position
            b, c = draw(st.lists(st.sampled_from(REAL), min_size=2, max_size=2, unique=True))
            if draw(st.booleans()):
                lines.append(f"orient {m} {b} {a1} {c} {a2}")
            else:
                lines.append(f"orient {m} {a1} {b} {a2} {c}")
        elif op == "rotate":
            lines.append(f"rotate {draw(st.sampled_from(made))} {draw(st.sampled_from(AXES))} "
                         f"{draw(st.floats(-360, 360).map(lambda x: round(x, 3)))}")
        else:
            target = f"v{len(made)}"
            lines.append(f"copy {target} {draw(st.sampled_from(names))}")
            made.append(target)
    return "\n".join(lines)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_script(), st.integers(0, 2**31))
@example(text="units in\nposition v0 M0 M0 0\norient v0 x+ M0 y+ M1\nmove v0 0 0 0", seed=0)
def test_random_scripts_engines_agree_and_frames_are_rotations(text, seed):
    rng = np.random.default_rng(seed)
    F = 6
    trial = mt.Trial.from_arrays({n: rng.normal(scale=10, size=(F, 3)) for n in REAL}, units="in")
    a = mt.run(text, trial)
    b = mt.run(text, trial, engine="frame")
    _assert_same(a, b)
    for n in a.names:
        R = a.orientation(n)
        ok = np.isfinite(R).all(axis=(1, 2))
        assert ok.sum() + a.singular(n).sum() >= F  # every non-finite frame is a flagged one
        R = R[ok]
        np.testing.assert_allclose(np.swapaxes(R, 1, 2) @ R, np.broadcast_to(np.eye(3), R.shape), atol=1e-12)
        np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)


def test_chord_undefined_frames_flag_or_stop():
    F = 3
    J = np.zeros((F, 3))
    T = np.tile([0.0, 10, 0], (F, 1))
    T[1] = [0, 1, 0]  # closer than delta
    S = np.tile([5.0, 5, 0], (F, 1))
    t = mt.Trial.from_arrays({"J": J, "T": T, "S": S}, units="mm")
    text = "units mm\nchord C J T S 3\n"
    for engine in ("vector", "frame"):
        r = mt.run(text, t, engine=engine)
        assert r.singular("C").tolist() == [False, True, False]
        assert np.isnan(r.position("C")[1]).all() and r.reports[0].frames.tolist() == [1]
        with pytest.raises(mt.SingularError) as info:
            mt.run(text, t, engine=engine, singular="error")
        assert info.value.frame == 2 and info.value.line == 2


@pytest.mark.parametrize("policy", ["flag", "hold", "fallback", "error"])
@pytest.mark.parametrize("engine", ["vector", "frame"])
def test_collinear_and_coincident_frames_found_exactly_under_each_policy(policy, engine):
    t = straight_leg_trial()
    for k in ("RANK", "RHIP"):
        t.markers[k] = t.markers[k].copy()
    t.markers["RANK"][4] = t.markers["RKNE"][4]  # aim point on top of the origin
    t.markers["RHIP"][15] = t.markers["RKNE"][15]  # third point on top of the origin
    opt = "fallback=RTHI" if policy == "fallback" else f"policy={policy}"
    if policy == "error":
        with pytest.raises(mt.SingularError) as info:
            mt.run(KNEE.format(opt=opt), t, engine=engine)
        assert info.value.frame == 5
        return
    r = mt.run(KNEE.format(opt=opt), t, engine=engine)
    assert np.flatnonzero(r.singular("rknee")).tolist() == [4, 10, 15]
    assert r.reports[0].frames.tolist() == [4, 10, 15]
    finite = np.isfinite(r.orientation("rknee")).all(axis=(1, 2))
    if policy == "flag":
        assert np.flatnonzero(~finite).tolist() == [4, 10, 15]
    elif policy == "hold":
        assert finite.all()  # 4: whole last good frame; 10, 15: last good second axis
    else:
        assert np.flatnonzero(~finite).tolist() == [4]  # no aim direction: a third point cannot help


def test_rerun_hands_on_the_angles_of_unchanged_joints():
    s = mt.parse_script(LEG)
    t = hand_trial()
    r1 = mt.run(s, t)
    a_hip, a_knee, a_ankle = (r1.angles(j) for j in ("rhips", "rknee", "rankle"))
    r2 = mt.run(s, t, params={"shin": 12}, previous=r1)
    assert r2.angles("rhips") is a_hip and r2.angles("rknee") is a_knee  # same frames, same arrays
    np.testing.assert_allclose(r2.angles("rankle"), mt.run(s, t, params={"shin": 12}).angles("rankle"))
    r3 = mt.run(s, t, params={"thigh": 10}, previous=r1)
    assert r3.angles("rknee") is not a_knee and r3.angles("rhips") is a_hip


def test_recomputed_lists_only_the_commands_downstream_of_a_change():
    s = mt.parse_script(LEG)
    t = hand_trial()
    r1 = mt.run(s, t)
    assert r1.recomputed == list(range(len(s.commands)))
    r2 = mt.run(s, t, params={"shin": 12}, previous=r1)
    assert [s.commands[i].text for i in r2.recomputed] == ["move rankle 0 -shin 0."]


def test_results_are_read_only_and_never_change_the_trial():
    t = hand_trial()
    before = {k: v.copy() for k, v in t.markers.items()}
    for engine in ("vector", "frame"):
        r = mt.run(LEG, t, engine=engine)
        for n in r.names + ["RKNE"]:
            for a in (r.position(n), r.orientation(n), r.singular(n)):
                with pytest.raises(ValueError):
                    a[...] = 0
    for k, v in before.items():
        np.testing.assert_array_equal(t.markers[k], v)
    assert t.markers["RKNE"].flags.writeable  # the trial's own arrays stay the caller's


@pytest.mark.parametrize("engine", ["vector", "frame"])
def test_an_undefined_frame_stays_undefined_through_a_zero_move_and_a_full_position(engine):
    # the aim point on top of the origin leaves v0's frame undefined: moving it by nothing, or taking
    # position ... 1 from it, must not bring a number back (found by the random-script property test)
    rng = np.random.default_rng(0)
    t = mt.Trial.from_arrays({n: rng.normal(size=(4, 3)) for n in REAL}, units="in")
    text = ("units in\nposition v0 M0 M0 0\norient v0 x+ M0 y+ M1\nmove v0 0 0 0\n"
            "position v1 v0 M2 1\nposition v2 M2 v0 1\n")
    r = mt.run(text, t, engine=engine)
    assert np.isnan(r.position("v0")).all() and r.singular("v0").all()
    np.testing.assert_array_equal(r.position("v1"), t["M2"])  # all of the way to M2: M2 itself
    assert np.isnan(r.position("v2")).all()


def test_the_frame_runner_writes_the_six_blocks_itself():
    """frame_runner mirrors frames.py block by block and takes nothing but the Marker type from it."""
    import ast
    import inspect

    from mocaptutor import frame_runner, frames, runner
    from mocaptutor.script.commands import MARKER_COMMANDS

    blocks = ["position", "move", "orient", "rotate", "copy", "chord"]
    assert all(callable(getattr(frame_runner, b)) and callable(getattr(frames, b)) for b in blocks)
    assert set(runner.BLOCKS) == set(MARKER_COMMANDS.values())
    tree = ast.parse(inspect.getsource(frame_runner))
    from_frames = [a.name for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module == "frames"
                   for a in n.names]
    assert from_frames == ["Marker"]


def test_if_and_unless_choose_frame_by_frame_in_both_engines():
    """A marker missing in some frames: the other construction runs in exactly those frames."""
    A = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]])
    B = A + [0, 1, 0]
    S = A + [0, 0, 5]
    S[[1, 3]] = np.nan  # the sacrum-like marker is missing in frames 1 and 3
    t = mt.Trial.from_arrays({"A": A, "B": B, "S": S}, units="mm")
    script = mt.parse_script("units mm\nposition S A B 0.5 unless=S\nposition M S S 0 if=S\n"
                             "position M A A 0 unless=S\nmove M 0 0 1\n")
    for engine in ("vector", "frame"):
        r = mt.run(script, t, engine=engine)
        np.testing.assert_allclose(r.position("S"), [S[0], (A[1] + B[1]) / 2, S[2], (A[3] + B[3]) / 2])
        np.testing.assert_allclose(r.position("M"), [S[0] + [0, 0, 1], A[1] + [0, 0, 1], S[2] + [0, 0, 1],
                                                     A[3] + [0, 0, 1]])
    # a trial without the marker at all: unless= runs everywhere, if= never
    t2 = mt.Trial.from_arrays({"A": A, "B": B}, units="mm")
    for engine in ("vector", "frame"):
        r = mt.run(script, t2, engine=engine)
        np.testing.assert_allclose(r.position("M"), A + [0, 0, 1])


def test_trial_and_static_may_be_paths(tmp_path):
    """run(static=path) as ik.solve(calibration=path): a file's path is read; a name is not a file."""
    from pathlib import Path

    pig = mt.load_script("pig_lowerbody")
    walk, static = mt.data.path("PiG_Motion3_FF"), mt.data.path("PiG_Calibration3_FF")
    by_path = mt.run(pig, str(walk), static=Path(static), trace=False)
    by_trial = mt.run(pig, mt.read_c3d(walk), static=mt.read_c3d(static), trace=False)
    assert by_path.setup.values == by_trial.setup.values
    np.testing.assert_array_equal(by_path.angles("LKneeAngles"), by_trial.angles("LKneeAngles"))
    with pytest.raises(mt.DataError, match="no such file"):
        mt.run(pig, walk, static="PiG_Calibration3_FF")  # a shipped trial's name is not a path
