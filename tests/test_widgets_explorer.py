"""The explorer on a 2,000-frame trial: sliders update scene and plots in place."""
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pythreejs")

sys.path.insert(0, str(Path(__file__).parent / "browser"))
from handmade import leg_script, leg_trial  # noqa: E402

import mocaptutor as mt  # noqa: E402
from mocaptutor.widgets import Explorer, widget_count  # noqa: E402

F = 2000


class _Truth:
    def __init__(self, result):
        self.result = result

    def angles(self, joint):
        return self.result.angles(joint) + 1.0


@pytest.fixture(scope="module")
def trial():
    return leg_trial(F)


@pytest.fixture
def ex(trial):
    return Explorer(leg_script(), trial)


def test_builds_everything_from_the_script(ex):
    assert ex.n_frames == F
    assert list(ex.sliders.sliders) == ["hip_width", "knee_offset", "thigh", "shank", "tilt"]
    assert ex.sliders.sliders["tilt"].value == 45.0
    assert ex.joints == ["root", "rhips", "rknee", "rankle"]
    assert ex.stepper.slider.max == len(ex.script.commands) == 17
    assert ex.plots is not None and ex.plots.image.value
    assert "mt-angle-readout" in ex.readout.value
    bundle = ex._repr_mimebundle_()
    assert "application/vnd.jupyter.widget-view+json" in bundle


def test_param_slider_updates_scene_and_plots_without_new_widgets(ex):
    n_widgets = widget_count()
    fig = ex.plots.figure
    line = ex.plots.lines["root"][1]
    attr = ex.scene._tripod_pos
    tripods = ex.scene.buffers()["tripods"].copy()
    root_x = line.get_ydata().copy()
    readout = ex.readout.value
    draws = ex.plots.counters["draws"]

    ex.set_param("tilt", 30.0)

    assert widget_count() == n_widgets
    assert ex.plots.figure is fig and ex.plots.lines["root"][1] is line
    assert ex.scene._tripod_pos is attr
    assert not np.allclose(ex.scene.buffers()["tripods"], tripods)
    # rotate root x+ tilt: the root's X angle moves by the change of tilt
    np.testing.assert_allclose(line.get_ydata() - root_x, -15.0, atol=1e-6)
    assert ex.readout.value != readout
    assert ex.plots.counters["draws"] == draws + 1
    assert ex.counters["param_changes"] == 1
    assert ex.result.params["tilt"] == 30.0
    rec = ex.history[-1]
    assert rec["kind"] == "param"
    assert rec["total"] >= rec["run"] + rec["scene"] + rec["plots"] - 1e-9


def test_slider_drag_and_set_param_take_the_same_path(ex):
    ex.sliders.sliders["thigh"].value = 16.0      # what a mouse drag does
    assert ex.params["thigh"] == 16.0 and ex.counters["param_changes"] == 1
    ex.set_param("thigh", 16.0)                   # same value: re-run anyway
    assert ex.counters["param_changes"] == 2
    ex.set_param("thigh", 100.0)                  # outside the range: widened
    assert ex.sliders.sliders["thigh"].max >= 100.0
    with pytest.raises(KeyError):
        ex.set_param("nope", 1.0)


def test_matches_a_plain_run(ex, trial):
    ex.set_param("shank", 13.0)
    ref = mt.run(ex.script, trial, params={**ex.script.params, "shank": 13.0})
    np.testing.assert_allclose(ex.result.position("rankle"), ref.position("rankle"),
                               equal_nan=True)
    i = 600
    ex.set_frame(i)
    k = ex.scene.names.index("rankle")
    seg = ex.scene.buffers()["tripods"][6 * k:6 * k + 6]
    p = ref.position("rankle")[i]
    if np.all(np.isfinite(p)):
        np.testing.assert_allclose(seg[0], p, rtol=1e-5)


def test_frame_scrubber(ex):
    before = ex.scene.buffers()["markers"].copy()
    ex.set_frame(1234)
    assert ex.scrubber.value == 1234 and ex.frame == 1234
    assert not np.allclose(ex.scene.buffers()["markers"], before)
    assert ex.plots.counters["cursor_draws"] >= 1
    assert "angles at frame 1234" in ex.readout.value
    ex.set_frame(10**6)
    assert ex.frame == F - 1


def test_stepper_shows_state_after_k_commands(ex):
    n = widget_count()
    ex.step_to(3)                      # position root, orient root, rotate root
    assert ex.data.names == ["root"]
    assert ex.scene.highlighted == "root"
    line = ex.script.commands[2].line
    assert 'data-line="%d" style="white-space:pre;background:#ffe08a' % line \
        in ex.stepper.view.widget.value
    ex.step_to(0)
    assert ex.data.names == []
    assert np.ptp(ex.scene.buffers()["tripods"], axis=0).max() == 0  # all collapsed
    ex.step_to(99)
    assert ex.k == 17 and set(ex.data.names) == set(ex.names)
    assert widget_count() == n
    # a parameter change while stepped keeps the step
    ex.step_to(5)
    ex.set_param("hip_width", 7.0)
    assert ex.data.names == ["root", "rhips"]


def test_truth_and_singular_shading(trial):
    script = leg_script()
    truth = _Truth(mt.run(script, trial))
    ex = Explorer(script, trial, truth=truth, joints=["rknee"])
    np.testing.assert_allclose(ex.plots.truth_lines["rknee"][1].get_ydata(),
                               truth.angles("rknee")[:, 1], equal_nan=True)
    assert len(ex.plots._spans["rknee"]) > 0   # the straight-leg frames


def test_a_failing_run_keeps_the_last_good_state(ex, monkeypatch):
    tripods = ex.scene.buffers()["tripods"].copy()

    def boom(*a, **k):
        raise RuntimeError("bad number")

    monkeypatch.setattr(ex._mt, "run", boom)
    with pytest.raises(Exception):
        ex.set_param("thigh", 12.0)
    assert "mt-error" in ex.status.value
    np.testing.assert_array_equal(ex.scene.buffers()["tripods"], tripods)
    monkeypatch.undo()
    ex.set_param("thigh", 12.0)
    assert ex.status.value == ""


def test_python_side_latency_of_a_slider_move(ex):
    """Budget for a 2,000-frame trial on a slow machine: well under a second."""
    for v in (40.0, 41.0, 42.0):
        ex.set_param("tilt", v)
    rec = ex.history[-1]
    assert rec["total"] < 1.0, rec


def test_sliders_option_shows_only_the_named_parameters(trial):
    ex = Explorer(leg_script(), trial, sliders=["tilt", "thigh"], plots=False)
    assert list(ex.sliders.sliders) == ["tilt", "thigh"]
    ex.set_param("tilt", 30.0)
    assert ex.result.params["tilt"] == 30.0
    with pytest.raises(KeyError):
        ex.set_param("shank", 13.0)          # no slider: not offered
    with pytest.raises(KeyError):
        Explorer(leg_script(), trial, sliders=["nope"])


def test_unchanged_joints_keep_their_angles_and_the_readout_matches(ex):
    before = {j: ex._joint_angles(j) for j in ex.joints}
    ex.set_param("tilt", 30.0)           # turns the root: every joint's frame moves
    ex.set_param("shank", 13.0)          # only the ankle's frame moves
    after = {j: ex._joint_angles(j) for j in ex.joints}
    for j in ex.joints:
        np.testing.assert_allclose(after[j], ex.result.angles(j), equal_nan=True)
    assert after["root"] is ex._joint_angles("root")
    ex.set_frame(321)
    a = ex.result.angles("rknee")[321]
    for c in range(3):
        if np.isfinite(a[c]):
            # two decimals, and a value that rounds to zero reads 0.00, never -0.00
            shown = f"{round(float(a[c]), 2) + 0.0:.2f}"
            assert f'data-axis="{c}">{shown}<' in ex.readout.value
    assert "readout" in ex.history[-1]


def test_the_ring_shows_only_while_stepping(ex):
    ex.set_param("tilt", 30.0)
    assert ex.scene.highlighted is None and not ex.scene.highlight_mesh.visible
    ex.step_to(3)
    assert ex.scene.highlighted == "root" and ex.scene.highlight_mesh.visible
    ex.step_to(len(ex.commands))
    assert ex.scene.highlighted is None and not ex.scene.highlight_mesh.visible


def test_camera_frames_the_performer_and_follows(ex):
    sc = ex.scene
    c0 = np.array(sc.controls.target)
    d = np.linalg.norm(np.array(sc.camera.position) - c0)
    assert 1.5 * sc.size < d < 4 * sc.size                 # the body fills the view
    ex.set_frame(F - 1)
    moved = np.array(sc.controls.target) - c0
    walked = sc._centres[F - 1] - sc._centres[0]
    np.testing.assert_allclose(moved[[0, 2]], walked[[0, 2]], atol=0.02 * sc.size)
    np.testing.assert_allclose(np.array(sc.camera.position) - np.array(sc.controls.target),
                               np.array(sc.camera.position) - np.array(sc.controls.target))
    assert np.linalg.norm(np.array(sc.camera.position) - np.array(sc.controls.target)) \
        == pytest.approx(d)


def test_no_readout_shows_minus_zero(ex):
    ex.set_frame(321)
    assert "-0.00<" not in ex.readout.value
    from mocaptutor.widgets.plots import degrees

    assert degrees(-0.004) == "0.00" and degrees(-0.006) == "-0.01" and degrees(float("nan")) == "—"


def test_the_distance_to_the_true_joint_follows_the_slider():
    from mocaptutor import synth
    from mocaptutor.lessons import nb04

    w = synth.perform("walk", seconds=0.5, rate=30.0, seed=1)
    ex = Explorer(nb04.KNEE_SCRIPT, w.trial, truth=w.truth, focus="rknee", plots=False)
    assert ex.distances == ["rknee"] and ex.scene.focus == "rknee"
    assert ex.scene.named_labels == ["rknee", "rhips"] and ex.label_toggle is not None
    assert ex.distance("rknee") < 0.01                       # the book's -2 on the book's performer
    assert 'class="mt-distance" data-joint="rknee">0.00' in ex.distance_readout.value
    ex.set_param("knee_shift", -3.0)
    assert ex.distance("rknee") == pytest.approx(1.0, abs=0.01)
    assert 'data-joint="rknee">1.00' in ex.distance_readout.value
    ex.label_toggle.value = True
    assert all(s.visible for n, s in ex.scene.label_sprites.items()
               if n in w.trial.markers)
