"""Command line of the synthetic performer.

::

    python -m mocaptutor.synth make walk -o walk.c3d --seconds 2 --rate 100 --noise-mm 1 --seed 3
    python -m mocaptutor.synth generate data/synthetic        # the shipped data set
    python -m mocaptutor.synth check data/synthetic           # is it up to date?
    python -m mocaptutor.synth script > cluster_exact.mcs     # the exact cluster script
    python -m mocaptutor.synth report                         # accuracy tables (Markdown)
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

from .motions import MOTIONS


def build_parser(parser: argparse.ArgumentParser | None = None) -> argparse.ArgumentParser:
    """Add the ``make``/``generate``/``check``/``script``/``report`` sub-commands to ``parser``."""
    p = parser or argparse.ArgumentParser(prog="python -m mocaptutor.synth",
                                          description="synthetic performer with ground truth")
    sub = p.add_subparsers(dest="synth_command", required=True)
    m = sub.add_parser("make", help="make one synthetic trial and save it as C3D")
    m.add_argument("motion", choices=sorted(MOTIONS))
    m.add_argument("-o", "--output", required=True, help="C3D file to write")
    m.add_argument("--seconds", type=float, default=None)
    m.add_argument("--rate", type=float, default=120.0, help="frames per second (default 120)")
    m.add_argument("--noise-mm", type=float, default=0.0, help="Gaussian noise, mm (default 0)")
    m.add_argument("--tissue-mm", type=float, default=0.0, help="soft-tissue artefact, mm (default 0)")
    m.add_argument("--gaps", type=int, default=0, help="number of random gaps (default 0)")
    m.add_argument("--misplace", action="append", default=None, metavar="MARKER",
                   help="move this marker 20 mm forward on its segment (repeatable)")
    m.add_argument("--markers", choices=("full", "cluster", "both"), default="full")
    m.add_argument("--seed", type=int, default=0)
    m.add_argument("--options", default=None, help='motion options as JSON, e.g. \'{"speed": 40}\'')
    g = sub.add_parser("generate", help="write the data set of data/synthetic")
    g.add_argument("directory")
    c = sub.add_parser("check", help="regenerate the data set in a temporary directory and compare")
    c.add_argument("directory")
    sub.add_parser("script", help="print the exact script for the cluster marker set")
    r = sub.add_parser("report", help="accuracy of the shipped scripts on synthetic data (Markdown)")
    r.add_argument("-o", "--output", default=None, help="write to this file instead of stdout")
    return p


def run_args(args) -> int:
    """Carry out parsed arguments; returns the exit status."""
    cmd = args.synth_command
    if cmd == "make":
        from .perform import perform

        opts = json.loads(args.options) if args.options else None
        perf = perform(args.motion, seconds=args.seconds, rate=args.rate, noise_mm=args.noise_mm,
                       tissue_mm=args.tissue_mm, gaps=args.gaps, misplace=args.misplace,
                       markers=args.markers, seed=args.seed, options=opts)
        perf.save(args.output)
        print(f"{args.output}: {perf}")
        return 0
    if cmd == "generate":
        from .dataset import generate

        for path in generate(args.directory):
            print(path)
        return 0
    if cmd == "check":
        from .dataset import DATASET, compare, generate

        bad = 0
        with tempfile.TemporaryDirectory() as tmp:
            generate(tmp)
            for fname in DATASET:
                mine = Path(args.directory) / fname
                if not mine.is_file():
                    print(f"{mine}: missing")
                    bad += 1
                    continue
                diffs = compare(mine, Path(tmp) / fname)
                for d in diffs:
                    print(f"{mine}: {d}")
                bad += bool(diffs)
        print("up to date" if not bad else f"{bad} file(s) out of date; run: python -m mocaptutor.synth "
              f"generate {args.directory}")
        return 1 if bad else 0
    if cmd == "script":
        from .scripts import cluster_script

        sys.stdout.write(cluster_script())
        return 0
    if cmd == "report":
        from .report import report

        text = report()
        if args.output:
            Path(args.output).write_text(text)
        else:
            sys.stdout.write(text)
        return 0
    raise SystemExit(f"unknown command {cmd}")


def main(argv=None) -> int:
    return run_args(build_parser().parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
