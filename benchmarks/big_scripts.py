"""Big scripts: parsing is linear in the number of lines, and a run's memory is known before it starts.

Run from the repository root::

    python -m benchmarks.big_scripts          # 5,000 to 20,000 joint lines, 12,500 to 50,000 position lines
    python -m benchmarks.big_scripts --quick  # the smallest sizes only

Prints, for each size, the best of three parse times and the time per line (constant when the
cost is linear), then the memory a run of the 50,000-position script would need on 1,000 frames,
which :func:`mocaptutor.run` compares with its limit before allocating anything.
"""
from __future__ import annotations

import argparse
import time

import mocaptutor as mt
from mocaptutor.limits import human, memory_limit, run_estimate


def joint_lines(n: int) -> str:
    return "joint j0\n" + "".join(f"joint j{i} j{i - 1}\n" for i in range(1, n))


def position_lines(n: int) -> str:
    return "position p0 A B 0.5\n" + "".join(f"position p{i} p{i - 1} B 0.5\n" for i in range(1, n))


def best_parse(text: str, repeat: int = 3) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        mt.parse_script(text)
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.big_scripts", description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="the smallest sizes only")
    args = ap.parse_args(argv)
    sizes = [5_000] if args.quick else [5_000, 10_000, 20_000]
    print("| script | lines | parse (s) | per line (us) |")
    print("|---|---|---|---|")
    for kind, make, scale in (("joint", joint_lines, 1), ("position", position_lines, 2.5)):
        for n in sizes:
            n = int(n * scale)
            t = best_parse(make(n))
            print(f"| {kind} | {n:,} | {t:.3f} | {1e6 * t / n:.1f} |")
    need = run_estimate(50_000, 2, 1_000)
    print(f"\na run of 50,000 position lines over 1,000 frames needs about {human(need)}; "
          f"the limit here is {human(memory_limit())}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
