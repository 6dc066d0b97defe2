"""The script lab driven from Python: typing builds the scene, typos keep the last good one."""
import numpy as np
import pytest

pytest.importorskip("pythreejs")
pytest.importorskip("anywidget")

import mocaptutor as mt  # noqa: E402
from mocaptutor.paths import script_path  # noqa: E402
from mocaptutor.widgets import ScriptLab  # noqa: E402

#: Pass 1 of the chapter's right leg, as printed (13.5.2), one line each (chapter_leg.mcs keeps
#: the book's lines verbatim).
CHAPTER = [c.text for c in mt.load_script(script_path("chapter_leg")).pass_commands("1")
           if c.target in ("root", "rhips", "rknee", "rankle")]


@pytest.fixture(scope="module")
def perf():
    return mt.synth.perform("walk", seconds=1.0, rate=60, seed=5)


@pytest.fixture
def lab(perf):
    return ScriptLab(perf.trial, truth=perf.truth, plots=False)


def _tripod(lab, name):
    """The six vertices of ``name``'s tripod in the scene (origin, x end, origin, y end, ...)."""
    k = lab.scene.shown.index(name)
    return lab.scene.buffers()["tripods"][6 * k: 6 * k + 6]


def _drawn(lab, name):
    v = _tripod(lab, name)
    return bool(np.isfinite(v).all() and np.linalg.norm(v[1] - v[0]) > 0.1)


def _type(lab, lines):
    text = ""
    for line in lines:
        text += line + "\n"
        lab.text = text
    return text


def test_the_chapter_lines():
    assert len(CHAPTER) == 11 and CHAPTER[2] == "rotate root x+ 45." and CHAPTER[-1] == "move rankle -2 0 0."


def test_an_empty_lab_has_no_result_and_no_error(lab):
    assert lab.text == "" and lab.result.names == [] and lab.error is None and lab.warnings == []
    assert lab.scene.shown == []
    assert not np.any(np.linalg.norm(np.diff(lab.scene.buffers()["tripods"][:6], axis=0), axis=1) > 0)


def test_typing_the_chapter_builds_root_hips_knee_ankle(lab):
    made = []
    text = ""
    for line in CHAPTER:
        text += line + "\n"
        lab.text = text
        assert lab.error is None, line
        target = line.split()[1]
        if target not in made:
            made.append(target)
        assert lab.scene.shown == made          # a new marker appears as soon as it is made
        assert all(_drawn(lab, m) for m in made)
    assert made == ["root", "rhips", "rknee", "rankle"]
    assert lab.result.names == made
    # the Python API and the editor agree
    assert lab.editor.text == text and lab.text == text
    # the chapter's punctuation is linted, not refused
    assert {w.line for w in lab.warnings} >= {2, 3, 11}
    assert set(lab.editor.warning_lines) >= {2, 3, 11}
    # the stepper steps through what was typed
    assert lab.explorer.stepper.slider.max == len(CHAPTER)
    lab.explorer.step_to(3)
    assert lab.scene.shown == ["root"]
    assert lab.editor.step_line == 3              # the command's line is marked in the editor
    lab.explorer.step_to(len(CHAPTER))
    assert lab.editor.step_line == 0
    lab.explorer.step_to(5)
    lab.text = text                               # an edit shows the whole script again
    assert lab.explorer.stepper.value == len(CHAPTER) and lab.scene.shown == made


def test_a_typo_shows_line_and_column_and_keeps_the_last_good_scene(lab):
    text = _type(lab, CHAPTER[:5])
    good, shown = lab.result, list(lab.scene.shown)
    before = lab.scene.buffers()["tripods"].copy()
    lab.text = text + "position rknee RKNE RANKL 0\n"
    e = lab.error
    assert isinstance(e, mt.ScriptError)
    assert (e.line, e.column) == (6, 21)
    assert "RANKL" in e.message and "did you mean RANK" in e.message
    assert lab.result is good and lab.scene.shown == shown
    np.testing.assert_array_equal(lab.scene.buffers()["tripods"], before)
    assert lab.editor.error_line == 6
    assert 'class="mt-error"' in lab.status.value and "line 6, column 21" in lab.status.value
    # a syntax error is shown the same way
    lab.text = text + "orient rknee RANK q- RHIP Z+\n"
    assert (lab.error.line, lab.error.column) == (6, 19) and lab.editor.error_line == 6
    assert lab.result is good
    np.testing.assert_array_equal(lab.scene.buffers()["tripods"], before)


def test_the_fix_runs_again_and_recomputes_only_from_the_edited_line(lab):
    text = _type(lab, CHAPTER)
    n = len(CHAPTER)
    lab.text = text.replace("move rknee -2 0 0", "move rknee -2 0 O")   # a letter O for a zero
    assert lab.error.line == 8 and lab.editor.error_line == 8
    lab.text = text.replace("move rknee -2 0 0", "move rknee -2.5 0 0")  # the fix (another number)
    assert lab.error is None and lab.editor.error_line == 0
    rec = lab.result.recomputed
    assert rec and min(rec) == 7                                   # command 8 (0-based 7) on
    assert all(lab.result.script.commands[i].line >= 8 for i in rec)
    assert lab.result.names == ["root", "rhips", "rknee", "rankle"]
    # the same numbers as a run from scratch
    fresh = mt.run(lab.result.script, lab.trial)
    for m in fresh.names:
        np.testing.assert_array_equal(lab.result.position(m), fresh.position(m))
    # an edit of the first line computes everything that depends on it
    lab.text = lab.text.replace("LHIP .5", "LHIP .6", 1)
    assert lab.result.recomputed[0] == 0 and len(lab.result.recomputed) < n
    assert 6 not in lab.result.recomputed   # position rknee RKNE RANK 0 reads no root
    # an edit of the last line computes the last command only
    lab.text = lab.text.replace("move rankle -2 0 0.", "move rankle -2.5 0 0.")
    assert lab.result.recomputed == [n - 1]


def test_a_marker_used_before_it_is_made_is_named(perf):
    lab = ScriptLab(perf.trial, "position rknee RKNE RANK 0\norient rknee RANK Y- rhips Z+\n", plots=False)
    assert lab.error.line == 2 and "rhips" in lab.error.message
    assert lab.result is None and "nothing has run yet" in lab.status.value


def test_truth_tripods_and_errors(lab, perf):
    _type(lab, CHAPTER[:3])
    e = lab.joint_errors["root"]
    assert e.position.max() < 1e-9 and e.angle.max() < 1e-6      # the chapter's root is exact here
    assert "mt-truth-errors" in lab.truth_readout.value and 'data-joint="root"' in lab.truth_readout.value
    tr = lab.scene.buffers()["truth"].reshape(-1, 6, 3)
    names = lab.scene._truth_names
    root = tr[names.index("root")]
    np.testing.assert_allclose(root[0], perf.truth.position("root")[0], atol=1e-4)
    assert np.linalg.norm(root[1] - root[0]) > 0.1
    knee = tr[names.index("rknee")]
    assert np.linalg.norm(knee[1] - knee[0]) == 0          # not made yet: not drawn
    _type(lab, CHAPTER)
    knee = lab.scene.buffers()["truth"].reshape(-1, 6, 3)[names.index("rknee")]
    assert np.linalg.norm(knee[1] - knee[0]) > 0.1
    # pass 1 puts the knee joint within a few hundredths of an inch of the true one
    assert lab.joint_errors["rknee"].position.max() < 0.05
    lab.set_frame(30)
    assert "frame 30" in lab.truth_readout.value


def test_params_only_for_the_parameters_the_script_declares(perf):
    lab = ScriptLab(perf.trial, "units in\nparam w 1\nposition root RHIP LHIP .5\nmove root w 0 0\n",
                    params={"w": 2.0, "thigh": 15.0}, plots=False)
    assert lab.error is None
    d = lab.result.position("root") - 0.5 * (perf.trial["RHIP"] + perf.trial["LHIP"])
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 2.0)


def test_setting_the_same_text_runs_again_and_singular_reports_show(perf):
    lab = ScriptLab(perf.trial, "units in\nposition root RHIP LHIP .5\n", plots=False)
    runs = lab.counters["runs"]
    lab.text = lab.text
    assert lab.counters["runs"] == runs + 1
    straight = mt.synth.perform("straight_leg", seconds=1.0, rate=60, seed=1)
    lab = ScriptLab(straight.trial, "\n".join(CHAPTER[:7]) + "\n", plots=False)
    assert lab.error is None and lab.result.reports
    assert 'class="mt-singular"' in lab.status.value and "line 7" in lab.status.value
    lab = ScriptLab(straight.trial, "\n".join(CHAPTER[:7]) + "\n", plots=False,
                    run_kwargs={"singular": "error"})
    assert isinstance(lab.error, mt.SingularError) and lab.editor.error_line == 7


def test_plots_follow_the_markers(perf):
    lab = ScriptLab(perf.trial, "\n".join(CHAPTER[:3]) + "\n")
    assert lab.explorer.joints == ["root"] and lab.explorer.plots_box.children
    lab.text = "\n".join(CHAPTER) + "\n"
    assert lab.explorer.joints == ["root", "rhips", "rknee"]
    assert lab.explorer.plots_box.children == (lab.explorer.plots.image,)


def test_plotted_truth_is_measured_as_the_script_measures(perf):
    from mocaptutor.angles import joint_angles

    lab = ScriptLab(perf.trial, "\n".join(CHAPTER) + "\n", truth=perf.truth,
                    joints=["rhips", "rknee"])
    ex = lab.explorer
    assert ex.joints == ["rhips", "rknee"]
    # no joint lines: the student's angles are against the lab, and so is the truth drawn
    np.testing.assert_allclose(ex._truth["rknee"], joint_angles(perf.truth.orientation("rknee"))[0])
    lab.text = lab.text + "joint root\njoint rhips root ZXY\njoint rknee rhips ZXY\n"
    np.testing.assert_allclose(ex._truth["rknee"], perf.truth.angles("rknee"), atol=1e-9)
    lab.text = lab.text.replace("joint rknee rhips ZXY", "joint rknee root ZXY")
    want = joint_angles(perf.truth.orientation("rknee"), "ZXY", perf.truth.orientation("root"))[0]
    np.testing.assert_allclose(ex._truth["rknee"], want, atol=1e-9)


def test_the_scene_shows_as_many_markers_as_it_holds(perf):
    lab = ScriptLab(perf.trial, "\n".join(CHAPTER[:3]) + "\n", plots=False, capacity=2)
    good = lab.result
    many = "\n".join(CHAPTER) + "\n"
    lab.text = many
    # the scene shows the first markers it has room for; the run itself is kept
    assert lab.error is None and lab.scene.shown == ["root", "rhips"]
    assert lab.result is not good and lab.result.names == ["root", "rhips", "rknee", "rankle"]


def test_a_view_that_cannot_show_a_run_keeps_the_last_one(perf, monkeypatch):
    lab = ScriptLab(perf.trial, "\n".join(CHAPTER[:3]) + "\n", plots=False)
    good = lab.result
    show = lab.explorer.show

    def broken(script, result):
        if "rhips" in result.names:
            raise RuntimeError("no room")
        return show(script, result)

    monkeypatch.setattr(lab.explorer, "show", broken)
    lab.text = "\n".join(CHAPTER[:5]) + "\n"
    assert lab.result is good and lab.scene.shown == ["root"]
    assert "cannot show this run" in lab.error.message and "no room" in lab.status.value


def test_typing_makes_no_new_widgets_once_the_plots_exist(perf):
    from mocaptutor.widgets import widget_count

    lab = ScriptLab(perf.trial, "\n".join(CHAPTER[:3]) + "\n")
    image = lab.explorer.plots.image
    n = widget_count()
    _type(lab, CHAPTER)                  # the plotted joints change twice on the way
    assert lab.explorer.joints == ["root", "rhips", "rknee"]
    assert lab.explorer.plots.image is image and lab.explorer.plots_box.children == (image,)
    assert widget_count() == n


def test_the_error_table_is_in_the_trials_units():
    perf = mt.synth.perform("walk", seconds=0.5, rate=40, seed=5, units="mm")
    text = "units in\n" + "\n".join(CHAPTER[:5]).replace("move rhips 6", "move rhips 7") + "\n"
    lab = ScriptLab(perf.trial, text, truth=perf.truth, plots=False)
    assert lab.result.units == "in" and "distance (mm)" in lab.truth_readout.value
    e = lab.joint_errors["rhips"].position        # inches, as the script runs
    rms_mm = float(np.sqrt(np.mean(e ** 2))) * 25.4
    assert rms_mm == pytest.approx(25.4, abs=0.01)    # an inch too far out
    assert f"{rms_mm:.2f}" in lab.truth_readout.value


def _visible_labels(lab):
    return {n for n, s in lab.scene.label_sprites.items() if s.visible}


def test_labels_name_the_students_markers_and_those_the_lesson_names(perf):
    lab = ScriptLab(perf.trial, "position root RHIP LHIP .5\n", labels=["RHIP", "LHIP"], plots=False)
    assert _visible_labels(lab) == {"root", "RHIP", "LHIP"}
    lab.text += "position rhips root RHIP 0\n"
    assert _visible_labels(lab) == {"root", "rhips", "RHIP", "LHIP"}
    # every other marker's name is there, under the mouse or with the toggle
    def shown(w):
        return w is lab.explorer.label_toggle or any(shown(c) for c in getattr(w, "children", ()))

    assert lab.explorer.label_toggle is not None and shown(lab.widget)
    lab.explorer.label_toggle.value = True
    assert _visible_labels(lab) == {"root", "rhips", *perf.trial.markers}
    lab.explorer.label_toggle.value = False
    assert ScriptLab(perf.trial, "", plots=False).scene.named_labels == []  # no captured marker by default
