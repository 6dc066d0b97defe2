"""The explorer: scene, frame scrubber, command stepper, parameter sliders and plots.

>>> ex = mt.widgets.Explorer(script, trial, truth=truth)   # doctest: +SKIP
>>> ex                                                    # doctest: +SKIP

Everything a student can do with the mouse can also be done from Python, along
the same code path as the widget callbacks: :meth:`Explorer.set_param`,
:meth:`Explorer.set_frame`, :meth:`Explorer.step_to`. The explorer keeps
counters and timings of its updates (:attr:`Explorer.timings`,
:attr:`Explorer.counters`, :attr:`Explorer.history`) so that slider latency can
be measured without a browser.
"""
from __future__ import annotations

import html
import time

import numpy as np

from ..script import as_script
from .controls import CommandStepper, FrameScrubber, ParamSliders
from .data import MotionData, angle_axes, guess_up, joint_names
from .plots import AnglePlots, degrees
from .scene import Scene

__all__ = ["Explorer"]


def _safe(fn, *args, **kwargs):
    try:
        return fn(*args, **kwargs)
    except (KeyError, ValueError, AttributeError, TypeError, IndexError):
        return None


class Explorer:
    """Interactive view of a script run over a trial.

    Parameters
    ----------
    script : Script, str or path
        A parsed script, script text, or a ``.mcs`` file.
    trial : Trial
    truth : object, optional
        Ground truth with ``.angles(joint)`` -> ndarray (F, 3) in degrees (the
        synthetic performer's); drawn dashed in the plots.
    params : dict of str to float, optional
        Starting parameter values (default: the script's).
    joints : list of str, optional
        Which angles to plot: joints or named ``angles`` outputs. Default: every
        joint of the script, else its angle outputs, else the first three
        virtual markers (against the lab).
    frame : int
        First frame shown.
    width, height : int
        Canvas size in pixels.
    labels : {"auto", "all", "virtual", "real", None} or list of str
        Marker labels in the scene (see :class:`Scene`). A list names the markers the
        lesson talks about; the others show under the mouse, or all with the
        "all labels" toggle. Default with ``focus``: the focus and its parent joint.
    continuous_update : bool
        Re-run while a parameter slider is dragged (True) or on release (False).
    sliders : list of str, optional
        Which parameters get a slider, in this order (default: every ``param``
        of the script). The others keep their values (``params`` or the
        script's); :meth:`set_param` accepts only parameters with a slider.
    plots : bool
        Show the angle plots.
    run_kwargs : dict, optional
        Passed to ``mocaptutor.run`` (e.g. ``singular="hold"``, ``tol=0.05``).
    up : {"auto", "y", "z"}
        Which lab axis is drawn upwards. The chapter's is +Y; many C3D files
        have +Z up. ``"auto"`` uses the trial's ``up`` attribute when it has
        one, else guesses from the markers (:func:`~mocaptutor.widgets.data.guess_up`).
        Display only: numbers and angles are not changed.
    focus : str, optional
        The marker the lesson is about (``"rknee"``): the camera aims at it from
        close up and follows it.
    distances : list of str, optional
        Joints whose distance from the true joint (``truth.position``) is shown live
        under the scene, at the current frame and as the mean over the trial (class
        ``mt-distance``). Default with ``truth`` and ``focus``: the focus, when the truth
        has it.
    planes : list of tuple of 3 str, optional
        Translucent triangles between three markers (see :class:`Scene`).
    view : {"front-right", "right"} or array_like, optional
        Where the camera starts (see :class:`Scene`; default front-right).
    reference : str
        What ``truth`` is, in the distance readout: "rknee is 0.4 in from *the true*
        joint" (default), or e.g. ``"Plug-in Gait's"`` for another model's joint
        centres given as ``truth``.

    Attributes
    ----------
    result : Result
        The current run.
    data : MotionData
        What the scene shows (the state after :attr:`k` commands).
    scene : Scene
    scrubber : FrameScrubber
    stepper : CommandStepper
    sliders : ParamSliders
    plots : AnglePlots or None
    readout : ipywidgets.HTML
        Angles at the current frame (a table with class ``mt-angle-readout``).
    status : ipywidgets.HTML
        Error message of the last run (empty when it worked).
    widget : ipywidgets.VBox
        The assembled view (displayed when the explorer is the value of a cell).
    counters : dict of str to int
        ``runs``, ``param_changes``, ``frame_changes``, ``steps``, ``errors``.
    timings : dict of str to float
        Seconds of the last update: ``run`` (processor), ``scene`` (building and
        sending the buffers), ``plots`` (angles and redrawing), ``readout``
        (the table of angles), ``total``.
    history : list of dict
        One record per update: ``{"kind", "run", "scene", "plots", "readout",
        "total"}`` (the last 1000).
    """

    #: What draws the 3D view (the script lab uses one whose markers may change).
    scene_class = Scene

    def __init__(self, script, trial, truth=None, params=None, joints=None, frame=0,
                 width=640, height=460, labels="auto", continuous_update=False, plots=True,
                 run_kwargs=None, up="auto", sliders=None, focus=None, distances=None,
                 planes=None, reference="the true", view=None):
        import ipywidgets as widgets

        import mocaptutor as mt

        self._mt = mt
        self.script = as_script(script)
        self.trial = trial
        self.truth = truth
        self.run_kwargs = dict(run_kwargs or {})
        self.params = {k: float(v) for k, v in dict(self.script.params).items()}
        self.params.update({k: float(v) for k, v in dict(params or {}).items()})
        self.counters = {"runs": 0, "param_changes": 0, "frame_changes": 0, "steps": 0,
                         "errors": 0}
        self.timings = {"run": 0.0, "scene": 0.0, "plots": 0.0, "readout": 0.0, "total": 0.0}
        self.history = []
        self.last_error = None
        self.commands = list(getattr(self.script, "commands", []))
        self.k = len(self.commands)

        t0 = time.perf_counter()
        self.result = self._run()
        self.names = list(self.result.names)
        raw = MotionData.from_result(self.result)
        up = getattr(trial, "up", None) if up == "auto" else up
        self.up = guess_up(raw) if up in (None, "auto") else str(up).lower()
        self.data = raw.to_display(self.up)
        self.n_frames = self.data.n_frames
        self.time = np.asarray(getattr(self.result, "time", np.arange(self.n_frames)
                                       / self.data.rate), dtype=float)
        self.frame = int(np.clip(frame, 0, max(self.n_frames - 1, 0)))

        self.focus = focus
        self.reference = str(reference)
        if labels == "auto" and focus is not None:
            labels = [focus, *self._parent_of(focus)]
        extra = {k: v for k, v in (("focus", focus), ("planes", planes), ("view", view))
                 if v is not None}
        self.scene = self.scene_class(self.data, names=self.names, frame=self.frame, width=width,
                                      height=height, labels=labels, **extra)
        self.scrubber = FrameScrubber(self.n_frames, self.data.rate, frame=self.frame,
                                      on_change=self._frame_changed)
        self.stepper = CommandStepper(self.commands, getattr(self.script, "text", ""),
                                      k=self.k, on_change=self._step_changed)
        shown = dict(self.script.params)
        if sliders is not None:
            unknown = [n for n in sliders if n not in shown]
            if unknown:
                raise KeyError(f"the script has no parameter {', '.join(map(repr, unknown))}; "
                               f"it has {', '.join(shown) or 'none'}")
            shown = {n: shown[n] for n in sliders}
        self.sliders = ParamSliders(shown, values=self.params,
                                    on_change=self._param_changed,
                                    continuous_update=continuous_update)

        self.joints = list(joints) if joints is not None else self._default_joints()
        self.sequences = {j: self._sequence(j) for j in self.joints}
        self.angle_labels = {j: angle_axes(self.script, j)[1] for j in self.joints}
        if distances is None:
            distances = ([focus] if truth is not None and focus is not None
                         and _safe(getattr(truth, "position", None), focus) is not None else [])
        self.distances = list(distances)
        self._true_positions = {j: np.asarray(truth.position(j), dtype=float)
                                for j in self.distances} if self.distances else {}
        self._truth = self._truth_angles()
        self.plots = None
        if plots and self.joints:
            angles, singular = self._angles()
            self.plots = AnglePlots(self.joints, self.time, angles, sequences=self.sequences,
                                    truth=self._truth, singular=singular, frame=self.frame,
                                    labels=self.angle_labels)
        self.readout = widgets.HTML()
        self.distance_readout = widgets.HTML()
        self.status = widgets.HTML()
        self._update_readout()

        under = [self.scene.renderer, self.scrubber.widget]
        self.label_toggle = None
        if len(self.scene.named_labels) < len(self.scene.label_sprites):
            self.label_toggle = widgets.ToggleButton(
                value=False, description="all labels", icon="tag",
                tooltip="show every marker's name (the others show under the mouse)",
                layout=widgets.Layout(width="120px"))
            self.label_toggle.observe(lambda ch: self.scene.show_all_labels(ch["new"]), "value")
            under.append(self.label_toggle)
        if self.distances:
            under.append(self.distance_readout)
        left = widgets.VBox(under,
                            layout=widgets.Layout(flex="0 0 auto", width=f"{int(width) + 8}px"))
        right = widgets.VBox([self.stepper.view.widget],
                             layout=widgets.Layout(flex="1 1 auto", margin="0 0 0 8px"))
        rows = [widgets.HBox([left, right]), self.stepper.widget]
        if self.sliders.sliders:
            rows.append(self.sliders.widget)
        rows += [self.status, self.readout]
        if self.plots is not None:
            rows.append(self.plots.image)
        self.widget = widgets.VBox(rows)
        self.widget.add_class("mt-explorer")
        self._record("build", time.perf_counter() - t0)

    # --- running ----------------------------------------------------------------------------
    def _run(self, previous=None):
        kwargs = dict(self.run_kwargs)
        if previous is not None:
            kwargs["previous"] = previous
        t0 = time.perf_counter()
        try:
            return self._mt.run(self.script, self.trial, params=dict(self.params), **kwargs)
        finally:
            self.timings["run"] = time.perf_counter() - t0
            self.counters["runs"] += 1

    def _default_joints(self):
        names = joint_names(getattr(self.script, "joints", []))
        names = [n for n in names if n in self.names]
        if not names:
            names = [a.name for a in getattr(self.script, "angle_outputs", [])]
        if not names:
            names = self.names[:3]
        return names

    def _sequence(self, name):
        """The axis letters of ``name``'s three angles, as shown (a named output's reordered)."""
        return angle_axes(self.script, name)[0]

    def _parent_of(self, name):
        for j in getattr(self.script, "joints", []) or ():
            if getattr(j, "name", None) == name and getattr(j, "parent", None):
                return [j.parent]
        return []

    def _truth_angles(self):
        if self.truth is None:
            return None
        out = {}
        for j in self.joints:
            a = _safe(self.truth.angles, j)
            if a is not None:
                out[j] = np.asarray(a, dtype=float)
        return out

    def _joint_angles(self, j):
        """``result.angles(j)``; a re-run hands on the angles of joints whose frames it re-used."""
        return _safe(self.result.angles, j)

    def _angles(self):
        angles, singular = {}, {}
        for j in self.joints:
            a = self._joint_angles(j)
            if a is not None:
                angles[j] = a
            s = None
            if hasattr(self.result, "angle_singular"):
                s = _safe(self.result.angle_singular, j)
            if s is None:
                s = _safe(self.result.singular, j)
            if s is not None:
                singular[j] = s
        return angles, singular

    def _state_data(self):
        """MotionData of the state after the first :attr:`k` commands."""
        base = MotionData.from_result(self.result)
        if self.k >= len(self.commands):
            return base.to_display(self.up)
        st = self.result.state(self.k)
        keep = [n for n in base.names if n in st]
        return MotionData(
            real=base.real,
            positions={n: st[n][0] for n in keep},
            orientations={n: st[n][1] for n in keep},
            singular={n: st[n][2] for n in keep},
            bones=[(c, p) for c, p in base.bones if c in st and p in st],
            rate=base.rate, units=base.units,
        ).to_display(self.up)

    def _current_target(self):
        """The marker the last shown command made, while stepping (None at the end: the
        ring would only hide that marker's tripod)."""
        if 0 < self.k < len(self.commands):
            return getattr(self.commands[self.k - 1], "target", None)
        return None

    def _record(self, kind, total):
        self.timings["total"] = total
        rec = {"kind": kind, **{k: self.timings[k] for k in ("run", "scene", "plots", "readout")},
               "total": total}
        self.history.append(rec)
        del self.history[:-1000]

    def _fail(self, exc):
        self.last_error = exc
        self.counters["errors"] += 1
        self.status.value = (f'<div class="mt-error" style="color:#a00000">'
                             f'{html.escape(type(exc).__name__)}: {html.escape(str(exc))}</div>')

    # --- updates (the widget callbacks) --------------------------------------------------
    def _param_changed(self, name, value):
        t0 = time.perf_counter()
        self.counters["param_changes"] += 1
        self.params[name] = float(value)
        self.timings.update(run=0.0, scene=0.0, plots=0.0, readout=0.0)
        try:
            result = self._run(previous=self.result)
        except Exception as exc:  # shown to the student; the last good state stays
            self._fail(exc)
            self._record("param", time.perf_counter() - t0)
            return
        self.last_error = None
        self.status.value = ""
        self.result = result
        self._refresh_scene()
        self._refresh_plots()
        self._update_readout()
        self._record("param", time.perf_counter() - t0)

    def _refresh_scene(self):
        t0 = time.perf_counter()
        self.data = self._state_data()
        self.scene.update(self.data, frame=self.frame, highlight=self._current_target())
        self.timings["scene"] = time.perf_counter() - t0

    def _refresh_plots(self):
        t0 = time.perf_counter()
        if self.plots is not None:
            angles, singular = self._angles()
            self.plots.update(angles, singular=singular)
        self.timings["plots"] = time.perf_counter() - t0

    def _frame_changed(self, frame):
        t0 = time.perf_counter()
        self.counters["frame_changes"] += 1
        self.frame = int(frame)
        self.timings.update(run=0.0, scene=0.0, plots=0.0, readout=0.0)
        t1 = time.perf_counter()
        self.scene.set_frame(self.frame)
        self.timings["scene"] = time.perf_counter() - t1
        t1 = time.perf_counter()
        if self.plots is not None:
            self.plots.set_frame(self.frame)
        self.timings["plots"] = time.perf_counter() - t1
        self._update_readout()
        self._record("frame", time.perf_counter() - t0)

    def _step_changed(self, k):
        t0 = time.perf_counter()
        self.counters["steps"] += 1
        self.k = int(k)
        self.timings.update(run=0.0, scene=0.0, plots=0.0, readout=0.0)
        try:
            self._refresh_scene()
        except Exception as exc:
            self._fail(exc)
        self._record("step", time.perf_counter() - t0)

    def _update_readout(self):
        t0 = time.perf_counter()
        i = self.frame
        rows = []
        for j in self.joints:
            a = self._joint_angles(j)
            names = self.angle_labels.get(j) or list(self.sequences.get(j, "ZXY"))
            if a is None:
                continue
            cells = "".join(
                f'<td style="padding:0 8px; text-align:right">{html.escape(names[c])} '
                f'<span class="mt-angle" data-joint="{html.escape(j)}" data-axis="{c}">'
                f'{degrees(a[i, c])}</span>°</td>'
                for c in range(3))
            rows.append(f"<tr><td><b>{html.escape(j)}</b></td>{cells}</tr>")
        self.readout.value = (f'<table class="mt-angle-readout" style="font-family:monospace">'
                              f'<caption style="text-align:left">angles at frame {i}</caption>'
                              f'{"".join(rows)}</table>') if rows else ""
        self._update_distances()
        self.timings["readout"] = time.perf_counter() - t0

    def distance(self, joint, frame=None):
        """Distance of ``joint`` from the true joint, at ``frame`` (default: the current one).

        Returns
        -------
        float
            In the trial's units; NaN where the joint is undefined.
        """
        i = self.frame if frame is None else int(frame)
        d = self._distance_series(joint)
        return float(d[i]) if d is not None else float("nan")

    def _distance_series(self, joint):
        p = _safe(self.result.position, joint)
        t = self._true_positions.get(joint)
        if p is None or t is None:
            return None
        return np.linalg.norm(np.asarray(p, dtype=float) - t, axis=1)

    def _update_distances(self):
        if not self.distances:
            return
        units = html.escape(str(self.data.units or getattr(self.trial, "units", "") or ""))
        rows = []
        for j in self.distances:
            d = self._distance_series(j)
            if d is None:
                continue
            now = d[self.frame]
            mean = float(np.nanmean(d)) if np.any(np.isfinite(d)) else float("nan")
            rows.append(
                f'<div>{html.escape(j)} is <b><span class="mt-distance" data-joint="{html.escape(j)}">'
                f'{degrees(now, 3)}</span> {units}</b> from {html.escape(self.reference)} joint here '
                f'(mean over the trial <span class="mt-distance-mean" data-joint="{html.escape(j)}">'
                f'{degrees(mean, 3)}</span> {units})</div>')
        self.distance_readout.value = ('<div class="mt-distance-readout" style="font-family:monospace">'
                                       + "".join(rows) + "</div>")

    # --- the same paths from Python ----------------------------------------------------------
    def set_param(self, name, value):
        """Set parameter ``name`` as if its slider were moved there (re-runs the script).

        Parameters
        ----------
        name : str
            A ``param`` of the script.
        value : float

        Raises
        ------
        KeyError
            When the script has no such parameter.
        Exception
            Whatever the run raised (the scene keeps the last good state).
        """
        if name not in self.sliders.sliders:
            raise KeyError(f"the script has no parameter {name!r}; "
                           f"it has {', '.join(self.sliders.sliders) or 'none'}")
        self.sliders.set(name, value)
        if self.last_error is not None:
            raise self.last_error

    def set_frame(self, frame):
        """Show frame ``frame`` (0-based), as if the scrubber were moved there."""
        frame = int(np.clip(frame, 0, max(self.n_frames - 1, 0)))
        if self.scrubber.value == frame:
            self._frame_changed(frame)
        else:
            self.scrubber.value = frame

    def step_to(self, k):
        """Show the state after the first ``k`` commands (k = number of commands: all)."""
        k = int(np.clip(k, 0, len(self.commands)))
        if self.stepper.value == k:
            self._step_changed(k)
        else:
            self.stepper.value = k

    def static(self, frame=None, **kwargs):
        """A matplotlib figure of the current state (for printing and saved outputs).

        Parameters
        ----------
        frame : int, optional
            Default: the current frame.
        **kwargs
            Passed to :func:`mocaptutor.widgets.static.plot_frame`.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from .static import plot_frame

        return plot_frame(self.data, self.frame if frame is None else frame, **kwargs)

    def widget_count(self) -> int:
        """Number of live widget models in the kernel (all of them, not only the explorer's)."""
        from .controls import widget_count

        return widget_count()

    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)

    def __repr__(self):
        return (f"<Explorer {len(self.commands)} commands, {self.n_frames} frames, "
                f"params {self.params}>")
