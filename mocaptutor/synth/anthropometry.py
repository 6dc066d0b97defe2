"""Performers of every size: body dimensions drawn within human ranges.

A random performer (``perform(..., proportions="random", seed=N)``) is drawn in two steps:

1. **Stature** ``H`` uniformly in :data:`STATURE_RANGE_CM` = 152 to 187 cm. The bounds are
   the 5th percentile of women and the 95th percentile of men in the 2012 US Army
   anthropometric survey, ANSUR II (Gordon et al., 2014, *2012 Anthropometric Survey of
   U.S. Army Personnel: Methods and Summary Statistics*, Natick/TR-15/007): stature mean
   162.9 cm (SD 6.4) for women and 175.6 cm (SD 6.9) for men, percentiles as
   mean -/+ 1.645 SD.
2. **Each dimension** as a fraction of stature (:data:`FRACTIONS`) times a personal factor
   drawn uniformly in ``1 -/+`` :data:`SCATTER` (5 %), independently per dimension, so that
   no two performers share proportions either. Dimensions are rounded to 0.01 in (a
   tape measure's precision, and numbers a student can type).

The fractions are the segment lengths of Winter's anthropometric table (D. A. Winter,
*Biomechanics and Motor Control of Human Movement*, 4th ed., Wiley 2009, Figure 4.1 and
Table 4.1, after Drillis and Contini): hip (greater trochanter) height 0.530 H, knee
0.285 H, ankle 0.039 H, shoulder 0.818 H; upper arm 0.186 H, forearm 0.146 H, hand
0.108 H, foot length 0.152 H, hip width 0.191 H, shoulder width 0.259 H. Where the
skeleton's joints split a segment that Winter gives whole, the split follows the book's
performer (:data:`~mocaptutor.synth.body.DEFAULT_DIMENSIONS`), and that is said below.

===============  ===========================================================  ========
dimension        from Winter's table                                          fraction
===============  ===========================================================  ========
thigh            hip height - knee height: 0.530 - 0.285                      0.245
shin             knee height - ankle height: 0.285 - 0.039                    0.246
hip_width        half the hip width 0.191                                     0.0955
foot             ankle to toe joint: two thirds of the foot length 0.152      0.1013
lumbar           hip to shoulder 0.288, split 4 : 14 as the book's performer  0.0640
shoulder_height  the remaining 14/18 of hip to shoulder                       0.2240
torso            spine to neck base, 16/14 of shoulder_height (book's ratio)  0.2560
head             neck base to the top: 1 - 0.530 - lumbar - torso             0.1500
shoulder_width   half the shoulder width 0.259                                0.1295
upper_arm        upper arm                                                    0.186
forearm          forearm                                                      0.146
hand             wrist to knuckles: 0.6 of the hand length 0.108              0.0648
===============  ===========================================================  ========

**Marker placement** varies too, so that no right answer is a number printed in the book.
The lateral offsets of the hip, knee and ankle markers from their joints
(``hip_marker``, ``knee_offset``, ``ankle_offset``; the book's 2 in for its 150 cm
performer) scale with stature within +/- 10 % (:data:`OFFSET_SCATTER`): a marker sits on
the skin over a bony landmark, half a joint's breadth out, and breadths scale with size.
The three share one factor, so they stay equal: the planar-leg estimate of section 13.5.2
assumes the hip, knee and ankle markers stand equally far out of the plane of the joints.
``root_tilt``, the angle of the lower-back marker above the back direction (the book's
45 degrees), is drawn in :data:`ROOT_TILT_RANGE` = 35 to 55 degrees, a marker placed a
little higher or lower on the sacrum. These two spreads are this package's choice, not
survey figures.

Every random dimension therefore lies in
``[fraction * 152 cm * 0.95, fraction * 187 cm * 1.05]`` (:func:`ranges`, inches). By
these fractions the book's performer (thigh 15 in, shin 14 in) is about 150 cm tall.

>>> from mocaptutor.synth.anthropometry import random_dimensions, ranges
>>> d = random_dimensions(7)
>>> lo, hi = ranges()["thigh"]
>>> bool(lo <= d["thigh"] <= hi), d == random_dimensions(7)
(True, True)
"""
from __future__ import annotations

import numpy as np

__all__ = ["STATURE_RANGE_CM", "SCATTER", "FRACTIONS", "BOOK_STATURE_CM", "OFFSET_SCATTER",
           "ROOT_TILT_RANGE", "random_dimensions", "random_performer", "ranges", "offset_ranges"]

#: Stature range, cm: ANSUR II 5th percentile women to 95th percentile men (see module text).
STATURE_RANGE_CM = (152.0, 187.0)
#: Personal scatter of each dimension around its fraction of stature (+/- 5 %).
SCATTER = 0.05

#: Stature of the book's performer by Winter's fractions: (15 + 14) in / (0.245 + 0.246).
BOOK_STATURE_CM = 29.0 / 0.491 * 2.54
#: Scatter of the lateral marker offsets around the book's, scaled with stature (+/- 10 %).
OFFSET_SCATTER = 0.10
#: Range of the lower-back marker's angle above the back direction, degrees.
ROOT_TILT_RANGE = (35.0, 55.0)
#: The book's lateral marker offsets, inches (13.5.2: ``move rknee -2 0 0`` and the like).
_BOOK_OFFSETS = {"hip_marker": 2.0, "knee_offset": 2.0, "ankle_offset": 2.0}

_LUMBAR = 0.288 * 4.0 / 18.0
_SHOULDER_HEIGHT = 0.288 * 14.0 / 18.0
_TORSO = _SHOULDER_HEIGHT * 16.0 / 14.0

#: Body dimension -> fraction of stature (Winter 2009, Fig. 4.1; see the table above).
FRACTIONS = {
    "hip_width": 0.191 / 2.0,
    "thigh": 0.530 - 0.285,
    "shin": 0.285 - 0.039,
    "foot": 0.152 * 2.0 / 3.0,
    "lumbar": _LUMBAR,
    "torso": _TORSO,
    "shoulder_width": 0.259 / 2.0,
    "shoulder_height": _SHOULDER_HEIGHT,
    "upper_arm": 0.186,
    "forearm": 0.146,
    "hand": 0.108 * 0.6,
    "head": 1.0 - 0.530 - _LUMBAR - _TORSO,
}


def _inches(cm: float) -> float:
    return cm / 2.54


def ranges() -> dict:
    """The range of every random dimension, inches.

    Returns
    -------
    dict of str to (float, float)
        ``(low, high)``: fraction x shortest stature x (1 - scatter) to
        fraction x tallest stature x (1 + scatter), rounded to 0.01 in as the dimensions are.
    """
    lo, hi = (_inches(c) for c in STATURE_RANGE_CM)
    return {k: (round(f * lo * (1 - SCATTER), 2), round(f * hi * (1 + SCATTER), 2))
            for k, f in FRACTIONS.items()}


def offset_ranges() -> dict:
    """The range of every random marker offset: inches, and degrees for ``root_tilt``."""
    lo, hi = (c / BOOK_STATURE_CM for c in STATURE_RANGE_CM)
    out = {k: (round(v * lo * (1 - OFFSET_SCATTER), 2), round(v * hi * (1 + OFFSET_SCATTER), 2))
           for k, v in _BOOK_OFFSETS.items()}
    out["root_tilt"] = ROOT_TILT_RANGE
    return out


def random_performer(seed):
    """Body dimensions and marker offsets of a random performer.

    Parameters
    ----------
    seed : int or numpy.random.SeedSequence or numpy.random.Generator

    Returns
    -------
    dimensions : dict of str to float
        As :func:`random_dimensions` gives for the same seed (inches).
    offsets : dict of str to float
        ``hip_marker``, ``knee_offset``, ``ankle_offset`` (inches, 0.01) and ``root_tilt``
        (degrees, 0.1); the other marker offsets stay the book's.
    """
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    H_cm = rng.uniform(*STATURE_RANGE_CM)
    dims = _dimensions(rng, H_cm)
    s = H_cm / BOOK_STATURE_CM
    # one factor for all three: the markers stand equally far out of the plane of the leg's
    # joints, as the planar-leg estimate of 13.5.2 assumes (unequal offsets tilt the plane)
    f = rng.uniform(1 - OFFSET_SCATTER, 1 + OFFSET_SCATTER)
    offsets = {k: round(float(v * s * f), 2) for k, v in _BOOK_OFFSETS.items()}
    offsets["root_tilt"] = round(float(rng.uniform(*ROOT_TILT_RANGE)), 1)
    return dims, offsets


def _dimensions(rng, H_cm):
    H = _inches(H_cm)
    factors = rng.uniform(1 - SCATTER, 1 + SCATTER, size=len(FRACTIONS))
    return {k: round(float(f * H * s), 2) for (k, f), s in zip(FRACTIONS.items(), factors)}


def random_dimensions(seed) -> dict:
    """Body dimensions of a random performer, inches.

    Parameters
    ----------
    seed : int or numpy.random.SeedSequence or numpy.random.Generator
        The same seed always gives the same performer.

    Returns
    -------
    dict of str to float
        The keys of :data:`~mocaptutor.synth.body.DEFAULT_DIMENSIONS`.
    """
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    return _dimensions(rng, rng.uniform(*STATURE_RANGE_CM))
