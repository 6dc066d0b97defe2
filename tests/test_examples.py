"""Every shipped script gives the same numbers with both engines (frame at a time is the reference)."""
from pathlib import Path

import numpy as np
import pytest

import mocaptutor as mt

REPO = Path(__file__).resolve().parents[1]
SCRIPTS = sorted((REPO / "data" / "scripts").glob("*.mcs"))
REAL = REPO / "data" / "real"


def trial_for(script_path):
    name = script_path.stem
    if "pig" in name:
        return mt.read_c3d(REAL / "btk_pig_lowerbody" / "PiG_Motion3_FF.c3d").frames(0, 40)
    if "cmu" in name:
        return mt.read_c3d(REAL / "cmu_39" / "39_01.c3d").frames(0, 40)
    markers = "cluster" if "cluster" in name else "full"
    return mt.synth.perform("walk", seconds=0.3, rate=120, seed=2, markers=markers).trial


def test_every_script_is_covered():
    assert {p.stem for p in SCRIPTS} >= {"chapter_leg", "full_body", "cluster_exact", "pig_lowerbody",
                                          "chapter_on_pig_markers", "chapter_on_cmu"}


@pytest.mark.parametrize("path", SCRIPTS, ids=lambda p: p.stem)
def test_engines_agree_on_every_example_script(path):
    script = mt.load_script(path)
    trial = trial_for(path)
    a = mt.run(script, trial)
    b = mt.run(script, trial, engine="frame")
    assert a.names == b.names and len(a.names) > 3
    scale = max(np.nanmax(np.abs(a.position(n))) for n in a.names)
    for n in a.names:
        np.testing.assert_allclose(a.position(n), b.position(n), rtol=0, atol=1e-12 * scale, err_msg=n)
        np.testing.assert_allclose(a.orientation(n), b.orientation(n), rtol=0, atol=1e-12, err_msg=n)
        np.testing.assert_array_equal(a.singular(n), b.singular(n), err_msg=n)
    for name in a.angle_names:
        np.testing.assert_allclose(a.angles(name), b.angles(name), rtol=0, atol=1e-9, err_msg=name)
