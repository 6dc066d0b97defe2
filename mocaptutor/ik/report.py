"""How the whole-skeleton fit compares with the processor on the synthetic performer: Markdown tables.

Run ``python -m mocaptutor.ik.report``. Every number is measured here with fixed seeds on the
walk of :mod:`mocaptutor.synth.report` (``full_body.mcs`` at the performer's true parameters, the
``full`` marker set, 2.2 s at 120 Hz), with the marker offsets of the fit taken from
``data/synthetic/calibration.c3d`` in its stored pose:

1. RMS error of the flexion angle (x of ZXY) of every joint, processor beside fit, noise-free,
   with 1 mm noise, and with 1 mm noise plus 3 mm soft-tissue artefact;
2. the noise-free ``walk.c3d`` and ``straight_leg.c3d`` (both marker sets): the largest error of
   any angle at any frame, and at the frames where the processor's knee is singular.
"""
from __future__ import annotations

import numpy as np

from ..angles import angle_difference
from ..paths import script_path, synthetic_path

__all__ = ["flexion_errors", "report"]

CASES = (("noise-free", {}), ("1 mm noise", {"noise_mm": 1.0}),
         ("1 mm noise + 3 mm soft tissue", {"noise_mm": 1.0, "tissue_mm": 3.0}))


def flexion_errors(result, truth, joints) -> dict:
    """RMS flexion (x of ZXY) error in degrees per joint, over the frames where it is defined."""
    out = {}
    for j in joints:
        d = angle_difference(result.angles(j)[:, 1], truth.angles(j)[:, 1])
        ok = np.isfinite(d) & ~np.asarray(result.angle_singular(j), bool)
        out[j] = float(np.sqrt(np.mean(d[ok] ** 2))) if ok.any() else float("nan")
    return out


def report(seed: int = 1, rate: float = 120.0, seconds: float = 2.2) -> str:
    """The Markdown text of the comparison."""
    import mocaptutor as mt
    from ..synth import load, perform
    from ..synth.report import policy_scripts

    script = mt.load_script(script_path("full_body.mcs"))
    cal = synthetic_path("calibration.c3d")
    lines = [f"RMS flexion error (degrees; x of ZXY) on {seconds:g} s of walking at {rate:g} Hz "
             f"(seed {seed}), processor / **fit**:", "",
             "| joint | " + " | ".join(label for label, _ in CASES) + " |", "|---|" + "---|" * len(CASES)]
    cols = []
    for _, kw in CASES:
        perf = perform("walk", seconds=seconds, rate=rate, seed=seed, **kw)
        joints = [j.name for j in perf.truth.joints if not j.end]
        fit = mt.ik.solve(script, perf.trial, calibration=cal, known="truth")
        cols.append((flexion_errors(mt.run(script, perf.trial), perf.truth, joints),
                     flexion_errors(fit, perf.truth, joints)))
    for j in joints:
        lines.append(f"| {j} | " + " | ".join(f"{p[j]:.2f} / **{f[j]:.2f}**" for p, f in cols) + " |")
    flag = mt.parse_script(policy_scripts(script_path("full_body.mcs").read_text())["flag"])
    lines += ["", "| noise-free trial (both marker sets) | frames | largest fit error, any angle | "
              "frames the processor's knee is singular | largest fit error there |", "|---|---:|---:|---:|---:|"]
    for name in ("walk.c3d", "straight_leg.c3d"):
        perf = load(synthetic_path(name))
        fit = mt.ik.solve(flag, perf.trial, calibration=cal, known="truth")
        bad = np.isnan(mt.run(flag, perf.trial).angles("rknee")).any(axis=1)
        err = np.stack([np.abs(angle_difference(fit.angles(j.name), perf.truth.angles(j.name))).max(axis=1)
                        for j in perf.truth.joints if not j.end], axis=1).max(axis=1)
        there = f"{err[bad].max():.1e}°" if bad.any() else "-"
        lines.append(f"| {name} | {perf.trial.n_frames} | {err.max():.1e}° | {int(bad.sum())} | {there} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(report(), end="")
