"""Memory estimates made before a large allocation, and the limit they are checked against.

A run keeps, for every command, the marker it wrote over all frames (a position, an
orientation and two flags per frame), and a synthetic trial holds every marker over all
frames. Both are known before anything is allocated, so a run or a ``synth`` that would not
fit is refused with the figure instead of allocating until the machine runs out of memory.

The limit is half of the machine's memory (at most 16 GB) unless the environment variable
``MOCAPTUTOR_MEMORY_LIMIT_MB`` gives another number of megabytes.
"""
from __future__ import annotations

import os

from .errors import DataError

#: Bytes one command of a run keeps per frame: position (3 floats), orientation (9 floats),
#: two boolean flags, plus the temporaries of the widest command (orient).
RUN_BYTES_PER_COMMAND_FRAME = 8 * (3 + 9) + 2 + 8 * 6
#: Bytes a captured marker takes per frame: its 3 floats, and their copy in the script's units
#: (full_body.mcs over 200,000 frames of the walk measured 2.4 kB a frame for its 100 markers).
MARKER_BYTES_PER_FRAME = 8 * 3 * 2


def memory_limit() -> int:
    """The largest estimate (bytes) that is allowed to run."""
    env = os.environ.get("MOCAPTUTOR_MEMORY_LIMIT_MB")
    if env:
        try:
            mb = float(env)
        except ValueError:
            raise DataError(f"MOCAPTUTOR_MEMORY_LIMIT_MB is {env!r}, not a number of megabytes") from None
        if mb > 0:
            return int(mb * 2**20)
    try:
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):  # pragma: no cover - not POSIX
        total = 8 * 2**30
    return int(min(total // 2, 16 * 2**30))


def human(n: float) -> str:
    """Bytes as a short figure: ``'2.3 GB'``, ``'512 MB'``."""
    for unit, size in (("GB", 2**30), ("MB", 2**20), ("kB", 2**10)):
        if n >= size:
            return f"{n / size:.1f} {unit}"
    return f"{int(n)} B"


def check_memory(estimate: float, what: str, hint: str = "") -> None:
    """Raise DataError when ``estimate`` bytes exceed :func:`memory_limit`.

    Parameters
    ----------
    estimate : float
        Bytes the work would need.
    what : str
        What would need them (starts the message).
    hint : str, optional
        How to make it smaller.
    """
    limit = memory_limit()
    if estimate > limit:
        more = f"; {hint}" if hint else ""
        raise DataError(f"{what} would need about {human(estimate)} of memory, more than the limit of "
                        f"{human(limit)} (MOCAPTUTOR_MEMORY_LIMIT_MB sets it){more}")


def run_estimate(n_commands: int, n_markers: int, n_frames: int) -> int:
    """Bytes a run that keeps ``n_commands`` markers over a trial of ``n_markers`` x ``n_frames`` needs.

    A run with a trace keeps the marker of every command; one without (``trace=False``) keeps
    only the last marker of each target, so ``n_commands`` is then the number of targets."""
    return int(n_frames) * (int(n_commands) * RUN_BYTES_PER_COMMAND_FRAME + int(n_markers) * MARKER_BYTES_PER_FRAME)
