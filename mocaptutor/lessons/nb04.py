"""Notebook 04, the knee (section 13.5.2): the planar-leg assumption, the script and the checkers.

- :data:`KNEE_SCRIPT`: root, right hip and the pass-1 knee, with the chapter's -2 named
  ``knee_shift``.
- :func:`draw_leg_plane`: shade the plane of RHIP, RKNE and RANK in a figure made by
  :func:`mocaptutor.widgets.plot_frame`.
- :func:`knee_error`, :func:`check_knee_shift`, :func:`check_lateral_axis`.
"""
from __future__ import annotations

import numpy as np

from .nb02 import calibration, run_on_calibration
from .nb00 import axis_vector
from . import best_offset, check_offset, checker, correct, joint_error, notebook_script, wrong, OFFSET_TOL
from .answers import expects
from .labwork import StepLab

__all__ = ["KNEE_SCRIPT", "calibration", "LEG_MARKERS", "draw_leg_plane", "knee_error", "check_knee_shift",
           "check_lateral_axis"]

#: The script, as notebook 04_the_knee shows it (the one copy).
KNEE_SCRIPT = notebook_script("04_the_knee")

#: The three markers whose plane stands in for the plane of the leg.
LEG_MARKERS = ("RHIP", "RKNE", "RANK")


def draw_leg_plane(fig, trial, frame=0, markers=LEG_MARKERS, color="#f0a030", alpha=0.35):
    """Shade the triangle of ``markers`` at ``frame`` in the 3D axes of ``fig`` (from ``plot_frame``).

    Returns the figure.
    """
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from ..widgets.static import lab_to_mpl

    ax = fig.axes[0]
    pts = np.array([trial.markers[m][frame] for m in markers], dtype=float)
    tri = lab_to_mpl(pts)
    ax.add_collection3d(Poly3DCollection([tri], facecolors=color, edgecolors=color, alpha=alpha))
    return fig


def knee_error(result, truth) -> np.ndarray:
    """Distance of the script's ``rknee`` from the true knee joint in each frame, shape (F,)."""
    return joint_error(result, truth, "rknee")


def best_knee_shift(student=None) -> float:
    """The ``knee_shift`` that puts ``rknee`` closest to ``student``'s true knee joint, inches."""
    return best_offset(KNEE_SCRIPT, "knee_shift", "rknee", student)


@expects(best_knee_shift, tol=OFFSET_TOL)
def check_knee_shift(value, student=None):
    """Exercise 1: the ``knee_shift`` that puts ``rknee`` on the true knee joint (calibration pose)."""
    return check_offset(value, KNEE_SCRIPT, "knee_shift", "rknee", "knee",
                        "the knee marker is on the outside of the knee; mind the sign.", student)


@expects(lambda: "x+", choice=True)
@checker(axis_vector, "answer with an axis token of rknee's own frame, e.g. 'z-'.",
         "{answer} is not an axis token (x+ x- y+ y- z+ z-).")
def check_lateral_axis(v):
    """Exercise 2: which signed axis of ``rknee`` points out of the leg plane to the performer's right?"""
    r = run_on_calibration(KNEE_SCRIPT)
    right = r.orientation("root")[:, :, 0]                 # the pelvis's right, in the lab
    knee_axes = r.orientation("rknee") @ v                 # that axis of rknee, in the lab
    if np.nanmin(np.sum(knee_axes * right, axis=1)) > 0.9:
        return correct("rknee's +x is normal to the leg plane and points outwards, so a "
                       "negative knee_shift steps inwards, from the marker to the joint.")
    if np.nanmax(np.sum(knee_axes * right, axis=1)) < -0.9:
        return wrong("that axis is normal to the leg plane but points to the performer's left.")
    return wrong("that axis lies (nearly) in the leg plane; the normal is the one not named in the orient.")


# --- the lab exercise: write the knee's three lines --------------------------------------------
_LAB = StepLab(KNEE_SCRIPT, "position rknee",
               "position rknee RKNE RANK 0\norient rknee RANK Y- RHIP Z+\nmove rknee {value:.2f} 0 0\n",
               "knee_shift", "rknee", "knee", best_knee_shift,
               "start at the knee marker, give rknee a frame whose x is normal to the "
               "leg plane, and step along x to the joint.", "04")

lab_start, lab_solution, check_lab = _LAB.functions(__name__)
