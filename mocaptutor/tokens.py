"""The words of a script, checked without any numeric module.

The parser checks a command's arguments against these definitions, and the numeric
modules use the same ones (and re-export them), so the language has one spelling of each:

- axis tokens ``x+ x- y+ y- z+ z-`` (section 13.5.1), used by ``orient`` and ``rotate``;
- the singular policies and the tolerance on the singular measure (section 13.5.3),
  re-exported by :mod:`mocaptutor.singular`;
- length units, re-exported by :mod:`mocaptutor.trial`;
- Euler/Cardan sequences (section 13.5.5), re-exported by :mod:`mocaptutor.angles`.
"""
from __future__ import annotations

from typing import NamedTuple

__all__ = ["Axis", "parse_axis", "POLICIES", "DEFAULT_TOL", "check_tol", "MM_PER_UNIT",
           "normalize_units", "check_sequence"]

_LETTERS = "xyz"


class Axis(NamedTuple):
    """A signed axis of a marker's frame, as written in a script (``y-``)."""

    index: int  # 0 = x, 1 = y, 2 = z
    sign: int  # +1 or -1

    @property
    def letter(self) -> str:
        return _LETTERS[self.index]

    def __str__(self) -> str:
        return self.letter + ("+" if self.sign > 0 else "-")


def parse_axis(token: str) -> Axis:
    """Read an axis token such as ``'x+'`` or ``'Y-'``.

    Raises
    ------
    ValueError
        If the token is not one of ``x+ x- y+ y- z+ z-`` (any case).
    """
    t = token.strip().lower()
    if len(t) != 2 or t[0] not in _LETTERS or t[1] not in "+-":
        raise ValueError(f"{token!r} is not an axis; write one of x+ x- y+ y- z+ z-")
    return Axis(_LETTERS.index(t[0]), 1 if t[1] == "+" else -1)


POLICIES = ("flag", "hold", "fallback", "error")

#: Default threshold on the sine of the angle at the orient's origin (about 0.06 degrees).
DEFAULT_TOL = 1e-3


def check_tol(tol, what="tol") -> float:
    """``tol`` as a float, refused unless 0 < tol < 1 (a sine): NaN, 0 or less would switch detection off."""
    t = float(tol)
    if not 0.0 < t < 1.0:  # also False for NaN
        raise ValueError(f"{what} must be a sine between 0 and 1 (e.g. {DEFAULT_TOL:g}), got {t!r}; "
                         "0, a negative number or NaN would never flag a singular frame")
    return t


#: Millimetres per unit, for the units a script or trial may use.
MM_PER_UNIT = {"mm": 1.0, "cm": 10.0, "m": 1000.0, "in": 25.4}


def normalize_units(units: str) -> str:
    """Map spellings such as ``'MM'``, ``'millimeters'`` or ``'inch'`` to a key of MM_PER_UNIT."""
    u = str(units).strip().lower()
    aliases = {
        "millimeter": "mm", "millimeters": "mm", "millimetre": "mm", "millimetres": "mm",
        "centimeter": "cm", "centimeters": "cm", "centimetre": "cm", "centimetres": "cm",
        "meter": "m", "meters": "m", "metre": "m", "metres": "m",
        "inch": "in", "inches": "in", '"': "in",
    }
    u = aliases.get(u, u)
    if u not in MM_PER_UNIT:
        raise ValueError(f"unknown length unit {units!r}; use one of {', '.join(MM_PER_UNIT)}")
    return u


def check_sequence(seq: str) -> str:
    """Return ``seq`` if it is a valid Euler sequence, else raise ValueError with a hint."""
    if not isinstance(seq, str) or len(seq) != 3 or not (seq.isupper() or seq.islower()):
        raise ValueError(
            f"{seq!r} is not an Euler sequence: write three axis letters, all upper case "
            "(intrinsic, e.g. ZXY) or all lower case (extrinsic, e.g. zxy)"
        )
    s = seq.upper()
    if any(c not in "XYZ" for c in s) or s[0] == s[1] or s[1] == s[2]:
        raise ValueError(
            f"{seq!r} is not an Euler sequence: letters must be X, Y, Z and no two neighbours equal"
        )
    return seq
