"""Static matplotlib figures of a frame."""
import numpy as np

from mocaptutor.widgets import MotionData, plot_frame, plot_frames


def _data(F=4):
    R = np.broadcast_to(np.eye(3), (F, 3, 3)).copy()
    R[2] = np.nan  # a flagged singular frame
    return MotionData(real={"A": np.tile([1.0, 2.0, 3.0], (F, 1))},
                      positions={"root": np.tile([0.0, 30.0, 0.0], (F, 1)),
                                 "knee": np.tile([0.0, 15.0, 0.0], (F, 1))},
                      orientations={"root": R}, bones=[("knee", "root")], units="in")


def test_plot_frame_is_a_figure_that_shows_as_png():
    fig = plot_frame(_data(), 1)
    png = fig._repr_png_()
    assert png[:4] == b"\x89PNG"
    ax = fig.axes[0]
    assert ax.get_zlabel() == "Y (in)"
    # 3 axes of 2 tripods + 1 bone + grid lines
    assert len(ax.lines) >= 7


def test_singular_frame_draws_no_tripod_for_that_marker():
    d = _data()
    n_ok = len(plot_frame(d, 1).axes[0].lines)
    n_sing = len(plot_frame(d, 2).axes[0].lines)
    assert n_ok - n_sing == 3


def test_plot_frames_strip():
    fig = plot_frames(_data(), [0, 1, 3])
    assert len(fig.axes) == 3
