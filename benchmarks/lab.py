"""Latency of the script lab: how long an edit takes to update result, scene and readout.

Run from the repository root::

    python -m benchmarks.lab                  # print the figures
    python -m benchmarks.lab --write-results  # also put them into benchmarks/RESULTS.md

A :class:`mocaptutor.widgets.ScriptLab` on a 2,000-frame synthetic walk (with its truth, so
the true tripods and the per-joint error table are updated too) holds a 20-line script: the
chapter's 17 lines (both passes, section 13.5) and three lines for the toes. An *edit* sets
``lab.text`` to the script with one number changed, alternating two values, exactly as a
finished keystroke does in the browser (the editor's 150 ms debounce is not counted). From
:attr:`ScriptLab.history`:

- *result + scene + readout*: parse and lint, the run with ``previous=`` (only the commands
  from the edited line on), the scene's buffers, the angle readout and the truth table;
- *plots*: the angle plots redrawn (the axes whose lines changed), shown apart;
- *total*: both.

Goals: editing the last line <= 50 ms median, the first line <= 100 ms median (result,
scene and readout). The first line's edit re-computes every command.
"""
from __future__ import annotations

import argparse
import re
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.run import RESULTS, load_average, machine  # noqa: E402
from mocaptutor import load_script  # noqa: E402
from mocaptutor.paths import script_path  # noqa: E402

FRAMES = 2000
GOAL_LAST_MS = 50.0
GOAL_FIRST_MS = 100.0
MARK_BEGIN = "<!-- script lab: python -m benchmarks.lab --write-results -->"
MARK_END = "<!-- end of script lab -->"

#: The chapter's 17 lines of the right leg, as printed (chapter_leg.mcs keeps them verbatim),
#: and three for the toes: 20 lines.
CHAPTER_LINES = [c.text for c in load_script(script_path("chapter_leg")).commands
                 if c.target in ("root", "rhips", "rknee", "rankle")]
SCRIPT = "\n".join(CHAPTER_LINES + ["position rtoe rankle rankle 0", "move rtoe 0 0 -6",
                                    "move rtoe 0 -1.5 0"]) + "\n"
#: Which line is edited, and its two versions.
EDITS = {
    "last": ("move rtoe 0 -1.5 0", "move rtoe 0 -1.6 0"),
    "first": ("position root RHIP LHIP .5", "position root RHIP LHIP .51"),
}


def make_lab(frames=FRAMES):
    import mocaptutor as mt

    perf = mt.synth.perform("walk", seconds=frames / 120.0, rate=120.0, seed=1, noise_mm=1.0)
    assert perf.trial.n_frames == frames
    assert len(SCRIPT.splitlines()) == 20
    return mt.widgets.ScriptLab(perf.trial, SCRIPT, truth=perf.truth)


def _median(xs):
    return statistics.median(xs)


def _p95(xs):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(0.95 * (len(xs) - 1))))]


def measure(edits=40, frames=FRAMES, log=print) -> list:
    """Time ``edits`` edits of each line in :data:`EDITS`; one row per line."""
    lab = make_lab(frames)
    rows = []
    n_commands = len(lab.result.script.commands)
    for where, (a, b) in EDITS.items():
        lab.text = SCRIPT  # start from the script as written
        texts = [SCRIPT.replace(a, b), SCRIPT]
        lab.history.clear()
        recomputed = []
        for k in range(edits):
            lab.text = texts[k % 2]
            assert lab.error is None, lab.error
            recomputed.append(len(lab.result.recomputed))
        h = lab.history[-edits:]
        srr = [1000 * (e["parse"] + e["run"] + e["scene"] + e["readout"]) for e in h]
        row = {
            "edit": where, "frames": frames, "edits": edits, "commands": n_commands,
            "recomputed": int(_median(recomputed)),
            "parse ms": _median([1000 * e["parse"] for e in h]),
            "run ms": _median([1000 * e["run"] for e in h]),
            "scene ms": _median([1000 * e["scene"] for e in h]),
            "readout ms": _median([1000 * e["readout"] for e in h]),
            "median ms": _median(srr), "p95 ms": _p95(srr),
            "plots ms": _median([1000 * e["plots"] for e in h]),
            "total ms": _median([1000 * e["total"] for e in h]),
        }
        rows.append(row)
        log(f"{where} line: result+scene+readout median {row['median ms']:.1f} ms "
            f"(p95 {row['p95 ms']:.1f}), {row['recomputed']} of {n_commands} commands computed; "
            f"plots {row['plots ms']:.1f} ms")
    return rows


COLUMNS = [("edit", "{}"), ("frames", "{:,}"), ("edits", "{}"), ("commands", "{}"),
           ("recomputed", "{}"), ("parse ms", "{:.1f}"), ("run ms", "{:.1f}"),
           ("scene ms", "{:.1f}"), ("readout ms", "{:.1f}"), ("median ms", "{:.1f}"),
           ("p95 ms", "{:.1f}"), ("plots ms", "{:.1f}"), ("total ms", "{:.1f}")]


def goals(rows) -> list:
    by = {r["edit"]: r for r in rows}
    out = []
    for where, goal in (("last", GOAL_LAST_MS), ("first", GOAL_FIRST_MS)):
        v = by[where]["median ms"]
        out.append((f"edit of the {where} line, result + scene + readout, median <= {goal:g} ms",
                    f"{v:.1f} ms", "met" if v <= goal else "MISSED"))
    return out


def report(rows, markdown=False) -> str:
    head = [c for c, _ in COLUMNS]
    lines = []
    if markdown:
        lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        lines += ["| " + " | ".join(f.format(r[c]) for c, f in COLUMNS) + " |" for r in rows]
        lines += ["", "| goal | figure | status |", "|---|---:|---|"]
        lines += [f"| {g} | {v} | {s} |" for g, v, s in goals(rows)]
    else:
        lines.append("  ".join(f"{h:>10s}" for h in head))
        lines += ["  ".join(f"{f.format(r[c]):>10s}" for c, f in COLUMNS) for r in rows]
        lines += [f"{s:6s} {g}: {v}" for g, v, s in goals(rows)]
    return "\n".join(lines)


def write_results(rows, path=RESULTS) -> None:
    """Put the table into RESULTS.md between :data:`MARK_BEGIN` and :data:`MARK_END`."""
    m = machine()
    section = "\n".join([
        MARK_BEGIN, "", "### 4. Script lab edits (ScriptLab.text, 2,000 frames, 20-line script)", "",
        f"Measured {m.get('date', '')}, load average {' '.join(map(str, load_average()))}; "
        "see `benchmarks/lab.py`. *median ms* and *p95 ms* are result + scene + readout "
        "(parse with lint, the run with `previous=`, the scene's buffers, the angle readout "
        "and the truth table); the angle plots are shown apart.", "",
        report(rows, markdown=True), "", MARK_END])
    text = path.read_text() if path.exists() else "# mocaptutor benchmarks\n"
    pattern = re.compile(re.escape(MARK_BEGIN) + ".*?" + re.escape(MARK_END), re.S)
    text = pattern.sub(lambda _: section, text) if pattern.search(text) else text.rstrip("\n") + "\n\n" + section
    tmp = path.with_suffix(".md.tmp")
    tmp.write_text(text.rstrip("\n") + "\n")
    tmp.replace(path)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--edits", type=int, default=40, help="edits of each line (default 40)")
    p.add_argument("--frames", type=int, default=FRAMES)
    p.add_argument("--write-results", action="store_true", help="write benchmarks/RESULTS.md")
    args = p.parse_args(argv)
    rows = measure(args.edits, args.frames)
    print(report(rows))
    if args.write_results:
        write_results(rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
