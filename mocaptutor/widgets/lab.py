"""The script lab: write the processor's script and watch it run as you type.

Section 13.5.7 of the chapter puts the work of the method in devising the processing
procedure, and its speed in the cycle of correcting and re-running. The lab is that cycle:
an editor beside the explorer's 3D scene, command stepper, angle readout and angle plots.
Every edit (after 150 ms without a key) is parsed and run, and the view follows.

>>> perf = mt.synth.perform("walk", proportions="random", seed=12)          # doctest: +SKIP
>>> lab = mt.widgets.ScriptLab(perf.trial, truth=perf.truth)                # doctest: +SKIP
>>> lab.text = "units in\\nposition root RHIP LHIP .5"                       # doctest: +SKIP
>>> lab.result.names, lab.error                                             # doctest: +SKIP
(['root'], None)

What the student sees, and the same from Python:

- a text that does not parse or run shows its error (line, column, message, and "did you
  mean" for a misspelt marker) and the editor marks the line; the scene keeps the last
  script that ran: never a blank view, never a traceback (:attr:`ScriptLab.error`);
- lint warnings are listed and marked, and do not stop the run (:attr:`ScriptLab.warnings`);
- only the commands from the first changed line on are computed again (``previous=`` of
  :func:`mocaptutor.run`; :attr:`Result.recomputed` lists them);
- with ``truth=`` the true joints are faint tripods and a table gives each joint's error:
  distance in the trial's units and the angle between the frames in degrees.
"""
from __future__ import annotations

import html
import time

import numpy as np

from ..compare import joint_errors
from ..errors import MocaptutorError, ScriptError
from .editor import CodeEditor
from .explorer import Explorer
from .lab_scene import LabScene, truth_data
from .plots import AnglePlots

__all__ = ["ScriptLab"]


def _close(widget):
    """Close a widget and its layout (both are models in the kernel and the browser)."""
    layout = getattr(widget, "layout", None)
    widget.close()
    if layout is not None:
        layout.close()


class _LabExplorer(Explorer):
    """The explorer's pieces, shown for whatever script the lab ran last."""

    def __init__(self, lab, script, trial, truth, capacity, **kwargs):
        self._lab = lab
        self._truth_units = None

        def scene(data, **kw):
            kw.pop("names", None)
            self._truth_units = self.result.units
            tdata = truth_data(truth, self._truth_units, self.up) if truth is not None else None
            return LabScene(data, capacity=capacity, truth=tdata, **kw)

        self.scene_class = scene
        super().__init__(script, trial, truth=truth, **kwargs)
        self.plots_box = None

    def show(self, script, result):
        """Show ``result``, the run of ``script`` (the stepper goes to its end)."""
        self.script = script
        self.commands = list(script.commands)
        self.k = len(self.commands)
        self.result = result
        self.names = list(result.names)
        self.stepper.reset(self.commands, script.text)
        if self.truth is not None and result.units != self._truth_units:
            self._truth_units = result.units
            self.scene.truth = truth_data(self.truth, result.units, self.up)
        self._refresh_scene()
        self._update_readout()

    def show_plots(self, enabled):
        """The joints whose angles are shown (readout, and plots if ``enabled``); the plots
        are rebuilt when that set of joints changes."""
        t0 = time.perf_counter()
        joints = self._default_joints()
        # what the plots are drawn for: the joints, and each one's parent and sequence
        key = [(j, getattr(self.script.joint(j), "parent", None), self._sequence(j)) for j in joints]
        if key != getattr(self, "_plotted", None) or (enabled and self.plots is None and joints):
            self._plotted = key
            self.joints = joints
            self.sequences = {j: self._sequence(j) for j in joints}
            self._truth = self._truth_angles()
            image = self.plots.image if self.plots is not None else None
            self.plots = None
            if enabled and joints:
                angles, singular = self._angles()
                self.plots = AnglePlots(joints, self.time, angles, sequences=self.sequences,
                                        truth=self._truth, singular=singular, frame=self.frame)
                if image is not None:  # one image widget for every set of joints
                    _close(self.plots.image)
                    self.plots.image = image
                    self.plots.redraw()
            elif image is not None:
                _close(image)
            if self.plots_box is not None:
                self.plots_box.children = (self.plots.image,) if self.plots is not None else ()
            self._update_readout()
            self.timings["plots"] = time.perf_counter() - t0
        else:
            self._refresh_plots()

    def _default_joints(self):
        wanted = self._lab.plot_joints
        if wanted is None:
            return super()._default_joints()
        return [j for j in wanted if j in self.names]

    def _truth_angles(self):
        """The truth's angles as the script measures them: against the parent its ``joint``
        line names, else against the lab (as the student's own are)."""
        if self.truth is None:
            return None
        from ..angles import joint_angles

        out = {}
        have = set(getattr(self.truth, "names", []))
        for j in self.joints:
            if j not in have:
                continue
            decl = self.script.joint(j) if hasattr(self.script, "joint") else None
            parent = decl.parent if decl is not None and decl.parent in have else None
            R_parent = self.truth.orientation(parent) if parent else None
            out[j] = joint_angles(self.truth.orientation(j), self.sequences.get(j, "ZXY"), R_parent)[0]
        return out

    def _frame_changed(self, frame):
        super()._frame_changed(frame)
        self._lab._update_truth_readout()


class ScriptLab:
    """An editor whose script runs over a trial as it is typed (see the module text).

    Parameters
    ----------
    trial : Trial
    text : str
        The editor's first contents (run at once).
    truth : mocaptutor.synth.Truth, optional
        The performer's true joints: drawn as faint tripods, with a per-joint error table.
    params : dict of str to float, optional
        Values for the script's ``param`` lines (those the script does not declare are
        ignored, so one dict can serve every step of a lesson).
    width, height : int
        Size of the 3D view in pixels (the editor is as high).
    plots : bool
        Show angle plots of the script's joints (or of its first three markers).
    joints : list of str, optional
        Plot (and read out) these markers' angles, those of them the script makes.
    up : {"auto", "y", "z"}
        Lab axis drawn upwards (see :class:`~mocaptutor.widgets.Explorer`).
    capacity : int
        Most virtual markers the scene shows.
    run_kwargs : dict, optional
        Passed to :func:`mocaptutor.run` (e.g. ``singular="hold"``).
    debounce_ms : int
        Quiet time after a key before the text is run.
    labels : list of str, optional
        Captured markers whose names always show (e.g. the ones the lesson talks about).
        The names of the markers the script makes always show; the other captured markers'
        names show under the mouse, or all of them with the "all labels" toggle.

    Attributes
    ----------
    text : str
        The editor's contents; setting it runs at once.
    result : Result or None
        The last run without error.
    error : ScriptError or None
        Why the current text does not run (None when it does).
    warnings : list of Lint
        Lint warnings of the current text.
    editor : CodeEditor
    explorer : Explorer
        Scene, scrubber, stepper, angle readout and plots (``.scene``, ``.stepper``, ...).
    status : ipywidgets.HTML
        The error (class ``mt-error``), or what the last run did (``mt-ok``), and any
        singular reports (``mt-singular``).
    lint_view : ipywidgets.HTML
        The lint warnings (class ``mt-warnings``).
    truth_readout : ipywidgets.HTML
        Per-joint errors against the truth (class ``mt-truth-errors``).
    joint_errors : dict of str to JointError
        The errors behind that table, per frame, in the script's units (empty without a
        truth); the table shows distances in the trial's units.
    counters : dict of str to int
        ``edits``, ``runs`` (that worked), ``errors``.
    timings : dict of str to float
        Seconds of the last edit: ``parse`` (with lint), ``run``, ``scene``, ``readout``
        (angles and truth errors), ``plots``, ``total``.
    history : list of dict
        The timings of the last 1000 edits.
    widget : ipywidgets.VBox
    """

    def __init__(self, trial, text="", *, truth=None, params=None, width=560, height=440,
                 plots=True, joints=None, up="auto", capacity=64, run_kwargs=None, debounce_ms=150,
                 labels=None):
        import ipywidgets as widgets

        import mocaptutor as mt

        self._mt = mt
        self.trial = trial
        self.truth = truth
        self.params = {k: float(v) for k, v in dict(params or {}).items()}
        self.run_kwargs = dict(run_kwargs or {})
        self.source = "<lab>"
        self.plots_enabled = bool(plots)
        self.plot_joints = list(joints) if joints is not None else None
        self.result = None
        self.error = None
        self.warnings = []
        self.joint_errors = {}
        self.counters = {"edits": 0, "runs": 0, "errors": 0}
        self.timings = dict.fromkeys(("parse", "run", "scene", "readout", "plots", "total"), 0.0)
        self.history = []

        empty = mt.parse_script("", source=self.source)
        self.explorer = _LabExplorer(self, empty, trial, truth, capacity, width=width,
                                     height=height, plots=False, up=up, labels=list(labels or []))
        self.result = None  # the explorer's empty run is not the student's
        ex = self.explorer
        self.editor = CodeEditor(text=str(text), debounce_ms=int(debounce_ms), height=f"{int(height)}px")
        self.status = widgets.HTML()
        self.lint_view = widgets.HTML()
        self.truth_readout = widgets.HTML()
        ex.plots_box = widgets.VBox()
        under = [ex.scene.renderer, ex.scrubber.widget] + ([ex.label_toggle] if ex.label_toggle else [])
        left = widgets.VBox(under,
                            layout=widgets.Layout(flex="0 0 auto", width=f"{int(width) + 8}px"))
        right = widgets.VBox([self.editor, self.status, self.lint_view],
                             layout=widgets.Layout(flex="1 1 auto", margin="0 0 0 8px",
                                                   min_width="320px"))
        self.widget = widgets.VBox([widgets.HBox([left, right]), ex.stepper.widget,
                                    ex.readout, self.truth_readout, ex.plots_box])
        self.widget.add_class("mt-script-lab")
        self.editor.observe(self._typed, names="text")
        ex.stepper.slider.observe(self._stepped, names="value")
        self._edit(str(text))

    # --- the Python API -------------------------------------------------------------------
    @property
    def text(self) -> str:
        """The script in the editor; setting it runs it at once."""
        return self.editor.text

    @text.setter
    def text(self, value):
        value = str(value)
        if value == self.editor.text:
            self._edit(value)
        else:
            self.editor.text = value  # the observer runs it

    @property
    def scene(self):
        """The 3D view (a :class:`~mocaptutor.widgets.lab_scene.LabScene`)."""
        return self.explorer.scene

    def set_frame(self, frame):
        """Show frame ``frame`` (0-based), as the scrubber does."""
        self.explorer.set_frame(frame)

    # --- one edit -----------------------------------------------------------------------
    def _stepped(self, change):
        """The stepper stopped after command k: mark its line in the editor (none at the end)."""
        st = self.explorer.stepper
        k = int(change["new"])
        self.editor.step_line = (st.line_of(k) or 0) if k < len(st.commands) else 0

    def _typed(self, change):
        self._edit(change["new"])

    def _edit(self, text):
        from ..script.lint import lint

        mt = self._mt
        t0 = time.perf_counter()
        self.counters["edits"] += 1
        for k in self.timings:
            self.timings[k] = 0.0
        try:
            script = mt.parse_script(text, source=self.source)
        except ScriptError as exc:
            self.timings["parse"] = time.perf_counter() - t0
            self._failed(exc, t0)
            return
        self.warnings = [w for w in lint(script) if w.severity != "error"]
        self.timings["parse"] = time.perf_counter() - t0
        t1 = time.perf_counter()
        params = {k: v for k, v in self.params.items() if k in script.param_defs}
        try:
            result = mt.run(script, self.trial, params=params, previous=self.result, **self.run_kwargs)
        except MocaptutorError as exc:
            self.timings["run"] = time.perf_counter() - t1
            self._failed(exc, t0)
            return
        except Exception as exc:  # noqa: BLE001 - shown, never raised at a student typing
            self.timings["run"] = time.perf_counter() - t1
            self._failed(ScriptError(f"{type(exc).__name__}: {exc}", source=self.source), t0)
            return
        self.timings["run"] = time.perf_counter() - t1
        ex = self.explorer
        try:
            ex.show(script, result)
        except Exception as exc:  # noqa: BLE001 - the view could not show it: say so, keep the last
            if self.result is not None:
                ex.show(self.result.script, self.result)
            self._failed(ScriptError(f"cannot show this run: {type(exc).__name__}: {exc}",
                                     source=self.source), t0)
            return
        self.result, self.error = result, None
        self.counters["runs"] += 1
        self.timings["scene"] = ex.timings["scene"]
        t1 = time.perf_counter()
        self.joint_errors = joint_errors(result, self.truth) if self.truth is not None else {}
        self._update_truth_readout()
        self.timings["readout"] = ex.timings["readout"] + time.perf_counter() - t1
        t1 = time.perf_counter()
        ex.show_plots(self.plots_enabled)
        self.timings["plots"] = time.perf_counter() - t1
        self._show_status(script, result)
        self._record(t0)

    def _failed(self, exc, t0):
        self.error = exc
        self.counters["errors"] += 1
        line = int(getattr(exc, "line", 0) or 0)
        col = int(getattr(exc, "column", 0) or 0)
        where = f"line {line}, column {col}: " if line else ""
        msg = getattr(exc, "message", None) or str(exc)
        kept = ("the scene shows the last script that ran" if self.result is not None
                else "nothing has run yet")
        self.status.value = (f'<div class="mt-error" data-line="{line}" data-column="{col}" '
                             f'style="color:#a00000; font-family:monospace; white-space:pre-wrap">'
                             f'{html.escape(where + msg)}</div>'
                             f'<div style="color:#777; font-size:smaller">({kept})</div>')
        self.editor.error_line = line
        self._show_warnings()
        self._record(t0)

    def _show_status(self, script, result):
        n = len(script.commands)
        done = len(getattr(result, "recomputed", []) or [])
        rows = [f'<div class="mt-ok" style="color:#1a6b1a; font-family:monospace">ran {n} command'
                f'{"s" if n != 1 else ""} ({done} computed, {n - done} re-used)</div>']
        for rep in result.reports:
            rows.append(f'<div class="mt-singular" style="color:#a05a00; font-family:monospace; '
                        f'white-space:pre-wrap">{html.escape(str(rep))}</div>')
        self.status.value = "".join(rows)
        self.editor.error_line = 0
        self._show_warnings()

    def _show_warnings(self):
        self.editor.warning_lines = sorted({int(w.line) for w in self.warnings if w.line})
        items = "".join(f"<li>line {w.line}: {html.escape(w.message)}</li>" for w in self.warnings)
        self.lint_view.value = (f'<ul class="mt-warnings" style="color:#8a6d00; margin:2px 0; '
                                f'font-size:smaller">{items}</ul>') if items else ""

    def _update_truth_readout(self):
        if not self.joint_errors:
            self.truth_readout.value = ""
            return
        from ..trial import unit_scale

        i = self.explorer.frame
        units = self.trial.units or self.result.units
        scale = unit_scale(self.result.units, units) if self.result.units and units else 1.0
        units = html.escape(str(units or ""))
        rows = []
        with np.errstate(invalid="ignore"):
            for name, e in self.joint_errors.items():
                e = type(e)(e.position * scale, e.angle)   # in the trial's units
                rms_p = np.sqrt(np.nanmean(e.position ** 2)) if np.isfinite(e.position).any() else np.nan
                rms_a = np.sqrt(np.nanmean(e.angle ** 2)) if np.isfinite(e.angle).any() else np.nan
                rows.append(
                    f'<tr class="mt-truth-row" data-joint="{html.escape(name)}"><td><b>{html.escape(name)}</b></td>'
                    f'<td style="text-align:right">{e.position[i]:.2f}</td>'
                    f'<td style="text-align:right">{e.angle[i]:.1f}</td>'
                    f'<td style="text-align:right">{rms_p:.2f}</td>'
                    f'<td style="text-align:right">{rms_a:.1f}</td></tr>')
        self.truth_readout.value = (
            '<table class="mt-truth-errors" style="font-family:monospace">'
            f'<caption style="text-align:left">your joints against the true ones (frame {i}; '
            'RMS over the trial)</caption>'
            f'<tr><th></th><th>distance ({units})</th><th>angle (°)</th><th>RMS ({units})</th>'
            f'<th>RMS (°)</th></tr>{"".join(rows)}</table>')

    def _record(self, t0):
        self.timings["total"] = time.perf_counter() - t0
        self.history.append(dict(self.timings))
        del self.history[:-1000]

    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)

    def __repr__(self):
        state = "error" if self.error is not None else "ok"
        n = len(self.result.names) if self.result is not None else 0
        return f"<ScriptLab {len(self.text.splitlines())} lines, {n} markers, {state}>"
