"""How well do the shipped scripts recover the synthetic performer? Markdown tables.

Run ``python -m mocaptutor.synth.report`` (or ``python -m mocaptutor.synth report``).
Every number is measured on data made here with fixed seeds:

1. ``cluster_exact.mcs`` on noise-free walk and random: the largest angle and
   position error (round-off only).
2. ``full_body.mcs`` at the true parameters on walk, noise-free, with 1 mm noise,
   and with 1 mm noise plus 3 mm soft-tissue artefact: RMS angle error per joint and
   component at non-singular frames; spread of the pass-2 bone lengths.
3. ``chapter_leg.mcs``: the knee frame flipped by the chapter's pass-2 ``Z-``.
4. ``straight_leg``: where the knee's orient is singular, and what each policy gives.
"""
from __future__ import annotations

import re

import numpy as np

from .perform import perform
from ..paths import script_path

__all__ = ["report", "angle_errors", "policy_scripts", "straight_leg_policies"]

#: Joints with a major flexion angle (the x component of ZXY).
FLEXION_JOINTS = ("rhips", "rknee", "rankle", "relbow", "lhips", "lknee", "lankle", "lelbow")


def _load(name):
    from .. import load_script

    return load_script(script_path(name))


def angle_errors(result, truth, joints=None) -> dict:
    """RMS angle error per joint and component at the frames where the result is not singular.

    Parameters
    ----------
    result : mocaptutor.Result
    truth : Truth
    joints : list of str, optional
        Default: every moving joint of the truth that the script made.

    Returns
    -------
    dict of str to (array (3,), int)
        RMS error in degrees of the three angles (in the joint's sequence) and the
        number of frames used.
    """
    out = {}
    names = joints or [j.name for j in truth.joints if not j.end and j.name in result.names]
    for name in names:
        e = result.angles(name) - truth.angles(name)
        ok = ~result.angle_singular(name) & np.isfinite(e).all(axis=1)
        out[name] = (np.sqrt(np.mean(e[ok] ** 2, axis=0)) if ok.any() else np.full(3, np.nan), int(ok.sum()))
    return out


def policy_scripts(text: str, tol: float = 0.03) -> dict:
    """Variants of a script whose ``fallback=`` options are replaced: flag, hold and fallback.

    ``hold`` gets a wider script-wide tolerance (``tol``): a held direction leaves the
    pass-1 joints slightly off the straight line, which pushes pass 2 just past a
    tight threshold into a near-singular (and wildly wrong) frame.
    """
    flag = re.sub(r" fallback=\w+", "", text)
    hold = re.sub(r" fallback=\w+", " policy=hold", text)
    hold = re.sub(r"^singular flag tol=\S+", f"singular flag tol={tol:g}", hold, flags=re.M)
    return {"flag": flag, "hold": hold, "fallback": text}


def straight_leg_policies(seed: int = 0, rate: float = 120.0):
    """Run ``full_body.mcs`` on ``straight_leg`` under each policy.

    Returns
    -------
    dict
        ``knee_flexion`` (F,) true right-knee flexion; per policy a dict with
        ``reported`` (frames reported singular by the knee's pass-1 orient),
        ``nan`` (frames with NaN knee angles), ``max_error`` (3,) and
        ``max_hip_error`` (3,) in degrees over all finite frames.
    """
    from .. import parse_script, run

    perf = perform("straight_leg", rate=rate, seed=seed)
    text = script_path("full_body").read_text()
    out = {"knee_flexion": -perf.truth.angles("rknee")[:, 1], "performance": perf}
    for name, t in policy_scripts(text).items():
        r = run(parse_script(t, source=f"full_body.mcs ({name})"), perf.trial)
        rep = [x for x in r.reports if x.marker == "rknee"]
        e = r.angles("rknee") - perf.truth.angles("rknee")
        eh = r.angles("rhips") - perf.truth.angles("rhips")
        out[name] = {
            "reported": rep[0].frames if rep else np.zeros(0, int),
            "nan": int(np.isnan(e).any(axis=1).sum()),
            "max_error": np.nanmax(np.abs(e), axis=0) if np.isfinite(e).any() else np.full(3, np.nan),
            "max_hip_error": np.nanmax(np.abs(eh), axis=0) if np.isfinite(eh).any() else np.full(3, np.nan),
            "result": r,
        }
    return out


def _fmt(v, nd=2):
    return "—" if not np.isfinite(v) else f"{v:.{nd}f}"


def report(seed: int = 1, rate: float = 120.0, seconds: float = 2.2) -> str:
    """The Markdown text of the accuracy report."""
    from .. import run

    lines = []
    add = lines.append
    # 1. exact script
    cl = _load("cluster_exact")
    add("### The exact cluster script\n")
    add("`cluster_exact.mcs` on noise-free data (three markers rigidly on every segment):\n")
    add("| motion | frames | max angle error (°) | max position error (in) |")
    add("|---|---|---|---|")
    for m in ("walk", "random"):
        p = perform(m, seconds=seconds, rate=rate, markers="cluster", seed=seed)
        r = run(cl, p.trial)
        ea = max(np.abs(r.angles(j.name) - p.truth.angles(j.name)).max() for j in p.truth.joints)
        ep = max(np.abs(r.position(j.name) - p.truth.position(j.name)).max() for j in p.truth.joints)
        add(f"| {m} | {p.trial.n_frames} | {ea:.1e} | {ep:.1e} |")
    # 2. full body
    fb = _load("full_body")
    cases = [("noise-free", {}), ("1 mm noise", {"noise_mm": 1.0}),
             ("1 mm noise + 3 mm soft tissue", {"noise_mm": 1.0, "tissue_mm": 3.0})]
    res = {}
    bones = {}
    for label, kw in cases:
        p = perform("walk", seconds=seconds, rate=rate, seed=seed, **kw)
        r = run(fb, p.trial)
        res[label] = angle_errors(r, p.truth)
        bl = r.bone_lengths()
        bones[label] = max(np.nanmax(v) - np.nanmin(v) for v in bl.values())
    add("\n### `full_body.mcs` on a synthetic walk\n")
    add(f"{seconds:g} s of walking at {rate:g} Hz (seed {seed}), the script at the performer's true "
        "parameters. RMS error (degrees) of each ZXY angle against the truth, at non-singular "
        "frames: z ≈ ab/adduction, x = flexion (the major angle), y = axial rotation. "
        "Knee flexion is a negative x angle in the chapter's axes (the shank swings back).\n")
    head = "| joint | " + " | ".join(f"{lab}: z / **x** / y" for lab, _ in cases) + " |"
    add(head)
    add("|---|" + "---|" * len(cases))
    for name in res["noise-free"]:
        cells = []
        for lab, _ in cases:
            v, _n = res[lab][name]
            cells.append(f"{_fmt(v[0])} / **{_fmt(v[1])}** / {_fmt(v[2])}")
        add(f"| {name} | " + " | ".join(cells) + " |")
    add("")
    add("Largest spread of any pass-2 bone length over the trial (in): "
        + ", ".join(f"{lab} {bones[lab]:.1e}" for lab, _ in cases) + ".\n")
    worst = {lab: max(res[lab][j][0][1] for j in FLEXION_JOINTS) for lab, _ in cases}
    add("Worst RMS of the major flexion angles (hips, knees, ankles, elbows): "
        + ", ".join(f"{lab} {worst[lab]:.2f}°" for lab, _ in cases) + ".\n")
    # 3. chapter script
    ch = _load("chapter_leg")
    p = perform("walk", seconds=seconds, rate=rate, seed=seed)
    r = run(ch, p.trial)
    k = r.angles("rknee")
    kt = p.truth.angles("rknee")
    add("### The chapter's own commands (`chapter_leg.mcs`)\n")
    add("Positions agree with the truth (largest error "
        f"{max(np.abs(r.position(j) - p.truth.position(j)).max() for j in ('rhips', 'rknee', 'rankle')):.3f} in"
        f"), but pass 2's `orient rknee rankle Y- rhips Z-` turns the knee frame 180° about its Y axis: "
        f"the right knee's y angle is {np.median(k[:, 2]):.1f}° (truth {np.median(kt[:, 2]):.1f}°) while "
        f"its flexion matches within {np.sqrt(np.mean((k[:, 1] - kt[:, 1]) ** 2)):.2f}° RMS. The chapter's "
        "ankle keeps the shank's orientation (it has no foot markers).\n")
    # 4. straight leg
    sl = straight_leg_policies(seed=0, rate=rate)
    flex = sl["knee_flexion"]
    rep = sl["flag"]["reported"]
    straight = np.flatnonzero(flex == 0)
    add("### A straight leg (`straight_leg`, 13.5.3)\n")
    add(f"The right knee is exactly straight in frames {straight[0]}–{straight[-1]} ({straight.size} frames). "
        f"The knee's pass-1 `orient` (tolerance: sine 0.01) is reported singular in frames "
        f"{rep.min()}–{rep.max()} ({rep.size} frames), where the true flexion is at most "
        f"{flex[rep].max():.2f}°.\n")
    add("| policy | NaN knee frames | max knee error z / x / y (°) | max hip error z / x / y (°) |")
    add("|---|---|---|---|")
    for name in ("flag", "hold", "fallback"):
        s = sl[name]
        e, h = s["max_error"], s["max_hip_error"]
        add(f"| {name} | {s['nan']} | {' / '.join(_fmt(v) for v in e)} | {' / '.join(_fmt(v) for v in h)} |")
    add("")
    add("*flag* leaves those frames NaN (and everything built from them); *hold* reuses the last good "
        "direction, which is stale by as much as the pelvis turned while the leg was straight (±5° here); "
        "*fallback* aims at the spare thigh marker RTHI in pass 1 (and at a point made from it in pass 2), "
        "which lies behind the leg's line, so it recovers the truth.\n")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    import sys

    out = report()
    if len(sys.argv) > 2 and sys.argv[1] in ("-o", "--output"):
        with open(sys.argv[2], "w") as fh:
            fh.write(out)
    else:
        sys.stdout.write(out)
