"""Random performers: within human ranges, one per seed, and still recovered by the scripts."""
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import mocaptutor as mt
from mocaptutor.synth import Body, perform
from mocaptutor.synth.anthropometry import (FRACTIONS, SCATTER, STATURE_RANGE_CM, offset_ranges,
                                             random_dimensions, random_performer, ranges)
from mocaptutor.synth.body import DEFAULT_DIMENSIONS
from mocaptutor.synth.scripts import cluster_script

SCRIPTS = Path(__file__).resolve().parents[1] / "data" / "scripts"
SEEDS = st.integers(0, 2**32 - 1)


def test_ranges_by_hand():
    # thigh: Winter's 0.245 of stature; 152 cm = 59.84 in, 187 cm = 73.62 in; +/- 5 %
    lo, hi = ranges()["thigh"]
    assert lo == round(0.245 * 152 / 2.54 * 0.95, 2) == 13.93
    assert hi == round(0.245 * 187 / 2.54 * 1.05, 2) == 18.94
    assert set(FRACTIONS) == set(DEFAULT_DIMENSIONS) and STATURE_RANGE_CM == (152.0, 187.0)
    assert SCATTER == 0.05
    # marker offsets: the book's 2 in at its 150 cm performer, scaled, +/- 10 %
    lo, hi = offset_ranges()["knee_offset"]
    assert lo == round(2.0 * 152 / 150.0204 * 0.9, 2) and hi == round(2.0 * 187 / 150.0204 * 1.1, 2)
    assert offset_ranges()["root_tilt"] == (35.0, 55.0)
    # the segments of the leg add up to hip height minus ankle height in Winter's table
    assert FRACTIONS["thigh"] + FRACTIONS["shin"] == pytest.approx(0.530 - 0.039)
    # root to the top of the head is the rest of the stature above the hips
    assert FRACTIONS["lumbar"] + FRACTIONS["torso"] + FRACTIONS["head"] == pytest.approx(1 - 0.530)


@settings(max_examples=60, deadline=None)
@given(SEEDS)
def test_every_random_body_lies_within_the_ranges(seed):
    p = perform("frankenstein", seconds=0.05, rate=40, seed=seed, proportions="random")
    dims = p.settings["dimensions"]
    assert set(dims) == set(DEFAULT_DIMENSIONS)
    for k, (lo, hi) in ranges().items():
        assert lo <= dims[k] <= hi, k
        assert dims[k] == round(dims[k], 2)
        assert p.truth.params[k] == dims[k]
    offsets = p.settings["offsets"]
    assert set(offsets) == {"hip_marker", "knee_offset", "ankle_offset", "root_tilt"}
    assert offsets["hip_marker"] == offsets["knee_offset"] == offsets["ankle_offset"]  # planar leg
    for k, (lo, hi) in offset_ranges().items():
        assert lo <= offsets[k] <= hi, k
        assert p.truth.params[k] == offsets[k]
    # the implied stature lies in the survey's range (each dimension within its scatter)
    for k, f in FRACTIONS.items():
        H_cm = dims[k] / f * 2.54
        slack = 0.005 / f * 2.54  # the rounding to 0.01 in
        assert STATURE_RANGE_CM[0] * (1 - SCATTER) - slack <= H_cm <= STATURE_RANGE_CM[1] * (1 + SCATTER) + slack


@settings(max_examples=20, deadline=None)
@given(SEEDS)
def test_reproducible_per_seed_and_different_from_the_book(seed):
    a = perform("walk", seconds=0.1, rate=50, seed=seed, proportions="random")
    b = perform("walk", seconds=0.1, rate=50, seed=seed, proportions="random")
    assert a.settings == b.settings and a.settings["proportions"] == "random"
    for k in a.trial.markers:
        np.testing.assert_array_equal(a.trial[k], b.trial[k])
    # not the book's body: at most a couple of its twelve numbers coincide (to 0.01 in)
    same = [k for k in DEFAULT_DIMENSIONS if a.truth.params[k] == DEFAULT_DIMENSIONS[k]]
    assert len(same) <= 2, same
    assert (a.truth.params["thigh"], a.truth.params["shin"]) != (15.0, 14.0)
    other = random_dimensions(seed + 1)
    assert other != a.settings["dimensions"]
    assert random_performer(seed + 1)[0] == other
    for k in ("knee_offset", "ankle_offset", "root_tilt"):   # the book's 2, 2 and 45
        same += [k] if a.truth.params[k] == {"root_tilt": 45.0}.get(k, 2.0) else []
    assert len(same) <= 3, same


def test_the_motion_and_noise_of_a_seed_do_not_change_with_proportions():
    book = perform("walk", seconds=0.2, rate=50, seed=4, noise_mm=1.0)
    rand = perform("walk", seconds=0.2, rate=50, seed=4, noise_mm=1.0, proportions="random")
    for j in ("rhips", "rknee"):
        np.testing.assert_allclose(rand.truth.angles(j), book.truth.angles(j), atol=1e-9)


def test_bad_proportions():
    with pytest.raises(ValueError, match="proportions"):
        perform("walk", seconds=0.1, proportions="giant")
    with pytest.raises(ValueError, match="not both"):
        perform("walk", seconds=0.1, proportions="random", body=Body.default())


@settings(max_examples=6, deadline=None)
@given(SEEDS)
def test_cluster_exact_recovers_a_random_performer(seed):
    p = perform("random", seconds=0.5, rate=40, markers="cluster", seed=seed, proportions="random")
    body = Body.default(**p.settings["dimensions"])
    r = mt.run(mt.parse_script(cluster_script(body)), p.trial)
    for j in p.truth.joints:
        np.testing.assert_allclose(r.angles(j.name), p.truth.angles(j.name), rtol=0, atol=1e-6)
        np.testing.assert_allclose(r.position(j.name), p.truth.position(j.name), rtol=0, atol=1e-9)


@settings(max_examples=4, deadline=None)
@given(SEEDS)
def test_chapter_scripts_recover_a_random_performer_with_its_params(seed):
    p = perform("walk", seconds=1.0, rate=60, seed=seed, proportions="random")
    chapter = mt.load_script(SCRIPTS / "chapter_leg.mcs")
    params = {k: v for k, v in p.truth.params.items() if k in chapter.param_defs}
    r = mt.run(chapter, p.trial, params=params)
    for j in ("lhips", "lknee", "lankle"):   # the left leg names its parameters
        assert np.abs(r.position(j) - p.truth.position(j)).max() < 0.05, j
    full = mt.load_script(SCRIPTS / "full_body.mcs")
    params = {k: v for k, v in p.truth.params.items() if k in full.param_defs}
    r = mt.run(full, p.trial, params=params)
    for name, L in r.bone_lengths().items():
        j = Body.default(**p.settings["dimensions"]).joint(name)
        assert np.allclose(L, np.linalg.norm(j.offset), atol=1e-9), name
    for j in ("root", "spine", "neck", "relbow", "lwrist"):
        np.testing.assert_allclose(r.angles(j), p.truth.angles(j), atol=1e-6)
