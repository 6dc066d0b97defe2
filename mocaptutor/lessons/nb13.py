"""Notebook 13, beyond the processor (after section 13.5.7): the trials, the two methods side by
side, and the checkers. Every number comes from :func:`mocaptutor.run` or :func:`mocaptutor.ik.solve`."""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..paths import real_path, script_path, synthetic_path
from . import as_text, checker, correct, hint, number, wrong
from .answers import expects

#: Joints in the comparison tables.
JOINTS = ["root", "rhips", "rknee", "rankle", "lhips", "lknee", "lankle", "spine", "rshoulder"]

#: The right knee marker stuck 20 mm forward (mm, in its segment's frame), as in notebook 11.
MISPLACE_MM = (0.0, 0.0, -20.0)

#: Noise put on one marker in the locality experiment, mm (standard deviation per coordinate).
NOISE_MM = 5.0

#: The CMU walk's real markers on the pelvis and legs (the segments chapter_on_cmu.mcs models).
CMU_LEG_MARKERS = ["LFWT", "RFWT", "LBWT", "RBWT", "LTHI", "RTHI", "LKNE", "RKNE", "LSHN", "RSHN",
                   "LANK", "RANK"]

#: Points of the skeleton Vicon fitted to the CMU walk (BodyBuilder outputs stored in the C3D file):
#: pelvis, hip, knee and ankle centres.
CMU_SKELETON_POINTS = ["PEL0", "LHJ0", "RHJ0", "LFE0", "RFE0", "LTI0", "RTI0"]

CALIBRATION = "calibration.c3d"


@lru_cache(maxsize=1)
def full_body():
    """data/scripts/full_body.mcs, parsed."""
    import mocaptutor as mt

    return mt.load_script(script_path("full_body.mcs"))


@lru_cache(maxsize=4)
def trial(name: str):
    """A file of data/synthetic with its truth (``'walk.c3d'``, ``'straight_leg.c3d'``)."""
    from mocaptutor import synth

    return synth.load(synthetic_path(name))


@lru_cache(maxsize=1)
def model():
    """Skeleton and marker offsets of full_body.mcs for the synthetic performer: marker offsets
    from the calibration trial in its stored (true) pose."""
    import mocaptutor as mt

    return mt.ik.build_model(full_body(), trial("walk.c3d").trial, calibration=synthetic_path(CALIBRATION),
                             known="truth")


def with_markers(tr, change):
    """A copy of a trial whose markers ``change(dict)`` edits in place."""
    import mocaptutor as mt

    markers = {k: v.copy() for k, v in tr.markers.items()}
    change(markers)
    return mt.Trial.from_arrays(markers, rate=tr.rate, units=tr.units)


def gap(tr, marker: str, start: int, stop: int):
    """The trial with ``marker`` missing in frames start..stop-1."""
    def cut(m):
        m[marker][start:stop] = np.nan
    return with_markers(tr, cut)


def noisy(tr, marker: str, mm: float = NOISE_MM, seed: int = 0):
    """The trial with Gaussian noise of ``mm`` (per coordinate) on one marker."""
    from ..trial import unit_scale

    rng = np.random.default_rng(seed)

    def shake(m):
        m[marker] = m[marker] + rng.normal(0.0, mm * unit_scale("mm", tr.units), size=m[marker].shape)
    return with_markers(tr, shake)


@lru_cache(maxsize=1)
def misplaced():
    """The synthetic walk (both marker sets, 100 Hz) with RKNE stuck :data:`MISPLACE_MM` off."""
    from mocaptutor import synth

    return synth.perform("walk", seconds=2.2, rate=100.0, seed=1, markers="both", misplace={"RKNE": MISPLACE_MM})


def rms_error(result, reference, joints=None) -> dict:
    """RMS over frames and the three angles of the difference from a reference, degrees per joint.

    ``reference`` is a Truth, a Result or a Fit (anything with ``.angles(joint)``); frames where
    either side is undefined are left out.
    """
    from ..angles import angle_difference

    out = {}
    for j in joints or JOINTS:
        d = angle_difference(result.angles(j), reference.angles(j))
        out[j] = float(np.sqrt(np.nanmean(d ** 2)))
    return out


def table(columns: dict, joints=None, fmt="{:10.2f}") -> str:
    """A text table: one row per joint, one column per entry of ``columns`` (name -> dict joint -> value)."""
    joints = joints or JOINTS
    lines = [f"{'joint':10s}" + "".join(f"{c:>22s}" for c in columns)]
    for j in joints:
        lines.append(f"{j:10s}" + "".join(f"{fmt.format(v[j]):>22s}" for v in columns.values()))
    return "\n".join(lines)


# --------------------------------------------------------------------------- the CMU walk

@lru_cache(maxsize=1)
def cmu():
    """The CMU walk 39_01: trial, script, its self-calibrated parameters, the processor's run and
    the AMC (see :func:`mocaptutor.io.amc.read_cmu`)."""
    import mocaptutor as mt
    from ..io.amc import read_cmu
    from ..measure import bone_lengths, mean_distance

    d = real_path("cmu_39")
    tr = mt.read_c3d(d / "39_01.c3d")
    script = mt.load_script(script_path("chapter_on_cmu.mcs"))
    params = {"width": mean_distance(tr, "LFWT", "RFWT")}
    lengths = bone_lengths(script, tr, params=params)
    params.update(lthigh=lengths["lknee"], rthigh=lengths["rknee"], lshin=lengths["lankle"],
                  rshin=lengths["rankle"])
    return {"trial": tr, "script": script, "params": params, "run": mt.run(script, tr, params=params),
            "amc": read_cmu(d / "39.asf", d / "39_01.amc")}


def knee_agreement(result, side: str, amc) -> tuple:
    """Knee flexion of ``result`` against the AMC's: (r, RMS, mean difference, RMS with the mean removed), degrees."""
    mine = result.angles(side.upper() + "KneeFlexion")[:, 0]
    theirs = amc["motion"][side.lower() + "tibia"][:, 0]
    ok = np.isfinite(mine)
    d = mine[ok] - theirs[ok]
    return (float(np.corrcoef(mine[ok], theirs[ok])[0, 1]), float(np.sqrt(np.mean(d ** 2))),
            float(np.mean(d)), float(np.std(d)))


def knee_slide(fit, side: str, amc) -> tuple:
    """Fore-aft movement (standard deviation, mm) of the AMC knee centre and of the knee marker
    in the fitted thigh frame: how far the AMC skeleton's knee slides against the markers."""
    from ..skeleton import bone_vectors

    s = side.lower()
    p, R = fit.position(s + "hips"), fit.orientation(s + "hips")
    amc_knee = bone_vectors(p, R, amc["joints"][s + "femur"])
    marker = bone_vectors(p, R, fit.trial.markers[s.upper() + "KNE"])
    return float(amc_knee[:, 2].std()), float(marker[:, 2].std())


# --------------------------------------------------------------------------- exercises

def worst_marker(fit=None) -> str:
    """The marker with the largest mean residual in the fit of :func:`misplaced`."""
    fit = fit or _misplaced_fit()
    return fit.markers[int(np.argmax(np.nanmean(fit.marker_residuals, axis=0)))]


@expects(worst_marker, choice=True)
def check_worst_marker(answer, fit=None):
    """Exercise 2: which marker does the fit of the misplaced-knee walk fit worst?

    ``fit``: the notebook's fit of :func:`misplaced` (made here when not given).
    """
    if answer is None:
        return hint("fit.marker_residuals is (frames, markers); take the mean over frames and find the "
                    "largest (fit.markers gives the names).")
    name = as_text(answer)
    if name is None:
        return wrong(f"{answer!r} is not a marker name.")
    fit = fit or _misplaced_fit()
    res = np.nanmean(fit.marker_residuals, axis=0)
    want = worst_marker(fit)
    if name.strip().upper() == want:
        return correct(f"{want}: the fit cannot place it and says so ({res.max() * 25.4:.0f} mm on average); "
                       "the processor builds the knee from it and has no way to notice.")
    return wrong(f"{answer!r} is not the one with the largest mean residual.")


@lru_cache(maxsize=1)
def _misplaced_fit():
    import mocaptutor as mt

    return mt.ik.solve(full_body(), misplaced().trial, model=model())


def _two_counts(answer):
    """A pair of whole numbers, or None."""
    try:
        a, b = (number(v) for v in answer)
    except (TypeError, ValueError):
        return None
    return (int(a), int(b)) if a is not None and b is not None and a == int(a) and b == int(b) else None


@expects(lambda: straight_leg_undefined(), reveals=lambda: [(straight_leg_undefined()[0], 0.5)])
@checker(_two_counts, "count the frames where np.isnan(result.angles('rknee')).any(axis=1), for the "
         "flag-policy run and for the fit; answer a pair (processor, fit).",
         "{answer} is not two whole numbers, e.g. (12, 3).")
def check_undefined_frames(pair):
    """Exercise 1: (processor, fit) frames of the straight-leg trial with no right-knee angle."""
    want = straight_leg_undefined()
    if pair == want:
        return correct(f"{want[0]} and {want[1]}: a straight leg is a pose like any other for the fit.")
    return wrong(f"{pair} is not it; count NaN frames of rknee in each.")


@lru_cache(maxsize=1)
def straight_leg_results():
    """The straight-leg trial through the flag-policy processor and through the fit."""
    import mocaptutor as mt
    from ..synth.report import policy_scripts

    leg = trial("straight_leg.c3d")
    flag = mt.parse_script(policy_scripts(script_path("full_body.mcs").read_text())["flag"])
    return leg, mt.run(flag, leg.trial), mt.ik.solve(flag, leg.trial, model=model())


def straight_leg_undefined() -> tuple:
    _, run, fit = straight_leg_results()
    return tuple(int(np.isnan(r.angles("rknee")).any(axis=1).sum()) for r in (run, fit))
