"""A small hand-made trial for the widget tests: one right leg, in inches.

The leg swings (hip flexion) and bends at the knee; half of every cycle the
knee is straight, so RHIP, RKNE and RANK are collinear and the knee's pass-1
``orient`` is singular (the chapter's own example, section 13.5.3).
"""
import numpy as np

import mocaptutor as mt

LEG_SCRIPT = """\
# the chapter's leg (section 13.5), with its numbers as parameters
units in
param hip_width 6
param knee_offset 2
param thigh 15
param shank 14
param tilt 45
singular flag tol=0.01

pass 1
position root RHIP LHIP .5
orient root RHIP x+ LBAK z+
rotate root x+ tilt
position rhips root RHIP 0
move rhips hip_width 0 0
position rknee RKNE RANK 0
orient rknee RANK Y- RHIP Z+
move rknee (-knee_offset) 0 0
position rankle RANK RKNE 0
orient rankle RKNE Y+ RHIP Z+
move rankle (-knee_offset) 0 0

pass 2
orient rhips rknee Y- rankle Z+
position rknee rhips rknee 0
move rknee 0 (-thigh) 0
orient rknee rankle Y- rhips Z-
position rankle rknee rankle 0
move rankle 0 (-shank) 0

joint root
joint rhips root ZXY
joint rknee rhips ZXY
joint rankle rknee ZXY
"""


def leg_trial(n_frames=240, rate=120.0):
    """Marker positions of a swinging, bending right leg.

    Parameters
    ----------
    n_frames : int
    rate : float
        Frames per second.

    Returns
    -------
    mocaptutor.Trial
        Markers RHIP, LHIP, LBAK, RKNE, RANK in inches (performer faces -Z).
    """
    t = np.arange(n_frames) / rate
    w = 2 * np.pi * 0.5
    hip = np.radians(20 * np.sin(w * t + 0.5))             # flexion: thigh swings forward (-Z)
    knee = np.radians(55 * np.maximum(0.0, np.sin(w * t)))  # 0 = straight leg (singular)
    pelvis = np.c_[0.5 * np.sin(w * t), 36 + 0.3 * np.cos(2 * w * t), -3 * np.sin(w * t)]
    hjc = pelvis + [6.0, 0.0, 0.0]
    thigh = np.c_[np.zeros_like(t), -np.cos(hip), -np.sin(hip)]
    shank = np.c_[np.zeros_like(t), -np.cos(hip - knee), -np.sin(hip - knee)]
    kjc = hjc + 15 * thigh
    ajc = kjc + 14 * shank
    lateral = np.array([2.0, 0.0, 0.0])
    markers = {
        "RHIP": hjc + lateral,
        "LHIP": pelvis + [-8.0, 0.0, 0.0],
        "LBAK": pelvis + [-3.0, 2.0, 3.0],
        "RKNE": kjc + lateral,
        "RANK": ajc + lateral,
    }
    return mt.Trial.from_arrays(markers, rate=rate, units="in")


def leg_script():
    """The parsed leg script."""
    return mt.parse_script(LEG_SCRIPT, source="leg.mcs")
