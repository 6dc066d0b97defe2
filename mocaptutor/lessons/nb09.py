"""Notebook 09, finding the parameters (section 13.5.6): the trials, the wrong start and the checkers."""
from __future__ import annotations

from functools import lru_cache
import numpy as np

from ..angles import angle_difference

from ..paths import script_path
from . import as_dict, checker, correct, hint, wrong
from .answers import expects

#: The parameters the notebook starts off (none is right for any student's performer).
START = {"root_tilt": 35.0, "knee_offset": 3.0, "ankle_offset": 1.2, "hip_width": 5.0}

#: The joints whose angles are matched against the known pose.
JOINTS = ["root", "rhips", "rknee", "rankle", "lhips", "lknee", "lankle"]


@lru_cache(maxsize=1)
def full_body():
    """data/scripts/full_body.mcs, parsed."""
    import mocaptutor as mt

    return mt.load_script(script_path("full_body.mcs"))


def calibration(student=None):
    """``student``'s performer holding the calibration pose (:mod:`mocaptutor.lessons.performers`):
    its own proportions and marker placement, 1 s at 30 Hz, no noise."""
    from .nb02 import calibration as _calibration

    return _calibration(student)


@lru_cache(maxsize=1)
def walk():
    """A walk (2.2 s at 60 Hz, 1 mm noise, 8 mm soft-tissue artefact) for the statistics."""
    from mocaptutor import synth

    return synth.perform("walk", seconds=2.2, rate=60.0, noise_mm=1.0, tissue_mm=8.0, seed=4)


def measured(student=None) -> dict:
    """``student``'s body dimensions under the script's parameter names (bone lengths, widths),
    as if measured: every parameter of full_body.mcs the truth knows, except :data:`START`'s."""
    cal = calibration(student)
    return {k: float(cal.truth.params[k]) for k in full_body().params
            if k in cal.truth.params and k not in START}


def values(params, student=None) -> dict:
    """:func:`measured` with ``params`` on top: what the script runs with."""
    return {**measured(student), **dict(params)}


def pose_error(params, joints=None, student=None) -> dict:
    """RMS difference (degrees) between the processed and the known calibration angles, per joint."""
    import mocaptutor as mt

    cal = calibration(student)
    r = mt.run(full_body(), cal.trial, params=values(params, student))
    out = {}
    for j in joints or JOINTS:
        d = angle_difference(r.angles(j), cal.truth.angles(j))
        out[j] = float(np.sqrt(np.mean(d ** 2)))
    return out


_BEST = {}


def best_params(student=None) -> dict:
    """The four parameters of :data:`START` fitted to ``student``'s calibration pose
    (``calibrate.fit_pose``, from :data:`START`)."""
    from .performers import DEFAULT_STUDENT

    key = DEFAULT_STUDENT if student is None else int(student)
    if key not in _BEST:
        from mocaptutor import calibrate

        cal = calibration(key)
        fit = calibrate.fit_pose(full_body(), cal.trial, cal.truth, free=list(START),
                                 start=START, params=values(START, key), joints=JOINTS)
        _BEST[key] = {k: float(fit.params[k]) for k in START}
    return dict(_BEST[key])


@expects(best_params, tol={"root_tilt": 0.3, "knee_offset": 0.03, "ankle_offset": 0.03,
                           "hip_width": 0.03})
@checker(as_dict, "drag the sliders until the solid lines sit on the dashed ones, then copy "
         "them: answer = {k: ex.params[k] for k in lesson.START}.",
         "give a dict, e.g. {'root_tilt': 40, 'knee_offset': 2.5, ...}.")
def check_params(answer, student=None):
    """Exercise 1: values of the four started-off parameters that make the pose read its angles."""
    missing = [k for k in START if k not in answer]
    if missing:
        return wrong(f"give a value for {', '.join(missing)} too.")
    try:
        values = {k: float(answer[k]) for k in START}
    except (TypeError, ValueError):
        return wrong("every value must be a number.")
    if not all(np.isfinite(v) for v in values.values()):
        return wrong("every value must be a finite number.")
    try:
        err = pose_error(values, student=student)
    except Exception as exc:  # a value that breaks the script is a wrong answer, not a crash
        return wrong(f"the script does not run with these values ({type(exc).__name__}: {exc}).")
    worst = max(err, key=lambda j: err[j] if np.isfinite(err[j]) else np.inf)
    if all(np.isfinite(e) and e < 0.5 for e in err.values()):
        return correct(f"every matched joint within 0.5 degrees (worst {worst}, {err[worst]:.2f}).")
    return wrong(f"{worst} is still {err[worst]:.1f} degrees off the known pose.")


def strongest(joint="rhips", student=None) -> str:
    """The parameter of :data:`START` with the largest RMS effect on ``joint``'s angles."""
    from mocaptutor import calibrate

    cal = calibration(student)
    tab = calibrate.sensitivity_table(full_body(), cal.trial, params=list(START),
                                      values=values(START, student), joints=[joint])
    return max(tab, key=lambda p: tab[p][joint])


@expects(lambda student=None: strongest("rhips", student), choice=True)
def check_strongest(answer, student=None):
    """Exercise 2: which started-off parameter moves the right hip's angles most per unit."""
    if answer is None:
        return hint("calibrate.sensitivity_table(...) gives degrees per unit for each parameter "
                    "and joint: compare the numbers for rhips.")
    if not isinstance(answer, str) or answer not in START:
        return wrong(f"answer with one of {', '.join(START)} (a string).")
    best = strongest("rhips", student)
    if answer == best:
        return correct(f"{best}: a small error in it shows up as a big error in the hip's angles, "
                       "so it is the one to measure most carefully.")
    return wrong(f"{answer} matters less for rhips than another one; compare the numbers "
                 "(degrees per inch or per degree).")
