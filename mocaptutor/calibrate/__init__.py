"""Finding a script's parameters (section 13.5.6).

The numbers in a script (bone lengths, joint-centre offsets from markers, rotational
offsets between marker frames and joint frames) belong to one performer and one
marker placement. Section 13.5.6 of the chapter says they cannot simply be measured
on the body, and suggests three ways to find them, all here:

1. **A known pose** (:func:`fit_pose`). Capture the performer in a pose whose joint
   angles are known (all zero, or a calibration pose), and adjust the parameters until
   the processed angles match it. The chapter describes this as manual slider work;
   :func:`fit_pose` does it by least squares and also says what the pose *cannot*
   tell (parameters with no effect on any angle) and how much an error in the pose
   itself (nobody holds exactly 12 degrees at the elbow) moves each fitted value.
2. **Self-calibration from motion**, using known details of unknown motions:

   - :func:`estimate_lengths`: bone lengths as robust statistics over time of the
     distances between pass-1 joint estimates (pass 1 places joints from markers and
     uses no bone length), written back as the pass-2 length parameters;
   - :func:`functional_centre`: best-fit centres of rotation of a distal segment's
     markers seen from the proximal segment (a sphere fit, and the symmetric SCoRE
     method of Ehrig et al. 2006, J Biomech 39:2798), turned into the script's
     offset parameters by :func:`centre_params`;
   - :func:`find_problems`: impossible situations (a foot below the floor, a bone
     whose pass-1 length jumps), each with the parameter most likely at fault;
   - :func:`self_calibrate` runs the first two and returns parameters for ``mt.run``.
3. **Sensitivity** (:func:`sensitivity`, :func:`sensitivity_table`): how much each
   joint angle changes per unit change of a parameter, so one can see which numbers
   matter for which angle.

Fits use :func:`scipy.optimize.least_squares` (bounds, robust losses, and a Jacobian
supplied here by central differences that reuse the unchanged part of a run through
``mt.run(..., previous=...)``). :func:`fitted_script` and :func:`write_fitted_script`
put fitted values back into a script's ``param`` lines.

Modules
-------
One idea each, in the order of section 13.5.6:

- :mod:`.pose`: :func:`fit_pose`, :class:`PoseFit` (route 1, the calibration pose);
- :mod:`.lengths`: :func:`length_params`, :func:`estimate_lengths` (route 2, bone lengths);
- :mod:`.centres`: :func:`segment_frames`, :func:`sphere_fit`, :func:`score_fit`,
  :func:`functional_centre`, :func:`offset_params`, :func:`centre_params` (route 2,
  functional joint centres);
- :mod:`.problems`: :func:`find_problems` (route 2, impossible situations);
- :mod:`.selfcal`: :func:`self_calibrate` (route 2 as one step: centres, then lengths);
- :mod:`.sensitivities`: :func:`sensitivity`, :func:`sensitivity_table` (route 3);
- :mod:`.scripts`: :func:`fitted_script`, :func:`write_fitted_script` (values back into a script);
- :mod:`._common`: helpers the others share.

Everything public is imported here: ``from mocaptutor import calibrate; calibrate.fit_pose(...)``.

Example
-------
>>> import mocaptutor as mt
>>> from mocaptutor import calibrate, synth
>>> script = mt.load_script("data/scripts/full_body.mcs")      # doctest: +SKIP
>>> cal = synth.perform("calibration", seconds=0.25, rate=60)   # doctest: +SKIP
>>> fit = calibrate.fit_pose(script, cal.trial, cal.truth, free=["root_tilt", "upper_arm"],
...                          start={"root_tilt": 36, "upper_arm": 13.2})   # doctest: +SKIP
>>> print(fit)                                                  # doctest: +SKIP
"""
from ._common import MAD_TO_SD, vec  # noqa: F401  (constant; vec is also used by calibrate_cli)
from .centres import (FunctionalCentre, centre_params, functional_centre, offset_params, score_fit,
                      segment_frames, sphere_fit)
from .lengths import LengthEstimate, LengthParam, estimate_lengths, length_params
from .pose import SINGULAR_PENALTY, PoseFit, fit_pose  # noqa: F401  (SINGULAR_PENALTY: a documented constant)
from .problems import FOOT_WORDS, Problem, find_problems  # noqa: F401  (FOOT_WORDS: likewise)
from .scripts import fitted_script, write_fitted_script
from .selfcal import SelfCalibration, self_calibrate
from .sensitivities import Sensitivity, sensitivity, sensitivity_table

__all__ = [
    "fit_pose", "PoseFit",
    "sensitivity", "sensitivity_table", "Sensitivity",
    "length_params", "LengthParam", "estimate_lengths", "LengthEstimate",
    "sphere_fit", "score_fit", "segment_frames", "functional_centre", "FunctionalCentre",
    "offset_params", "centre_params",
    "find_problems", "Problem",
    "self_calibrate", "SelfCalibration",
    "fitted_script", "write_fitted_script",
]
