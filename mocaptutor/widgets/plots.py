"""Joint-angle plots (section 13.5.5) that redraw in place.

The figure is a plain :class:`matplotlib.figure.Figure` drawn with the Agg
backend into an ``ipywidgets.Image`` as PNG. That needs no JupyterLab extension
beyond ipywidgets itself, so it works after a plain ``pip install`` in
JupyterLab and Notebook, and the same widget can be redrawn as often as a
slider moves. The Figure, its axes and lines are made once; an update changes
the line data, the shaded singular spans and the cursor, then re-renders.

Rendering is layered (matplotlib "blitting"): the axes, ticks, titles and
legends are drawn once and kept as a bitmap; an update draws only the lines and
shaded spans over it, and a frame change only the cursor over a bitmap that
also holds the lines. The y limits move in steps of 10 degrees and only when
the data leaves them, so most slider moves need no full redraw.
"""
from __future__ import annotations

import io
import time

import numpy as np

__all__ = ["AnglePlots", "runs"]

_COMPONENT_COLOURS = ("#d62728", "#2ca02c", "#1f5fd4")


def runs(mask) -> list:
    """Start and end (exclusive) indices of the runs of True in a boolean series.

    Parameters
    ----------
    mask : array_like of bool, shape (F,)

    Returns
    -------
    list of tuple of int
        ``[(start, stop), ...]`` with ``mask[start:stop]`` all True.

    Examples
    --------
    >>> runs([False, True, True, False, True])
    [(1, 3), (4, 5)]
    """
    m = np.asarray(mask, dtype=bool).astype(np.int8)
    if m.size == 0:
        return []
    d = np.diff(np.concatenate([[0], m, [0]]))
    starts = np.flatnonzero(d == 1)
    stops = np.flatnonzero(d == -1)
    return list(zip(starts.tolist(), stops.tolist()))


class AnglePlots:
    """One axes per joint with its three Euler/Cardan angles over time.

    Parameters
    ----------
    joints : list of str
        Joints to plot, one axes each.
    time : ndarray, shape (F,)
        Seconds of each frame (the x axis).
    angles : dict of str to ndarray, shape (F, 3)
        Degrees per joint, in the joint's sequence.
    sequences : dict of str to str, optional
        Euler sequence per joint (labels the three lines); default ``'ZXY'``.
    truth : dict of str to ndarray, shape (F, 3), optional
        Ground-truth angles drawn dashed in the same colours.
    singular : dict of str to ndarray, shape (F,), bool, optional
        Frames shaded grey (the orient behind the joint was singular).
    frame : int
        Frame marked by the vertical cursor.
    width : float
        Figure width in inches (height grows with the number of joints).
    dpi : int
    row_height : float
        Inches per row of axes.
    ncols : int, optional
        Default 1 up to three joints, else 2.

    Attributes
    ----------
    figure : matplotlib.figure.Figure
    image : ipywidgets.Image
        The widget that shows the figure.
    lines, truth_lines : dict of str to list of matplotlib.lines.Line2D
    counters : dict of str to int
        ``full_draws`` (everything), ``draws`` (lines over the kept axes),
        ``cursor_draws`` (cursor only).
    timings : dict of str to float
        Seconds of the last ``draw`` and ``cursor`` render.
    """

    def __init__(self, joints, time, angles, sequences=None, truth=None, singular=None,
                 frame=0, width=7.0, dpi=80, row_height=1.6, ncols=None):
        import ipywidgets as widgets
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.joints = list(joints)
        self.time = np.asarray(time, dtype=float)
        self.sequences = {j: (sequences or {}).get(j, "ZXY") for j in self.joints}
        n = max(len(self.joints), 1)
        ncols = ncols or (1 if n <= 3 else 2)
        nrows = int(np.ceil(n / ncols))
        self.figure = Figure(figsize=(width, 0.5 + row_height * nrows), dpi=dpi,
                             layout="constrained")
        FigureCanvasAgg(self.figure)
        axs = self.figure.subplots(nrows, ncols, sharex=True, squeeze=False).ravel()
        for ax in axs[n:]:
            ax.set_visible(False)
        self.axes = dict(zip(self.joints, axs))
        self.lines, self.truth_lines, self.cursors, self._spans = {}, {}, {}, {}
        nan = np.full_like(self.time, np.nan)
        for j, ax in self.axes.items():
            seq = self.sequences[j]
            self.lines[j] = [ax.plot(self.time, nan, color=c, lw=1.3, label=seq[k],
                                     animated=True)[0]
                             for k, c in enumerate(_COMPONENT_COLOURS)]
            self.truth_lines[j] = [ax.plot(self.time, nan, color=c, lw=1.0, ls="--",
                                           alpha=0.8, animated=True)[0]
                                   for c in _COMPONENT_COLOURS]
            self.cursors[j] = ax.axvline(self.time[0] if self.time.size else 0,
                                         color="#555555", lw=0.8, animated=True)
            self._spans[j] = []
            ax.set_title(f"{j} ({seq})", fontsize=9, loc="left")
            ax.set_ylabel("deg", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(True, lw=0.3)
            ax.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), borderaxespad=0.1,
                      fontsize=7, ncols=3, frameon=False, handlelength=1.5)
        for ax in axs[-ncols:]:
            ax.set_xlabel("time (s)", fontsize=8)
        if self.time.size:
            for ax in axs:
                ax.set_xlim(self.time[0], self.time[-1])
        self.image = widgets.Image(format="png", layout=widgets.Layout(max_width="100%"))
        self.counters = {"full_draws": 0, "draws": 0, "cursor_draws": 0}
        self.timings = {"draw": 0.0, "cursor": 0.0}
        self._axes_bitmap = None   # axes, ticks, titles, legends
        self._lines_bitmap = None  # ... plus spans and lines
        self._stale_axes = True
        self.frame = int(frame)
        self.update(angles, truth=truth, singular=singular, draw=False)
        self.set_frame(frame, draw=False)
        self.draw()

    # --- data ---------------------------------------------------------------------------
    def update(self, angles, truth=None, singular=None, draw=True):
        """Replace the plotted angles (and truth, and shaded frames) in place.

        Parameters
        ----------
        angles : dict of str to ndarray, shape (F, 3)
        truth : dict of str to ndarray, shape (F, 3), optional
            ``None`` keeps the truth already shown.
        singular : dict of str to ndarray, shape (F,), optional
            ``None`` clears the shading.
        draw : bool
            Re-render the PNG now.
        """
        f = self.time.size
        for j, ax in self.axes.items():
            a = angles.get(j)
            a = np.full((f, 3), np.nan) if a is None else np.asarray(a, float)
            for k, line in enumerate(self.lines[j]):
                line.set_ydata(a[:, k])
            if truth is not None:
                tr = truth.get(j)
                tr = np.full((f, 3), np.nan) if tr is None else np.asarray(tr, float)
                for k, line in enumerate(self.truth_lines[j]):
                    line.set_ydata(tr[:, k])
            for span in self._spans[j]:
                span.remove()
            self._spans[j] = []
            mask = None if singular is None else singular.get(j)
            if mask is not None and f:
                dt = float(np.median(np.diff(self.time))) if f > 1 else 1.0
                for s, e in runs(mask):
                    self._spans[j].append(ax.axvspan(self.time[s] - dt / 2,
                                                     self.time[e - 1] + dt / 2,
                                                     color="#999999", alpha=0.3, lw=0,
                                                     animated=True))
            self._fit_ylim(j, ax)
        if draw:
            self.draw()

    def _fit_ylim(self, j, ax):
        ys = [ln.get_ydata() for ln in (*self.lines[j], *self.truth_lines[j])]
        y = np.concatenate(ys) if ys else np.array([])
        y = y[np.isfinite(y)]
        if not y.size:
            return
        lo, hi = float(y.min()), float(y.max())
        cur_lo, cur_hi = ax.get_ylim()
        inside = cur_lo <= lo and hi <= cur_hi
        if inside and (hi - lo) > 0.4 * (cur_hi - cur_lo):
            return  # still a good fit: keep the axes bitmap
        new_lo = 10.0 * np.floor((lo - 2.0) / 10.0)
        new_hi = 10.0 * np.ceil((hi + 2.0) / 10.0)
        if (new_lo, new_hi) != (cur_lo, cur_hi):
            ax.set_ylim(new_lo, new_hi)
            self._stale_axes = True

    def set_frame(self, frame, draw=True):
        """Move the cursor to frame ``frame``; only the cursor is redrawn."""
        self.frame = int(frame)
        if self.time.size:
            x = self.time[int(np.clip(frame, 0, self.time.size - 1))]
            for c in self.cursors.values():
                c.set_xdata([x, x])
        if draw:
            if self._lines_bitmap is None:
                self.draw()
                return
            t0 = time.perf_counter()
            self.figure.canvas.restore_region(self._lines_bitmap)
            self._draw_artists(self.cursors)
            self.image.value = self._encode()
            self.counters["cursor_draws"] += 1
            self.timings["cursor"] = time.perf_counter() - t0

    # --- rendering ----------------------------------------------------------------------
    def _draw_artists(self, groups):
        for j, ax in self.axes.items():
            item = groups[j]
            for art in (item if isinstance(item, list) else [item]):
                ax.draw_artist(art)

    def _encode(self) -> bytes:
        from PIL import Image as PILImage

        rgba = np.asarray(self.figure.canvas.buffer_rgba())
        buf = io.BytesIO()
        PILImage.fromarray(rgba[..., :3]).save(buf, format="png", compress_level=1)
        return buf.getvalue()

    def png(self) -> bytes:
        """Render the figure (lines and cursor included) and return PNG bytes."""
        canvas = self.figure.canvas
        if self._stale_axes or self._axes_bitmap is None:
            canvas.draw()  # everything that is not animated
            if self.figure.get_layout_engine() is not None:
                # keep the layout of the first draw: later draws are cheaper
                self.figure.set_layout_engine("none")
            self._axes_bitmap = canvas.copy_from_bbox(self.figure.bbox)
            self._stale_axes = False
            self.counters["full_draws"] += 1
        else:
            canvas.restore_region(self._axes_bitmap)
        self._draw_artists(self._spans)
        self._draw_artists(self.truth_lines)
        self._draw_artists(self.lines)
        self._lines_bitmap = canvas.copy_from_bbox(self.figure.bbox)
        self._draw_artists(self.cursors)
        return self._encode()

    def draw(self):
        """Render the figure into :attr:`image`."""
        t0 = time.perf_counter()
        self.image.value = self.png()
        self.counters["draws"] += 1
        self.timings["draw"] = time.perf_counter() - t0

    def _repr_mimebundle_(self, **kwargs):
        return self.image._repr_mimebundle_(**kwargs)
