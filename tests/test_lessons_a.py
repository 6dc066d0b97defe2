"""The exercise checkers of notebooks 00-05 accept right answers, reject wrong ones and never raise."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from mocaptutor.lessons import Feedback, nb00, nb01, nb02, nb03, nb04, nb05

# the exercises of 02-05 are asked about the student's own performer: its values, not the book's
TILT, HIP = nb02.best_tilt(), nb03.best_hip_width()
KNEE, ANKLE = nb04.best_knee_shift(), nb05.best_ankle_shift()

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"

#: checker -> (right answers, wrong answers)
CASES = {
    nb00.check_forward: (["z-", "Z-", (0, 0, -1), [0.0, 0.0, -3.0]],
                         ["z+", "x+", "y-", (0, 1, 0), "forward", 3, (0, 0, 0)]),
    nb00.check_turn: (["y-", "Y-", (0, -1, 0)], ["y+", "z+", "z-", "x+", (0, 0, 1), "up"]),
    nb01.check_third: (["position third A B (1/3)", "position third B A (2/3)",
                        "position third A B 0.3333333333333333"],
                       ["position third A B .5", "position third A B 3", "position 3rd A B (1/3)",
                        "position third A Q (1/3)", "orient third", 0.33, ["position"]]),
    nb01.check_orientation_source: (["C", " C "], ["m", "A", "B", "q", "c", 1]),
    nb02.check_tilt: ([TILT, TILT + 0.2, f"{TILT:.2f}"],
                      [45, 0, TILT - 5, TILT + 5, 90, -TILT, "tilt", float("nan")]),
    nb02.check_untilted_angle: ([-TILT, -TILT + 0.8, -TILT - 0.8], [TILT, 0, -90, -45, "x"]),
    nb03.check_hip_width: ([HIP, HIP + 0.04, f"{HIP:.2f}"], [0, 3, HIP - 1, HIP + 1, 12, -HIP, "wide"]),
    nb04.check_knee_shift: ([KNEE, round(KNEE, 2)], [-2, -KNEE, 0, KNEE + 1, KNEE - 1, "in"]),
    nb04.check_lateral_axis: (["x+", "X+", (1, 0, 0)], ["x-", "y+", "y-", "z+", "z-", "right"]),
    nb05.check_ankle_shift: ([ANKLE], [-2, -ANKLE, 0, ANKLE - 1]),
    nb05.check_left_ankle_shift: ([-ANKLE, round(-ANKLE, 2)], [2, ANKLE, 0, -ANKLE + 1]),
}
IDS = [f"{c.__module__.rsplit('.', 1)[-1]}.{c.__name__}" for c in CASES]


@pytest.mark.parametrize("checker", CASES, ids=IDS)
def test_no_answer_gives_a_hint(checker):
    fb = checker(None)
    assert isinstance(fb, Feedback)
    assert fb.ok is None and not fb
    assert repr(fb).startswith("hint: ") and fb.message


@pytest.mark.parametrize("checker", CASES, ids=IDS)
def test_right_answers_are_accepted(checker):
    for answer in CASES[checker][0]:
        fb = checker(answer)
        assert fb.ok is True, (answer, fb)
        assert bool(fb) and repr(fb).startswith("correct: ")


@pytest.mark.parametrize("checker", CASES, ids=IDS)
def test_wrong_answers_are_rejected_without_raising(checker):
    for answer in CASES[checker][1]:
        fb = checker(answer)
        assert fb.ok is False, (answer, fb)
        assert not fb and repr(fb).startswith("not yet: ") and fb.message


def test_feedback_shows_as_html():
    html = nb00.check_forward("z-")._repr_html_()
    assert html.startswith("<p") and "correct" in html


def test_tiny_trial():
    trial = nb01.tiny_trial()
    assert trial.labels == ["A", "B", "C"] and trial.units == "in"
    c = trial.markers["C"]
    assert c[0] == pytest.approx([0, 3, 0]) and c[trial.n_frames // 2] == pytest.approx([0, 0, 3])


def test_turning_tripod_turns_by_the_right_hand_rule():
    data = nb00.turning_tripod("y+")
    quarter = data.orientations["turning"][(data.n_frames - 1) // 4]
    assert quarter[:, 0] == pytest.approx([0, 0, -1], abs=1e-12)       # x -> -z
    assert data.orientations["turning"][-1] == pytest.approx(data.orientations["lab"][-1], abs=1e-12)


def test_truth_data_of_the_frankenstein_pose():
    from mocaptutor import synth

    data = nb00.truth_data(synth.perform("frankenstein", seconds=0.1, rate=30))
    assert "root" in data.names and ("rknee", "rhips") in data.bones
    assert data.orientations["rknee"] == pytest.approx(data.orientations["root"], abs=1e-9)


def test_leg_plane_is_drawn():
    import mocaptutor as mt
    from mocaptutor import widgets

    trial = nb04.calibration().trial
    fig = widgets.plot_frame(mt.run(mt.parse_script(nb04.KNEE_SCRIPT), trial), 0)
    n = len(fig.axes[0].collections)
    assert nb04.draw_leg_plane(fig, trial, 0) is fig
    assert len(fig.axes[0].collections) == n + 1


NOTEBOOK_SCRIPTS = {"02_the_root": nb02.ROOT_SCRIPT, "03_the_hip": nb03.HIP_SCRIPT,
                    "04_the_knee": nb04.KNEE_SCRIPT, "05_the_ankle": nb05.ANKLE_SCRIPT}
NAMES = ["00_coordinate_systems", "01_building_blocks", *NOTEBOOK_SCRIPTS]


def _cells(name):
    nb = json.loads((NOTEBOOKS / f"{name}.ipynb").read_text())
    return nb, ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code"]


@pytest.mark.parametrize("name", NAMES)
def test_notebook_is_shipped_clean_with_open_exercises(name):
    nb, sources = _cells(name)
    assert nb["metadata"]["kernelspec"]["name"] == "python3"
    assert all(not c.get("outputs") and c.get("execution_count") is None
               for c in nb["cells"] if c["cell_type"] == "code")
    answers = [s for s in sources if s.startswith("answer = ")]
    assert answers and all(s.startswith("answer = None") for s in answers)
    checks = [s for s in sources if ".check_" in s and ".check_lab(" not in s]
    assert len(checks) == len(answers)
    # a lab exercise checks the lab the notebook builds just above it
    labs = [k for k, s in enumerate(sources) if ".check_lab(lab" in s]
    assert all("ScriptLab(" in sources[k - 1] for k in labs)


@pytest.mark.parametrize("name", NOTEBOOK_SCRIPTS)
def test_notebook_shows_the_script_its_checkers_use(name):
    _, sources = _cells(name)
    assert any(NOTEBOOK_SCRIPTS[name] in s for s in sources)
