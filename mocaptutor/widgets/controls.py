"""Controls of the explorer: frame scrubber, command stepper and parameter sliders.

Each control is a small object holding its ipywidgets and calling back one
function when its value changes; :class:`mocaptutor.widgets.Explorer` wires
them to the scene and the plots.
"""
from __future__ import annotations

import html

import numpy as np

__all__ = ["FrameScrubber", "CommandStepper", "ParamSliders", "ScriptView", "slider_range",
           "widget_count"]


def widget_count() -> int:
    """Number of live widget models in this kernel.

    ipywidgets 8 keeps them in ``ipywidgets.widgets.widget._instances``;
    ipywidgets 7 in ``Widget.widgets``.
    """
    from ipywidgets.widgets import widget as _w

    reg = getattr(_w, "_instances", None)
    if reg is None:  # ipywidgets 7
        reg = _w.Widget.widgets
    return len(reg)


class _IntControl:
    """What a frame scrubber and a command stepper share: an IntSlider whose moves are shown
    (``_show``, given by the subclass) and passed to ``on_change``."""

    def _changed(self, change):
        self._show(int(change["new"]))
        if self._on_change is not None:
            self._on_change(int(change["new"]))

    @property
    def value(self) -> int:
        """The slider's value (a frame, or a number of commands run)."""
        return int(self.slider.value)

    @value.setter
    def value(self, v):
        self.slider.value = int(v)


class FrameScrubber(_IntControl):
    """A frame slider with a play button (the two are linked in the browser).

    Parameters
    ----------
    n_frames : int
        Frames F; the slider runs over 0 .. F-1.
    rate : float
        Frames per second, for the time readout and the play speed.
    on_change : callable, optional
        Called with the new frame (int).
    frame : int

    Attributes
    ----------
    slider : ipywidgets.IntSlider
    play : ipywidgets.Play
    readout : ipywidgets.HTML
        "frame i / t s".
    widget : ipywidgets.HBox
    """

    def __init__(self, n_frames, rate=100.0, on_change=None, frame=0, interval_ms=50):
        import ipywidgets as widgets

        self.rate = float(rate)
        last = max(int(n_frames) - 1, 0)
        step = max(1, int(round(self.rate * interval_ms / 1000.0)))
        self.play = widgets.Play(value=int(frame), min=0, max=last, step=step,
                                 interval=int(interval_ms), description="play",
                                 show_repeat=True)
        self.slider = widgets.IntSlider(value=int(frame), min=0, max=last, step=1,
                                        description="frame", continuous_update=True,
                                        layout=widgets.Layout(width="60%"))
        self._link = widgets.jslink((self.play, "value"), (self.slider, "value"))
        self.readout = widgets.HTML()
        self.widget = widgets.HBox([self.play, self.slider, self.readout])
        self._on_change = on_change
        self._show(int(frame))
        self.slider.observe(self._changed, names="value")

    def _show(self, i):
        self.readout.value = f"<code>t = {i / self.rate:7.3f} s</code>"


class ScriptView:
    """The script's text with one line highlighted (an ``ipywidgets.HTML``).

    Parameters
    ----------
    text : str
        Full script text; every line is shown, comments included.
    """

    _STYLE = ("font-family: var(--jp-code-font-family, monospace); font-size: 12px; "
              "line-height: 1.35; margin: 0; padding: 4px; max-height: 460px; overflow: auto; "
              "background: #fbfbfb; border: 1px solid #ddd;")

    def __init__(self, text, width="360px"):
        import ipywidgets as widgets

        self.lines = str(text).splitlines() or [""]
        self.widget = widgets.HTML(layout=widgets.Layout(width=width))
        self.current = None
        self.highlight(None)

    def render(self, line=None, done=None) -> str:
        """HTML of the script with ``line`` (1-based) highlighted.

        Parameters
        ----------
        line : int, optional
            The line of the command just run.
        done : int, optional
            Lines up to this one are shown as run (normal), the later ones faded.
        """
        rows = []
        width = len(str(len(self.lines)))
        for n, raw in enumerate(self.lines, start=1):
            text = html.escape(raw) or "&nbsp;"
            style = ""
            if line is not None and n == line:
                style = "background:#ffe08a; font-weight:bold;"
            elif done is not None and n > done:
                style = "color:#9a9a9a;"
            rows.append(f'<div class="mt-line" data-line="{n}" style="white-space:pre;{style}">'
                        f'<span style="color:#aaa">{n:>{width}} </span>{text}</div>')
        return f'<div class="mt-script" style="{self._STYLE}">{"".join(rows)}</div>'

    def highlight(self, line, done=None):
        """Highlight ``line`` (1-based; None for no line)."""
        self.current = line
        self.widget.value = self.render(line, done)


class CommandStepper(_IntControl):
    """A slider over the script's marker commands: show the state after command k.

    k = 0 is before any command; k = n (the default) is the whole script.

    Parameters
    ----------
    commands : list
        The script's marker commands (objects with ``.line`` and ``.text``).
    text : str
        The script text, for the script view.
    on_change : callable, optional
        Called with k (int).

    Attributes
    ----------
    slider : ipywidgets.IntSlider
    view : ScriptView
    caption : ipywidgets.HTML
        The command just run, as text.
    """

    def __init__(self, commands, text, on_change=None, k=None):
        import ipywidgets as widgets

        self.commands = list(commands)
        n = len(self.commands)
        k = n if k is None else int(k)
        self.view = ScriptView(text)
        self.slider = widgets.IntSlider(value=k, min=0, max=n, step=1,
                                        description="command", continuous_update=False,
                                        layout=widgets.Layout(width="60%"))
        self.back = widgets.Button(description="◀", layout=widgets.Layout(width="40px"),
                                   tooltip="previous command")
        self.forward = widgets.Button(description="▶", layout=widgets.Layout(width="40px"),
                                      tooltip="next command")
        self.back.on_click(lambda _: self._bump(-1))
        self.forward.on_click(lambda _: self._bump(+1))
        self.caption = widgets.HTML()
        self.widget = widgets.HBox([self.back, self.slider, self.forward, self.caption])
        self._on_change = on_change
        self._show(k)
        self.slider.observe(self._changed, names="value")

    def _bump(self, d):
        self.slider.value = int(np.clip(self.slider.value + d, 0, self.slider.max))

    def reset(self, commands, text, k=None):
        """Step through other commands (a script being written); ``k`` defaults to all of them.

        ``on_change`` is not called: the caller shows the new state itself.
        """
        self.commands = list(commands)
        n = len(self.commands)
        k = n if k is None else int(np.clip(k, 0, n))
        self.view.lines = str(text).splitlines() or [""]
        on_change, self._on_change = self._on_change, None
        try:
            if n >= self.slider.max:
                self.slider.max = n
                self.slider.value = k
            else:
                self.slider.value = k
                self.slider.max = n
        finally:
            self._on_change = on_change
        self._show(k)

    def line_of(self, k):
        """Script line (1-based) of command k (None for k = 0)."""
        if k <= 0 or not self.commands:
            return None
        return int(getattr(self.commands[k - 1], "line", 0)) or None

    def _show(self, k):
        line = self.line_of(k)
        self.view.highlight(line, done=line if k < len(self.commands) else None)
        if k == 0:
            self.caption.value = "<i>before the first command</i>"
        else:
            cmd = self.commands[k - 1]
            text = html.escape(str(getattr(cmd, "text", cmd)).strip())
            self.caption.value = f"<code>{k}/{len(self.commands)}: {text}</code>"


def slider_range(default):
    """A slider range and step for a parameter from its default value.

    Parameters
    ----------
    default : float

    Returns
    -------
    lo, hi, step : float
        From 0 to twice the default (or twice to 0 for a negative default;
        -1 .. 1 for 0), in 200 steps.

    Examples
    --------
    >>> slider_range(45.0)
    (0.0, 90.0, 0.45)
    """
    d = float(default)
    if d > 0:
        lo, hi = 0.0, 2 * d
    elif d < 0:
        lo, hi = 2 * d, 0.0
    else:
        lo, hi = -1.0, 1.0
    step = float(f"{(hi - lo) / 200:.3g}")
    return lo, hi, step


class ParamSliders:
    """One slider per script parameter (the script's ``param`` lines).

    Parameters
    ----------
    params : dict of str to float
        Name -> default value, in script order.
    values : dict of str to float, optional
        Starting values (default: the defaults).
    on_change : callable, optional
        Called with ``(name, value)``.
    ranges : dict of str to tuple, optional
        ``(lo, hi)`` or ``(lo, hi, step)`` per parameter instead of :func:`slider_range`.
    continuous_update : bool
        Re-run while dragging (True) or when the mouse is released (False).

    Attributes
    ----------
    sliders : dict of str to ipywidgets.FloatSlider
    widget : ipywidgets.VBox
    """

    def __init__(self, params, values=None, on_change=None, ranges=None,
                 continuous_update=False):
        import ipywidgets as widgets

        values = dict(values or {})
        ranges = dict(ranges or {})
        self.sliders = {}
        for name, default in dict(params).items():
            v = float(values.get(name, default))
            if name in ranges:
                r = tuple(ranges[name])
                lo, hi = float(r[0]), float(r[1])
                step = float(r[2]) if len(r) > 2 else float(f"{(hi - lo) / 200:.3g}")
            else:
                lo, hi, step = slider_range(default)
            lo, hi = min(lo, v), max(hi, v)
            s = widgets.FloatSlider(value=v, min=lo, max=hi, step=step, description=name,
                                    continuous_update=continuous_update, readout_format=".3g",
                                    style={"description_width": "initial"},
                                    layout=widgets.Layout(width="420px"))
            s.observe(lambda change, name=name: self._changed(name, change), names="value")
            self.sliders[name] = s
        self.widget = widgets.VBox(list(self.sliders.values()))
        self._on_change = on_change

    def _changed(self, name, change):
        if self._on_change is not None:
            self._on_change(name, float(change["new"]))

    def set(self, name, value):
        """Move slider ``name`` to ``value`` (widening its range if needed).

        This triggers the same callback as dragging the slider.
        """
        s = self.sliders[name]
        v = float(value)
        if v < s.min:
            s.min = v
        if v > s.max:
            s.max = v
        if s.value == v:  # no change event: call back anyway, as a re-run was asked for
            self._changed(name, {"new": v})
        else:
            s.value = v

    @property
    def values(self) -> dict:
        """Current value of every parameter."""
        return {k: float(s.value) for k, s in self.sliders.items()}
