"""Notebook 10, real data: the Vicon trials, the scripts and the checkers."""
from __future__ import annotations

from functools import lru_cache
import numpy as np

from ..paths import real_path, script_path
from . import checker, correct, hint, number, wrong
from .answers import expects

#: The Vicon trials (BTKData, Plug-in Gait lower body, FlatFoot on): a walk and a standing trial.
MOTION = ("btk_pig_lowerbody", "PiG_Motion3_FF.c3d")
STATIC = ("btk_pig_lowerbody", "PiG_Calibration3_FF.c3d")


@lru_cache(maxsize=2)
def read(where):
    """A C3D trial under data/real/, given as (folder, file name); read once per session."""
    from mocaptutor.io import read_c3d

    return read_c3d(real_path(*where))


@lru_cache(maxsize=2)
def script(name):
    """A bundled script, parsed: ``"chapter_on_pig_markers.mcs"`` or ``"pig_lowerbody.mcs"``."""
    import mocaptutor as mt

    return mt.load_script(script_path(name))


def chapter_params() -> dict:
    """chapter_on_pig_markers.mcs's parameters measured on the static trial."""
    from mocaptutor.measure import measure_pig_static

    return measure_pig_static(script("chapter_on_pig_markers.mcs"), read(STATIC))


def knee_rms(side) -> float:
    """RMS difference (degrees) of the chapter method's knee flexion from Nexus's, on the motion."""
    import mocaptutor as mt

    mo = read(MOTION)
    r = mt.run(script("chapter_on_pig_markers.mcs"), mo, params=chapter_params())
    d = r.angles(f"{side}KneeFlexion")[:, 0] - mo.outputs[f"{side}KneeAnglesV"][:, 0]
    return float(np.sqrt(np.mean(d ** 2)))


@expects(lambda: chapter_params()["rkneeoff"], tol=0.5)
@checker(number, "half the knee width (motion.subject['RKneeWidth']) plus the marker radius "
         "(14 mm markers).",
         "{answer} is not a length in mm.")
def check_knee_offset(v):
    """Exercise 1: the right knee offset (mm, marker centre to knee centre) from the subject's
    knee width and the marker diameter."""
    want = chapter_params()["rkneeoff"]
    if abs(v - want) < 0.5:
        return correct(f"{want:g} mm, the value measure_pig_static put into rkneeoff.")
    if abs(v - read(STATIC).subject["RKneeWidth"]) < 0.5:
        return wrong("that is the whole knee width; the marker sits on one side of the knee.")
    return wrong("not quite: the marker's centre is half a knee width plus one marker radius "
                 "from the knee's centre.")


def better_knee() -> str:
    """The knee ('L' or 'R') whose chapter-method flexion is closer to Nexus's (smaller RMS)."""
    rms = {s: knee_rms(s) for s in "LR"}
    return min(rms, key=rms.get)


@expects(better_knee, choice=True, reveals=lambda: [(knee_rms(s), 0.05) for s in "LR"])
def check_better_knee(answer):
    """Exercise 2: which knee ('L' or 'R') the chapter's method follows more closely (smaller RMS)."""
    if answer is None:
        return hint("compute the RMS difference from Nexus for both knees and compare.")
    if not isinstance(answer, str) or answer.strip().upper()[:1] not in ("L", "R"):
        return wrong("answer 'L' or 'R'.")
    rms = {s: knee_rms(s) for s in "LR"}
    best = better_knee()
    if answer.strip().upper()[:1] == best:
        return correct(f"{best}: {rms[best]:.1f} against {rms['L' if best == 'R' else 'R']:.1f} degrees "
                       "RMS.")
    return wrong("not that one. Compute the RMS difference from Nexus for each knee, "
                 "sqrt(mean((ours - nexus)**2)), and compare the two numbers.")


#: Plug-in Gait's joint centres as Nexus stores them: the origins and proximal ends of its
#: segments (femur origin = knee centre, femur proximal end = hip centre, tibia origin = ankle).
PIG_CENTRES = {"rhips": "RFEP", "rknee": "RFEO", "rankle": "RTIO",
               "lhips": "LFEP", "lknee": "LFEO", "lankle": "LTIO"}
#: The chapter script's named outputs and the Nexus outputs they stand beside.
PIG_OUTPUTS = {"RKneeFlexion": "RKneeAnglesV", "LKneeFlexion": "LKneeAnglesV",
               "RHipFlexion": "RHipAnglesV", "LHipFlexion": "LHipAnglesV"}


class PigReference:
    """Plug-in Gait's results in a trial, under the chapter script's names, for the explorer's
    ``truth=`` (``reference="Plug-in Gait's"``): ``position("rknee")`` is Nexus's knee centre
    (RFEO), ``angles("RKneeFlexion")`` Nexus's knee angles (flexion, abduction, rotation)."""

    def __init__(self, trial):
        self.trial = trial

    def position(self, joint):
        """Nexus's centre of ``joint`` (a key of :data:`PIG_CENTRES`), shape (F, 3), mm."""
        return np.asarray(self.trial.markers[PIG_CENTRES[joint]], dtype=float)

    def angles(self, name):
        """Nexus's angles for the chapter script's output ``name``, shape (F, 3), degrees."""
        return np.asarray(self.trial.outputs[PIG_OUTPUTS[name]], dtype=float)
