"""Static figures (matplotlib, no widgets): for printing and for saved notebook outputs.

The same picture as the interactive scene — real markers as dots, virtual
markers as RGB tripods, bones as grey lines — drawn with ``mplot3d``. The
chapter's Y-up axes are kept by plotting (X, Z, Y) on matplotlib's (x, y, z),
with the Z axis reversed so that the picture stays right-handed.
"""
from __future__ import annotations

import numpy as np

from .data import MotionData
from .scene import AXIS_COLOURS

__all__ = ["plot_frame", "plot_frames", "as_data", "StaticFigure"]


def _figure_class():
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    class StaticFigure(Figure):
        """A matplotlib Figure that shows itself as a PNG in a notebook.

        It does not need ``pyplot`` (so it is never shown twice, and no global
        figure is left open); saved notebooks keep the PNG.
        """

        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            FigureCanvasAgg(self)

        def _repr_png_(self):
            import io

            buf = io.BytesIO()
            self.savefig(buf, format="png", dpi=self.dpi, bbox_inches="tight")
            return buf.getvalue()

    return StaticFigure


_StaticFigure = None


def StaticFigure(*args, **kwargs):
    """Make a :class:`matplotlib.figure.Figure` that displays itself as PNG."""
    global _StaticFigure
    if _StaticFigure is None:
        _StaticFigure = _figure_class()
    return _StaticFigure(*args, **kwargs)


def as_data(obj) -> MotionData:
    """A :class:`MotionData` from a MotionData, an Explorer or a processor result."""
    if isinstance(obj, MotionData):
        return obj
    if hasattr(obj, "data") and isinstance(obj.data, MotionData):
        return obj.data
    return MotionData.from_result(obj)


def lab_to_mpl(p):
    """Chapter axes (X right, Y up, Z back) -> matplotlib 3D axes (x, y, z) = (X, -Z, Y)."""
    p = np.asarray(p, dtype=float)
    return np.stack([p[..., 0], -p[..., 2], p[..., 1]], axis=-1)


def plot_frame(data, frame=0, ax=None, tripod_size=None, labels=True, title=None,
               elev=15.0, azim=-60.0, figsize=(5, 5)):
    """Draw one frame in 3D.

    Parameters
    ----------
    data : MotionData, Explorer or Result
    frame : int
        0-based frame.
    ax : mpl_toolkits.mplot3d.Axes3D, optional
        Axes to draw into; by default a new figure is made.
    tripod_size : float, optional
        Axis length in data units; default 12 % of the subject's size.
    labels : bool
        Write the virtual markers' names.
    title : str, optional
    elev, azim : float
        View angles (degrees) of the matplotlib camera.
    figsize : tuple of float

    Returns
    -------
    matplotlib.figure.Figure
    """
    d = as_data(data)
    _, _, floor = d.extent()
    size = d.body_size()
    s = float(tripod_size) if tripod_size else 0.12 * size
    if ax is None:
        fig = StaticFigure(figsize=figsize)
        ax = fig.add_subplot(projection="3d")
    else:
        fig = ax.figure
    i = int(np.clip(frame, 0, max(d.n_frames - 1, 0)))
    centre = d.frame_centre(i) if d.n_frames else np.zeros(3)

    if d.real:
        pts = lab_to_mpl(np.stack([a[i] for a in d.real.values()]))
        ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], s=12, c="#303030", depthshade=False)
    for child, parent in d.bones:
        a = lab_to_mpl(np.stack([d.point(parent)[i], d.point(child)[i]]))
        ax.plot(a[:, 0], a[:, 1], a[:, 2], color="#8a8a8a", lw=2.5)
    for name in d.names:
        p = d.positions[name][i]
        r = d.orientations[name][i]
        if not np.all(np.isfinite(p)):
            continue
        for k in range(3):
            end = p + s * r[:, k]
            if not np.all(np.isfinite(end)):
                continue
            seg = lab_to_mpl(np.stack([p, end]))
            ax.plot(seg[:, 0], seg[:, 1], seg[:, 2], color=AXIS_COLOURS[k], lw=2)
        if labels:
            q = lab_to_mpl(p)
            ax.text(q[0], q[1], q[2] + 0.03 * size, name, fontsize=7, color="#1f3f8f")
    # floor grid in the X-Z plane at the lowest marker
    half = 0.6 * size
    g = np.linspace(-half, half, 7)
    for v in g:
        for seg in (np.array([[centre[0] + v, floor, centre[2] - half],
                              [centre[0] + v, floor, centre[2] + half]]),
                    np.array([[centre[0] - half, floor, centre[2] + v],
                              [centre[0] + half, floor, centre[2] + v]])):
            m = lab_to_mpl(seg)
            ax.plot(m[:, 0], m[:, 1], m[:, 2], color="#d0d0d0", lw=0.6)
    c = lab_to_mpl(centre)
    ax.set_xlim(c[0] - half, c[0] + half)
    ax.set_ylim(c[1] - half, c[1] + half)
    ax.set_zlim(floor, floor + 2 * half)
    ax.set_box_aspect((1, 1, 1))
    u = f" ({d.units})" if d.units else ""
    ax.set_xlabel("X" + u, fontsize=8)
    ax.set_ylabel("-Z" + u, fontsize=8)
    ax.set_zlabel("Y" + u, fontsize=8)
    ax.tick_params(labelsize=6)
    ax.view_init(elev=elev, azim=azim)
    ax.set_title(title if title is not None else f"frame {i}", fontsize=9)
    return fig


def plot_frames(data, frames, ncols=None, size=3.2, **kwargs):
    """Several frames side by side (e.g. a strip for a printed handout).

    Parameters
    ----------
    data : MotionData, Explorer or Result
    frames : sequence of int
    ncols : int, optional
        Default: all in one row up to 4.
    size : float
        Inches per panel.
    **kwargs
        Passed to :func:`plot_frame`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    frames = list(frames)
    ncols = ncols or min(len(frames), 4) or 1
    nrows = int(np.ceil(len(frames) / ncols))
    fig = StaticFigure(figsize=(size * ncols, size * nrows))
    d = as_data(data)
    for n, f in enumerate(frames):
        ax = fig.add_subplot(nrows, ncols, n + 1, projection="3d")
        plot_frame(d, f, ax=ax, **kwargs)
    return fig
