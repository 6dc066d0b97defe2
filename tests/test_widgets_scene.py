"""The pythreejs scene: tripod and bone buffers, in-place updates."""
import numpy as np
import pytest

pytest.importorskip("pythreejs")

from mocaptutor.widgets import MotionData, Scene, widget_count
from mocaptutor.widgets.scene import AXIS_COLOURS, bone_segments, tripod_segments


def _data(F=5):
    t = np.linspace(0, 1, F)
    real = {"A": np.c_[t, np.full(F, 30.0), np.zeros(F)], "B": np.c_[t, np.full(F, 5.0), t]}
    pos = {"root": np.c_[t, np.full(F, 30.0), np.zeros(F)],
           "knee": np.c_[t, np.full(F, 15.0), np.zeros(F)]}
    return MotionData(real=real, positions=pos, bones=[("knee", "root")])


def test_tripod_segments_follow_columns_of_R():
    p = np.array([[[1.0, 2.0, 3.0]]])                     # (F=1, M=1, 3)
    c, s = np.cos(0.3), np.sin(0.3)
    R = np.array([[[[c, -s, 0], [s, c, 0], [0, 0, 1]]]])  # columns = axes
    seg = tripod_segments(p, R, 2.0)
    assert seg.shape == (1, 6, 3) and seg.dtype == np.float32
    for k in range(3):
        np.testing.assert_allclose(seg[0, 2 * k], p[0, 0], rtol=1e-6)
        np.testing.assert_allclose(seg[0, 2 * k + 1], p[0, 0] + 2.0 * R[0, 0][:, k], rtol=1e-6)


def test_tripod_with_nan_orientation_collapses_onto_its_origin():
    p = np.zeros((2, 1, 3))
    R = np.broadcast_to(np.eye(3), (2, 1, 3, 3)).copy()
    R[1] = np.nan
    seg = tripod_segments(p, R, 1.0)
    assert np.all(np.isfinite(seg))
    np.testing.assert_array_equal(seg[1], 0.0)
    p[1] = np.nan
    seg = tripod_segments(p, R, 1.0, park=(5, 5, 5))
    np.testing.assert_array_equal(seg[1], 5.0)


def test_bone_segments_shape_and_nan():
    a = np.zeros((3, 2, 3))
    b = np.ones((3, 2, 3))
    b[2, 1] = np.nan
    seg = bone_segments(a, b, park=(7, 7, 7))
    assert seg.shape == (3, 4, 3)
    np.testing.assert_array_equal(seg[0, 1], 1.0)
    np.testing.assert_array_equal(seg[2, 2:], 7.0)


def test_scene_buffers_and_colours():
    sc = Scene(_data(), labels="all")
    buf = sc.buffers()
    assert buf["tripods"].shape == (12, 3)
    assert buf["bones"].shape == (2, 3)
    assert buf["markers"].shape == (2, 3)
    colours = np.asarray(sc.tripods.geometry.attributes["color"].array)
    np.testing.assert_allclose(colours[0], AXIS_COLOURS[0])
    np.testing.assert_allclose(colours[3], AXIS_COLOURS[1])
    np.testing.assert_allclose(colours[5], AXIS_COLOURS[2])
    # bone from root (parent) to knee (child)
    np.testing.assert_allclose(buf["bones"][0], [0, 30, 0])
    np.testing.assert_allclose(buf["bones"][1], [0, 15, 0])
    assert set(sc.label_sprites) == {"A", "B", "root", "knee"}


def test_set_frame_and_update_reuse_the_same_widgets():
    d = _data()
    sc = Scene(d)
    attr = sc._tripod_pos
    n = widget_count()
    sc.set_frame(4)
    np.testing.assert_allclose(sc.buffers()["tripods"][0], [1, 30, 0])
    moved = MotionData(real=d.real, positions={k: v + 1 for k, v in d.positions.items()},
                       bones=d.bones)
    sc.update(moved)
    np.testing.assert_allclose(sc.buffers()["tripods"][0], [2, 31, 1])
    assert sc._tripod_pos is attr
    assert widget_count() == n
    assert sc.counters == {"frame_updates": 1, "data_updates": 2}


def test_missing_marker_is_collapsed_not_dropped():
    d = _data()
    sc = Scene(d)
    only_root = MotionData(real=d.real, positions={"root": d.positions["root"]})
    sc.update(only_root, highlight="root")
    buf = sc.buffers()["tripods"]
    assert buf.shape == (12, 3)                      # same buffer size
    np.testing.assert_array_equal(buf[6:], np.tile(buf[6], (6, 1)))  # knee: one point
    assert sc.highlight_mesh.visible
    assert not sc.label_sprites["knee"].visible


def test_z_up_data_is_turned_for_display_only():
    F = 3
    tall = {f"M{i}": np.tile([0.0, 0.1 * i, 10.0 * i], (F, 1)) for i in range(12)}  # tall in Z
    d = MotionData(real=tall, positions={"root": np.tile([1.0, 2.0, 3.0], (F, 1))})
    from mocaptutor.widgets.data import guess_up

    assert guess_up(d) == "z"
    shown = d.to_display("auto")
    np.testing.assert_allclose(shown.positions["root"][0], [1.0, 3.0, -2.0])
    R = shown.orientations["root"][0]
    np.testing.assert_allclose(R[:, 2], [0, 1, 0], atol=1e-12)   # the lab's z axis is up
    assert np.isclose(np.linalg.det(R), 1.0)
    assert d.to_display("y") is d


def test_focus_aims_the_camera_at_that_marker_from_closer_up():
    wide = Scene(_data())
    sc = Scene(_data(), focus="knee")
    np.testing.assert_allclose(sc.controls.target, _data().positions["knee"][0], atol=1e-6)
    d = np.linalg.norm(np.subtract(sc.camera.position, sc.controls.target))
    assert d == pytest.approx(sc.distance) and sc.distance < wide.distance
    with pytest.raises(KeyError, match="focus 'nose'"):
        Scene(_data(), focus="nose")


def test_tripods_scale_with_the_view():
    wide, close = Scene(_data()), Scene(_data(), focus="knee")
    # a body: tripods a steady share of the view, larger on screen when the camera comes closer
    assert 0.04 < wide.tripod_size / wide.distance < 0.06
    assert 0.06 < close.tripod_size / close.distance < 0.12
    # tripods on their own (no captured markers): large against their spread, all in view
    t = np.zeros((2, 3))
    alone = MotionData(positions={"a": t - [1.5, 0, 0], "b": t + [1.5, 0, 0]})
    sc = Scene(alone)
    assert sc.tripod_size >= 0.3 * 3.0
    assert sc.distance * np.tan(np.radians(20)) > 0.5 * (3.0 + 2 * sc.tripod_size) * 0.9
    assert Scene(_data(), tripod_size=3.0).tripod_size == 3.0


def test_named_labels_show_the_others_on_hover_or_toggle():
    sc = Scene(_data(), labels=["knee"])
    assert set(sc.label_sprites) == {"A", "B", "root", "knee"}      # every name exists ...
    assert sc.label_sprites["knee"].visible
    assert not sc.label_sprites["A"].visible and not sc.label_sprites["root"].visible
    assert sc.picker is not None                                    # ... the others on hover
    sc.picker.index = 0                                             # the mouse is over A
    assert sc.label_sprites["A"].visible and not sc.label_sprites["B"].visible
    sc.picker.index = None
    assert not sc.label_sprites["A"].visible
    sc.show_all_labels()
    assert all(s.visible for s in sc.label_sprites.values())
    sc.show_all_labels(False)
    assert not sc.label_sprites["B"].visible and sc.label_sprites["knee"].visible


def test_a_plane_is_a_translucent_triangle_that_follows_the_frame():
    d = _data()
    sc = Scene(d, planes=[("A", "B", "knee")])
    assert sc.planes.visible and sc.planes.material.transparent
    assert 0 < sc.planes.material.opacity < 1
    for f in (0, 3):
        sc.set_frame(f)
        np.testing.assert_allclose(sc.buffers()["planes"],
                                   [d.real["A"][f], d.real["B"][f], d.positions["knee"][f]],
                                   rtol=1e-6)
    with pytest.raises(KeyError):
        Scene(d, planes=[("A", "B", "Q")])
    assert not Scene(d).planes.visible


def test_the_right_view_looks_from_the_performers_own_right():
    d = _data()
    d.orientations["root"] = np.broadcast_to(np.eye(3), (5, 3, 3)).copy()
    v = Scene._view_direction(d, "right", 0)
    assert v[0] > 0.8 and v[1] > 0 and abs(np.linalg.norm(v) - 1) < 1e-12
    # a performer facing +X (its right is +Z in the chapter's axes): the camera goes to +Z
    turn = np.array([[0.0, 0, -1], [0, 1, 0], [1, 0, 0]])   # columns: x -> +Z, z -> -X
    d.orientations["root"] = np.broadcast_to(turn, (5, 3, 3)).copy()
    v = Scene._view_direction(d, "right", 0)
    assert v[2] > 0.8 and v[0] > 0.2
    with pytest.raises(ValueError):
        Scene._view_direction(d, "left", 0)
    sc = Scene(d, focus="knee", view="right")
    off = np.subtract(sc.camera.position, sc.controls.target)
    assert off[2] > 0.8 * np.linalg.norm(off)
