"""Interactive views of the motion processor for JupyterLab and Notebook.

One call builds the whole explorer::

    import mocaptutor as mt
    from mocaptutor import widgets
    ex = widgets.Explorer(script, trial, truth=truth)
    ex                                   # scene, scrubber, stepper, sliders, plots

The pieces can be used alone as well:

- :func:`scene` / :class:`Scene`: pythreejs view (markers, RGB tripods, bones, floor);
- :func:`angle_plots` / :class:`AnglePlots`: joint angles over time, singular frames shaded;
- :func:`plot_frame` / :func:`plot_frames`: static matplotlib 3D figures (for
  printing and for outputs saved in a notebook);
- :class:`FrameScrubber`, :class:`CommandStepper`, :class:`ParamSliders`;
- :class:`ScriptLab`: an editor (:class:`~mocaptutor.widgets.editor.CodeEditor`) whose
  script runs as it is typed, beside the explorer's pieces.

Only ipywidgets and pythreejs (both installed with mocaptutor) are needed in the
browser; the plots are PNG images rendered by matplotlib's Agg backend.
"""
from .controls import CommandStepper, FrameScrubber, ParamSliders, ScriptView, widget_count
from .data import MotionData
from .explorer import Explorer
from .lab import ScriptLab
from .plots import AnglePlots, BandedPNG, runs
from .scene import Scene
from .static import plot_frame, plot_frames

__all__ = [
    "Explorer", "ScriptLab", "Scene", "AnglePlots", "FrameScrubber", "CommandStepper", "ParamSliders",
    "ScriptView", "MotionData", "BandedPNG", "plot_frame", "plot_frames", "scene", "angle_plots",
    "runs",
    "widget_count",
]


def scene(result, frame=0, up="auto", **kwargs):
    """A scene of a processor result with a frame scrubber under it.

    Parameters
    ----------
    result : Result or MotionData
    frame : int
    up : {"auto", "y", "z"}
        Lab axis drawn upwards (see :class:`Explorer`).
    **kwargs
        Passed to :class:`Scene` (``width``, ``height``, ``labels``, ...).

    Returns
    -------
    ipywidgets.VBox
        The canvas and the scrubber; ``.scene`` holds the :class:`Scene`.
    """
    import ipywidgets as w

    data = result if isinstance(result, MotionData) else MotionData.from_result(result)
    if up == "auto":
        up = getattr(getattr(result, "trial", None), "up", None) or "auto"
    data = data.to_display(up)
    sc = Scene(data, frame=frame, **kwargs)
    scrub = FrameScrubber(data.n_frames, data.rate, frame=frame, on_change=sc.set_frame)
    box = w.VBox([sc.renderer, scrub.widget])
    box.scene, box.scrubber = sc, scrub
    return box


def angle_plots(result, joints=None, truth=None, **kwargs):
    """Plots of joint angles of a result (a static :class:`AnglePlots`).

    Parameters
    ----------
    result : Result
    joints : list of str, optional
        Default: every joint of the script (or the first three virtual markers).
    truth : object with ``.angles(joint)``, optional
    **kwargs
        Passed to :class:`AnglePlots`.

    Returns
    -------
    AnglePlots
        Displays as an image; ``.figure`` is the matplotlib Figure.
    """
    from .data import angle_axes, joint_names

    script = result.script
    names = list(joints) if joints is not None else (
        [j for j in joint_names(script.joints) if j in result.names] or list(result.names)[:3])
    angles, singular, tr = {}, {}, {}
    for j in names:
        angles[j] = result.angles(j)
        try:
            singular[j] = result.angle_singular(j)
        except (AttributeError, KeyError, ValueError):
            singular[j] = result.singular(j)
        if truth is not None:
            try:
                tr[j] = truth.angles(j)
            except (KeyError, ValueError, AttributeError):
                pass
    axes = {j: angle_axes(script, j) for j in names}
    kwargs.setdefault("labels", {j: labels for j, (_, labels) in axes.items()})
    return AnglePlots(names, result.time, angles, sequences={j: a[0] for j, a in axes.items()},
                      truth=tr or None, singular=singular, **kwargs)
