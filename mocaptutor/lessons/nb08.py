"""Notebook 08, computing angles (section 13.5.5): the trial, the gimbal ramp and the checkers."""
from __future__ import annotations

from functools import lru_cache
import numpy as np

from ..paths import script_path
from . import as_text, checker, correct, hint, number, wrong
from .answers import expects


@lru_cache(maxsize=1)
def walk():
    """2.2 s of walking at 60 Hz, 1 mm of noise (seed 2)."""
    from mocaptutor import synth

    return synth.perform("walk", seconds=2.2, rate=60.0, noise_mm=1.0, seed=2)


@lru_cache(maxsize=1)
def full_body():
    """data/scripts/full_body.mcs, parsed."""
    import mocaptutor as mt

    return mt.load_script(script_path("full_body.mcs"))


def gimbal_ramp(n=61):
    """ZXY angles (F, 3) whose middle (x) angle sweeps 60 -> 120 degrees through exactly 90,
    with a slow wobble about z and a constant 10 degrees about y."""
    x = np.linspace(60.0, 120.0, n)
    z = 20.0 * np.sin(np.linspace(0.0, np.pi, n))
    return np.stack([z, x, np.full(n, 10.0)], axis=1)


def spin(n=73, turns=2.0):
    """ZXY angles of a steady spin about y (turns full turns) with small constant z and x."""
    return np.stack([np.full(n, 5.0), np.full(n, 10.0), np.linspace(0.0, 360.0 * turns, n)], axis=1)


#: The extrinsic sequence of exercise 1.
EXTRINSIC = "zyx"


@expects(lambda: EXTRINSIC[::-1].upper())
@checker(as_text, f"compare matrix_from_euler('{EXTRINSIC}', [a, b, c]) with "
         "matrix_from_euler(S, [c, b, a]) for a few upper-case S, or use the rule the "
         "notebook shows for ZXY.",
         "give the sequence as a string of three letters, e.g. 'YZX'.")
def check_intrinsic(answer):
    """Exercise 1: the intrinsic sequence equal to extrinsic :data:`EXTRINSIC` with the angles reversed."""
    from mocaptutor.angles import SEQUENCES, matrix_from_euler

    if answer not in SEQUENCES:
        return wrong(f"{answer!r} is not one of the 24 sequences in mocaptutor.angles.SEQUENCES.")
    a = np.array([25.0, -40.0, 65.0])
    same = np.allclose(matrix_from_euler(EXTRINSIC, a), matrix_from_euler(answer, a[::-1]))
    if same and answer.isupper():
        return correct(f"turning about the moving axes {', '.join(answer)} is turning about the "
                       f"fixed axes {', '.join(EXTRINSIC)}: the same turns in the opposite order.")
    if same:
        return wrong("that is the same rotation, but written extrinsic (lower case); give the "
                     "intrinsic (upper case) name.")
    return wrong(f"{answer} with the angles reversed gives a different matrix.")


#: The ZXY angles (degrees) of exercise 2: the middle one puts the sequence in gimbal lock.
LOCKED = (35.0, 90.0, 12.0)


def locked_first_angle() -> float:
    """The first angle ``euler_from_matrix`` returns for the matrix of ZXY :data:`LOCKED`
    (in gimbal lock it sets the third to zero), degrees."""
    from mocaptutor.angles import euler_from_matrix, matrix_from_euler

    a, _ = euler_from_matrix(matrix_from_euler("ZXY", LOCKED), "ZXY")
    return float(np.ravel(a)[0])


def check_lock(answer):
    """Former exercise 2: a middle angle (degrees) at which ZXY is in gimbal lock."""
    if answer is None:
        return hint("try euler_from_matrix(matrix_from_euler('ZXY', [20, m, 10]), 'ZXY') for a "
                    "few middle angles m and look at the gimbal flag.")
    try:
        m = float(answer)
    except (TypeError, ValueError):
        return wrong(f"{answer!r} is not a number of degrees.")
    if not np.isfinite(m):
        return wrong("give a finite angle.")
    from mocaptutor.angles import euler_from_matrix, matrix_from_euler

    _, locked = euler_from_matrix(matrix_from_euler("ZXY", [20.0, m, 10.0]), "ZXY")
    if bool(locked):
        return correct(f"at {m:g} degrees about x the z and y axes line up: only z + y (or z - y) "
                       "is determined.")
    return wrong(f"at {m:g} degrees the three angles are still determined.")


@expects(locked_first_angle, tol=0.5)
@checker(number, "write Rz(a) Rx(90) Ry(c) out, or use the identity in the notebook: with the "
         "middle angle at +90 degrees, which combination of a and c survives?",
         "{answer} is not a number of degrees.")
def check_locked_angle(v):
    """Exercise 2: the first angle that ``euler_from_matrix`` gives back for ZXY :data:`LOCKED`,
    worked out from the matrices (the library sets the third angle to zero in gimbal lock)."""
    want = locked_first_angle()
    if abs(v - want) <= 0.5:
        return correct("with x at +90 degrees only the sum of the first and third turns is "
                       "determined; the library gives all of it to the first and 0 to the third.")
    a, _, c = LOCKED
    if abs(v - (a - c)) <= 0.5:
        return wrong("that is the difference of the two turns; at +90 degrees (not -90) it is "
                     "another combination.")
    if abs(v - a) <= 0.5:
        return wrong("that is the first angle you put in; in gimbal lock the library cannot tell "
                     "it from the third and returns one combination of both.")
    return wrong("write the three matrices out with the middle one at 90 degrees and see which "
                 "axes line up.")
