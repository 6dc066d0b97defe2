"""Acceptance: the shipped scripts against the synthetic performer's truth."""
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import mocaptutor as mt
from mocaptutor.synth import Body, perform
from mocaptutor.synth.report import FLEXION_JOINTS, angle_errors, policy_scripts, straight_leg_policies
from mocaptutor.synth.scripts import cluster_script

SCRIPTS = Path(__file__).resolve().parents[1] / "data" / "scripts"
CLUSTER = mt.load_script(SCRIPTS / "cluster_exact.mcs")
FULL = mt.load_script(SCRIPTS / "full_body.mcs")
CHAPTER = mt.load_script(SCRIPTS / "chapter_leg.mcs")


def test_cluster_script_file_is_generated_from_the_body():
    with open(SCRIPTS / "cluster_exact.mcs") as fh:
        assert fh.read() == cluster_script()


@pytest.mark.parametrize("motion", ["walk", "random"])
@pytest.mark.parametrize("engine", ["vector", "frame"])
def test_cluster_exact_recovers_the_truth(motion, engine):
    p = perform(motion, seconds=1.5 if engine == "vector" else 0.3, rate=120, markers="cluster", seed=7)
    r = mt.run(CLUSTER, p.trial, engine=engine)
    assert not r.reports
    for j in p.truth.joints:
        np.testing.assert_allclose(r.angles(j.name), p.truth.angles(j.name), rtol=0, atol=1e-6)
        np.testing.assert_allclose(r.position(j.name), p.truth.position(j.name), rtol=0, atol=1e-9)


@settings(max_examples=8, deadline=None)
@given(st.integers(0, 2**31), st.floats(10, 20), st.floats(10, 20), st.floats(4, 8))
def test_cluster_exact_for_any_performer(seed, thigh, shin, hip_width):
    body = Body.default(thigh=thigh, shin=shin, hip_width=hip_width)
    p = perform("random", seconds=0.5, rate=40, markers="cluster", seed=seed, body=body)
    r = mt.run(mt.parse_script(cluster_script(body)), p.trial)
    for j in p.truth.joints:
        np.testing.assert_allclose(r.angles(j.name), p.truth.angles(j.name), rtol=0, atol=1e-6)
        np.testing.assert_allclose(r.position(j.name), p.truth.position(j.name), rtol=0, atol=1e-9)


def test_full_body_noise_free_walk():
    p = perform("walk", seconds=2.2, rate=120, seed=1)
    r = mt.run(FULL, p.trial)
    assert not r.reports
    for name, L in r.bone_lengths().items():
        assert np.ptp(L) < 1e-9, name
        j = Body.default().joint(name)
        assert np.allclose(L, np.linalg.norm(j.offset), atol=1e-9)
    err = angle_errors(r, p.truth)
    for name in FLEXION_JOINTS:
        assert err[name][0][1] < 3.0, name
        assert err[name][1] == p.trial.n_frames
    # the remaining error is the planar-leg estimate only: tiny for this performer
    assert max(v[0].max() for v in err.values()) < 0.1
    for j in ("root", "spine", "neck", "relbow", "lwrist"):
        np.testing.assert_allclose(r.angles(j), p.truth.angles(j), atol=1e-6)


def test_full_body_walk_with_1mm_noise():
    p = perform("walk", seconds=2.2, rate=120, seed=1, noise_mm=1.0)
    err = angle_errors(mt.run(FULL, p.trial), p.truth)
    for name in FLEXION_JOINTS:
        assert err[name][0][1] < 3.0, name
    for name in ("rknee", "lknee"):
        # the planar leg forces a hinge knee: no ab/adduction or rotation at all
        assert err[name][0][0] < 1e-6 and err[name][0][2] < 1e-6


def test_full_body_frankenstein_all_zero_thanks_to_fallback():
    p = perform("frankenstein", seconds=0.2, rate=50)
    r = mt.run(FULL, p.trial)
    assert r.reports  # the straight legs are singular ...
    for j in p.truth.joints:  # ... and the fallback markers rescue every frame
        np.testing.assert_allclose(r.angles(j.name), 0, atol=1e-9)
        np.testing.assert_allclose(r.position(j.name), p.truth.position(j.name), atol=1e-9)


def test_chapter_leg_flips_the_pass2_knee():
    p = perform("walk", seconds=1.0, rate=60, seed=1)
    r = mt.run(CHAPTER, p.trial)
    for j in ("rhips", "rknee", "rankle", "lhips", "lknee", "lankle"):
        assert np.abs(r.position(j) - p.truth.position(j)).max() < 0.05
    np.testing.assert_allclose(r.angles("rhips")[:, 1], p.truth.angles("rhips")[:, 1], atol=0.2)
    k = r.angles("rknee")
    np.testing.assert_allclose(np.abs(k[:, 2]), 180, atol=0.1)  # turned about y
    np.testing.assert_allclose(k[:, 1], p.truth.angles("rknee")[:, 1], atol=0.2)
    # pass 1's knee frame has x pointing right, pass 2's points left
    x1 = r.orientation("rknee", after="1")[:, :, 0]
    x2 = r.orientation("rknee")[:, :, 0]
    assert np.all(np.einsum("fi,fi->f", x1, x2) < -0.99)


@pytest.fixture(scope="module")
def policies():
    return straight_leg_policies(seed=0, rate=120)


def test_straight_leg_singular_exactly_around_full_extension(policies):
    flex = policies["knee_flexion"]
    rep = policies["flag"]["reported"]
    straight = np.flatnonzero(flex == 0)
    assert set(straight) <= set(rep)            # every straight frame is reported
    assert flex[rep].max() < 0.6                # and only frames within 0.6 degrees of straight
    assert np.all(np.diff(rep) == 1)


def test_flag_policy_gives_nan_and_flags(policies):
    r = policies["flag"]["result"]
    rep = policies["flag"]["reported"]
    k = r.angles("rknee")
    assert np.isnan(k[rep]).all() and r.singular("rknee")[rep].all()
    assert np.isnan(r.position("rtoe")[rep]).all()       # everything downstream too
    ok = ~r.angle_singular("rknee")
    p = policies["performance"]
    np.testing.assert_allclose(k[ok], p.truth.angles("rknee")[ok], atol=0.05)
    assert np.isfinite(r.angles("lknee")).all()          # the other leg is untouched


def test_hold_policy_keeps_the_knee_error_bounded(policies):
    h = policies["hold"]
    assert h["nan"] == 0
    assert h["max_error"][1] < 2.0     # knee flexion within 2 degrees
    assert h["max_error"].max() < 15.0  # rotation: stale by the pelvis turn (+-5 deg) at most ~2x


def test_fallback_policy_recovers_the_truth(policies):
    f = policies["fallback"]
    assert f["nan"] == 0 and f["max_error"].max() < 1e-6 and f["max_hip_error"].max() < 1e-6
    assert len(f["reported"]) == len(policies["flag"]["reported"])  # still reported


def test_policy_variants():
    v = policy_scripts("singular flag tol=0.01\norient a B y- C z+ fallback=D\n")
    assert "fallback" not in v["flag"] and "policy=hold" in v["hold"] and "tol=0.03" in v["hold"]
    assert re.search("fallback=D", v["fallback"])


CHAPTER_COMMANDS = """\
position root RHIP LHIP .5
orient root RHIP x+ LBAK z+,
rotate root x+ 45.
position rhips root RHIP 0
move rhips 6 0 0
position rknee RKNE RANK 0
orient rknee RANK Y- RHIP Z+
move rknee -2 0 0
position rankle RANK RKNE 0
orient rankle RKNE Y+ RHIP Z+
move rankle -2 0 0.
orient rhips rknee Y- rankle Z+
position rknee rhips rknee 0
move rknee 0 -15 0,
orient rknee rankle Y- rhips Z-
position rankle rknee rankle 0
move rankle 0 -14 0.""".splitlines()


def test_chapter_leg_keeps_the_chapters_commands_verbatim_and_in_order():
    with open(SCRIPTS / "chapter_leg.mcs") as fh:
        lines = [ln for ln in fh.read().splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    assert [ln for ln in lines if ln in CHAPTER_COMMANDS] == CHAPTER_COMMANDS
    assert list(CHAPTER.passes) == ["1", "2"]
    assert CHAPTER.units == "in"
    warnings = mt.lint(CHAPTER)
    assert all(w.severity == "warning" for w in warnings)


def test_full_body_lints_clean():
    assert [w for w in mt.lint(FULL)] == []
    assert {j.name for j in FULL.joints} == set(Body.default().names)
