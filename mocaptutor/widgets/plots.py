"""Joint-angle plots (section 13.5.5) that redraw in place.

The figure is a plain :class:`matplotlib.figure.Figure` drawn with the Agg
backend into an ``ipywidgets.Image`` as PNG. That needs no JupyterLab extension
beyond ipywidgets itself, so it works after a plain ``pip install`` in
JupyterLab and Notebook, and the same widget can be redrawn as often as a
slider moves. The Figure, its axes and lines are made once; an update changes
the line data, the shaded singular spans and the cursor, then re-renders.

Rendering is layered (matplotlib "blitting") and per axes: the axes, ticks,
titles and legends are drawn once and kept as a bitmap; the shaded spans and the
truth go into a second layer, the angle lines into a third, and the cursor is
drawn last. An update redraws only the layers that changed, and only in the axes
whose data changed (a slider that moves the knee leaves the arm plots alone); a
frame change redraws only the cursors. The y limits grow in steps of 10 degrees
as soon as the data leaves them but shrink only after several updates in a row
found them far too wide, so a slider moved back and forth does not make the
axes jump (and need a full redraw) on every move.

The PNG is written here rather than by matplotlib or PIL: the image is cut into
bands of rows, each band deflated on its own, and a band whose pixels did not
change keeps its compressed bytes. Encoding then costs in proportion to what
changed.
"""
from __future__ import annotations

import struct
import time
import zlib

import numpy as np

from ..singular import runs

__all__ = ["AnglePlots", "BandedPNG", "runs", "axis_colours", "AXIS_COLOURS", "degrees"]

_COMPONENT_COLOURS = ("#d62728", "#2ca02c", "#1f5fd4")  # x red, y green, z blue, as the tripods
#: Plot colour of each axis letter: x red, y green, z blue, as the tripods of the scene.
AXIS_COLOURS = dict(zip("XYZ", _COMPONENT_COLOURS))
_REPEAT = "#7f7f7f"


def axis_colours(letters: str) -> list:
    """A colour for each angle, by the axis it turns about: ``'ZXY'`` gives blue, red, green.

    ``letters`` are the axes of the three numbers in the order they are shown: a joint's
    sequence, or the reordered letters of a named output (:func:`~mocaptutor.widgets.data.angle_axes`).
    An axis that turns twice (a proper Euler sequence such as ``ZXZ``) is drawn grey the
    second time.

    Examples
    --------
    >>> axis_colours("ZXY") == [AXIS_COLOURS["Z"], AXIS_COLOURS["X"], AXIS_COLOURS["Y"]]
    True
    """
    seq = str(letters).upper()
    if len(seq) != 3 or any(c not in "XYZ" for c in seq):
        return list(_COMPONENT_COLOURS)
    colours = [AXIS_COLOURS[c] for c in seq]
    for i in range(1, 3):
        if seq[i] in seq[:i]:
            colours[i] = _REPEAT
    return colours


_colours = axis_colours


def degrees(value, digits=2) -> str:
    """``value`` in degrees as text with ``digits`` decimals, never ``-0.00``; ``'—'`` for NaN."""
    v = float(value)
    if not np.isfinite(v):
        return "—"
    v = round(v, digits) + 0.0        # -0.0 + 0.0 is 0.0
    return f"{v:.{digits}f}"


def _chunk(kind: bytes, data: bytes) -> bytes:
    return (struct.pack(">I", len(data)) + kind + data
            + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))


class BandedPNG:
    """PNG encoder that re-compresses only the bands of rows that changed.

    The image is cut into bands of ``band`` rows. Each band is deflated on its
    own (a raw deflate stream flushed to a byte boundary), and the pieces are
    joined into one zlib stream, which is valid PNG data. A band whose pixels
    are the same as in the previous call keeps its compressed bytes.

    Parameters
    ----------
    band : int
        Rows per band.
    level : int
        zlib compression level (1: fastest).

    Attributes
    ----------
    counters : dict of str to int
        ``images`` encoded, ``bands`` compressed, ``bands_kept``.
    """

    _END = zlib.compressobj(1, zlib.DEFLATED, -15).flush(zlib.Z_FINISH)  # final empty block

    def __init__(self, band=24, level=1):
        self.band = int(band)
        self.level = int(level)
        self._last = None    # the previous image, (H, W, 3) uint8
        self._packed = []    # per band: deflated rows
        self._adler = []     # per band: (adler32 of its rows, length)
        self.counters = {"images": 0, "bands": 0, "bands_kept": 0}

    def encode(self, rgb) -> bytes:
        """PNG bytes of an image.

        Parameters
        ----------
        rgb : ndarray, shape (H, W, 3) or (H, W, 4), uint8
            Rows from the top; a fourth (alpha) channel is dropped.

        Returns
        -------
        bytes
        """
        img = np.asarray(rgb)[..., :3]
        h, w = img.shape[:2]
        if self._last is None or self._last.shape != img.shape:
            self._last = np.zeros(img.shape, dtype=np.uint8)
            n = -(-h // self.band) if h else 0
            self._packed, self._adler = [None] * n, [None] * n
        adler = 1
        for b in range(len(self._packed)):
            rows = slice(b * self.band, (b + 1) * self.band)
            if self._packed[b] is None or not np.array_equal(img[rows], self._last[rows]):
                self._last[rows] = img[rows]
                part = self._last[rows]
                raw = np.zeros((part.shape[0], 1 + 3 * w), dtype=np.uint8)  # filter 0: None
                raw[:, 1:] = part.reshape(part.shape[0], -1)
                raw = raw.tobytes()
                c = zlib.compressobj(self.level, zlib.DEFLATED, -15, 9, zlib.Z_RLE)
                self._packed[b] = c.compress(raw) + c.flush(zlib.Z_SYNC_FLUSH)
                self._adler[b] = (zlib.adler32(raw), len(raw))
                self.counters["bands"] += 1
            else:
                self.counters["bands_kept"] += 1
            adler = _adler32_combine(adler, *self._adler[b])
        data = b"".join([b"\x78\x01", *self._packed, self._END, struct.pack(">I", adler)])
        self.counters["images"] += 1
        return (b"\x89PNG\r\n\x1a\n"
                + _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + _chunk(b"IDAT", data) + _chunk(b"IEND", b""))


def _adler32_combine(a1: int, a2: int, len2: int) -> int:
    """Adler-32 of two byte strings joined, from the checksums of each (zlib's adler32_combine)."""
    base = 65521
    rem = len2 % base
    s1 = a1 & 0xFFFF
    s2 = (rem * s1) % base
    s1 = (s1 + (a2 & 0xFFFF) + base - 1) % base
    s2 = (s2 + (a1 >> 16) + (a2 >> 16) + base - rem) % base
    return s1 | (s2 << 16)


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
    labels : dict of str to list of str, optional
        The legend's names of each joint's three numbers (default: the letters of its
        sequence). ``sequences`` then gives the axis letter of each number, in the same
        order, for the colours (:func:`axis_colours`).

    Attributes
    ----------
    figure : matplotlib.figure.Figure
    image : ipywidgets.Image
        The widget that shows the figure.
    lines, truth_lines : dict of str to list of matplotlib.lines.Line2D
    counters : dict of str to int
        ``full_draws`` (the whole figure), ``axes_draws`` (one axes with its
        ticks and labels, after its y limits changed), ``draws`` (renders of
        the image), ``line_draws`` (axes whose angle lines were redrawn),
        ``cursor_draws`` (cursor only).
    timings : dict of str to float
        Seconds of the last ``draw`` and ``cursor`` render.
    """

    #: Updates in a row that must find the y range far too wide before it shrinks.
    SHRINK_AFTER = 3

    def __init__(self, joints, time, angles, sequences=None, truth=None, singular=None,
                 frame=0, width=7.0, dpi=80, row_height=1.6, ncols=None, labels=None):
        import ipywidgets as widgets
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.joints = list(joints)
        self.time = np.asarray(time, dtype=float)
        self.sequences = {j: (sequences or {}).get(j, "ZXY") for j in self.joints}
        self.labels = {j: list((labels or {}).get(j) or list(self.sequences[j])) for j in self.joints}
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
            colours = _colours(seq)
            self.lines[j] = [ax.plot(self.time, nan, color=c, lw=1.3, label=self.labels[j][k],
                                     animated=True)[0]
                             for k, c in enumerate(colours)]
            self.truth_lines[j] = [ax.plot(self.time, nan, color=c, lw=1.0, ls="--",
                                           alpha=0.8, animated=True)[0]
                                   for c in colours]
            self.cursors[j] = ax.axvline(self.time[0] if self.time.size else 0,
                                         color="#555555", lw=0.8, animated=True)
            self._spans[j] = []
            named = self.labels[j] != list(seq)
            ax.set_title(f"{j}" if named else f"{j} ({seq})", fontsize=9, loc="left")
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
        self.counters = {"full_draws": 0, "axes_draws": 0, "draws": 0, "line_draws": 0,
                         "cursor_draws": 0}
        self.timings = {"draw": 0.0, "cursor": 0.0}
        self._png = BandedPNG()
        # what each layer was drawn from, per joint (None: must be redrawn)
        self._data = {j: None for j in self.joints}       # (F, 3) angles shown
        self._mask = {j: None for j in self.joints}       # (F,) shaded frames
        self._shrink_votes = {j: 0 for j in self.joints}
        self._fitted = set()                              # joints whose limits were fitted
        self._full = True                                 # everything must be drawn
        self._stale_static = set(self.joints)             # ticks/limits changed
        self._stale_base = set(self.joints)               # spans or truth changed
        self._stale_lines = set(self.joints)              # angle lines changed
        self._static, self._base, self._with_lines = {}, {}, {}
        self._cursor_at = {}                              # frame whose cursor is shown
        self._tight = {}                                  # where each axes was last drawn
        self.frame = int(frame)
        self.update(angles, truth=truth, singular=singular, draw=False)
        self.set_frame(frame, draw=False)
        self.draw()

    # --- data ---------------------------------------------------------------------------
    def update(self, angles, truth=None, singular=None, draw=True):
        """Replace the plotted angles (and truth, and shaded frames) in place.

        Only the axes whose angles, truth or shading differ from what they show
        are redrawn.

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
            if not _same(a, self._data[j]):
                for k, line in enumerate(self.lines[j]):
                    line.set_ydata(a[:, k])
                self._data[j] = a
                self._stale_lines.add(j)
            fit_all = False
            if truth is not None:
                tr = truth.get(j)
                tr = np.full((f, 3), np.nan) if tr is None else np.asarray(tr, float)
                for k, line in enumerate(self.truth_lines[j]):
                    line.set_ydata(tr[:, k])
                self._stale_base.add(j)
                fit_all = True
            mask = None if singular is None else singular.get(j)
            mask = None if mask is None or not f else np.asarray(mask, dtype=bool)
            if mask is not None and not mask.any():
                mask = None
            if not _same(mask, self._mask[j]):
                self._set_spans(j, ax, mask)
                self._stale_base.add(j)
            if fit_all or j in self._stale_lines:
                self._fit_ylim(j, ax, reset=fit_all)
        if draw:
            self.draw()

    def _set_spans(self, j, ax, mask):
        for span in self._spans[j]:
            span.remove()
        self._spans[j] = []
        self._mask[j] = mask
        if mask is None:
            return
        f = self.time.size
        dt = float(np.median(np.diff(self.time))) if f > 1 else 1.0
        for s, e in runs(mask):
            self._spans[j].append(ax.axvspan(self.time[s] - dt / 2, self.time[e - 1] + dt / 2,
                                             color="#999999", alpha=0.3, lw=0, animated=True))

    def _fit_ylim(self, j, ax, reset=False):
        """Limits in steps of 10 degrees: grow at once, shrink only when far too wide for
        :attr:`SHRINK_AFTER` updates in a row (a slider moved back and forth keeps them)."""
        ys = [ln.get_ydata() for ln in (*self.lines[j], *self.truth_lines[j])]
        y = np.concatenate(ys) if ys else np.array([])
        y = y[np.isfinite(y)]
        if not y.size:
            return
        lo, hi = float(y.min()), float(y.max())
        new_lo = 10.0 * np.floor((lo - 2.0) / 10.0)
        new_hi = 10.0 * np.ceil((hi + 2.0) / 10.0)
        cur_lo, cur_hi = ax.get_ylim()
        if reset or j not in self._fitted:
            self._fitted.add(j)  # first fit: take the data's limits
        elif cur_lo <= lo and hi <= cur_hi:
            if (new_hi - new_lo) > 0.5 * (cur_hi - cur_lo):
                self._shrink_votes[j] = 0
                return  # a good fit: keep the axes bitmap
            self._shrink_votes[j] += 1
            if self._shrink_votes[j] < self.SHRINK_AFTER:
                return
        else:  # grow only: keep the side that still holds the data
            new_lo, new_hi = min(new_lo, cur_lo), max(new_hi, cur_hi)
        self._shrink_votes[j] = 0
        if (new_lo, new_hi) != (cur_lo, cur_hi):
            ax.set_ylim(new_lo, new_hi)
            self._stale_static.add(j)

    def set_frame(self, frame, draw=True):
        """Move the cursor to frame ``frame``; only the cursor is redrawn."""
        self.frame = int(frame)
        if self.time.size:
            x = self.time[int(np.clip(frame, 0, self.time.size - 1))]
            for c in self.cursors.values():
                c.set_xdata([x, x])
        if draw:
            if self._full:
                self.draw()
                return
            t0 = time.perf_counter()
            self._render()
            self.image.value = self._encode()
            self.counters["cursor_draws"] += 1
            self.timings["cursor"] = time.perf_counter() - t0

    # --- rendering ----------------------------------------------------------------------
    def _region(self, j):
        """Pixel box of joint ``j``'s axes (a little wider: antialiased edges)."""
        from matplotlib.transforms import Bbox

        return Bbox(self.axes[j].bbox.get_points() + np.array([[-2.0, -2.0], [2.0, 2.0]]))

    def _redraw_axes(self, j, renderer):
        """Draw one axes (ticks, labels, legend) afresh over its own patch of the figure."""
        from matplotlib.transforms import Bbox

        ax = self.axes[j]
        # clear where it was drawn (its tick labels may have been wider) and where it goes
        old = self._tight.get(j)
        box = ax.get_tightbbox(renderer)
        if old is not None:
            box = Bbox.union([old, box])
        buf = np.asarray(self.figure.canvas.buffer_rgba())
        h, w = buf.shape[:2]
        # display coordinates (y up); never into a neighbour's own drawing
        bx0, bx1, by0, by1 = box.x0 - 1, box.x1 + 1, box.y0 - 1, box.y1 + 1
        me = ax.bbox
        for k, other in self._tight.items():
            if k == j:
                continue
            ob = self.axes[k].bbox
            if other.y0 < me.y1 and me.y0 < other.y1:      # same row
                if ob.x1 <= me.x0:
                    bx0 = max(bx0, other.x1 + 2)
                elif ob.x0 >= me.x1:
                    bx1 = min(bx1, other.x0 - 2)
            if other.x0 < me.x1 and me.x0 < other.x1:      # same column
                if ob.y1 <= me.y0:
                    by0 = max(by0, other.y1 + 2)
                elif ob.y0 >= me.y1:
                    by1 = min(by1, other.y0 - 2)
        x0, x1 = max(int(np.floor(bx0)), 0), min(int(np.ceil(bx1)), w)
        y0, y1 = max(h - int(np.ceil(by1)), 0), min(h - int(np.floor(by0)), h)
        from matplotlib.colors import to_rgba

        face = np.round(255 * np.asarray(to_rgba(self.figure.get_facecolor()))).astype(np.uint8)
        buf[y0:y1, x0:x1] = face
        ax.draw(renderer)
        self._tight[j] = ax.get_tightbbox(renderer)
        self.counters["axes_draws"] += 1

    def _render(self):
        """Bring the canvas up to date, redrawing only the stale layers of stale axes."""
        canvas = self.figure.canvas
        if self._full:
            canvas.draw()  # everything that is not animated
            if self.figure.get_layout_engine() is not None:
                # keep the layout of the first draw: later draws are cheaper
                self.figure.set_layout_engine("none")
            self.counters["full_draws"] += 1
            self._full = False
            stale_static = set(self.joints)
            renderer = canvas.get_renderer()
            self._tight = {j: self.axes[j].get_tightbbox(renderer) for j in self.joints}
        else:
            stale_static = self._stale_static & set(self.joints)
            if stale_static:
                renderer = canvas.get_renderer()
                for j in stale_static:
                    self._redraw_axes(j, renderer)
        for j in stale_static:
            self._static[j] = canvas.copy_from_bbox(self._region(j))
        stale_base = self._stale_base | stale_static
        for j in stale_base:
            canvas.restore_region(self._static[j])
            self._draw(j, self._spans[j])
            self._draw(j, self.truth_lines[j])
            self._base[j] = canvas.copy_from_bbox(self._region(j))
        stale_lines = self._stale_lines | stale_base
        for j in stale_lines:
            canvas.restore_region(self._base[j])
            self._draw(j, self.lines[j])
            self._with_lines[j] = canvas.copy_from_bbox(self._region(j))
            self._cursor_at.pop(j, None)
            self.counters["line_draws"] += 1
        for j in self.joints:
            if self._cursor_at.get(j) != self.frame:
                if j not in stale_lines:
                    canvas.restore_region(self._with_lines[j])
                self._draw(j, [self.cursors[j]])
                self._cursor_at[j] = self.frame
        self._stale_static, self._stale_base, self._stale_lines = set(), set(), set()

    def _draw(self, j, artists):
        ax = self.axes[j]
        for art in artists:
            ax.draw_artist(art)

    def _encode(self) -> bytes:
        return self._png.encode(np.asarray(self.figure.canvas.buffer_rgba()))

    def png(self) -> bytes:
        """Render the figure (lines and cursor included) and return PNG bytes."""
        self._render()
        return self._encode()

    def redraw(self):
        """Draw everything afresh (e.g. after changing the figure by hand)."""
        self._full = True
        self._cursor_at = {}
        self.draw()

    def draw(self):
        """Render the figure into :attr:`image`."""
        t0 = time.perf_counter()
        self.image.value = self.png()
        self.counters["draws"] += 1
        self.timings["draw"] = time.perf_counter() - t0

    def _repr_mimebundle_(self, **kwargs):
        return self.image._repr_mimebundle_(**kwargs)


def _same(a, b) -> bool:
    """Whether two optional arrays hold the same values (NaN equal to NaN)."""
    if a is b:
        return True
    if a is None or b is None or a.shape != b.shape:
        return False
    if a.dtype == bool:
        return bool(np.array_equal(a, b))
    return bool(np.array_equal(a, b, equal_nan=True))
