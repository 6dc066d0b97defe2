"""The commands of a script, as plain objects with their place in the text.

Marker commands (the five building blocks of section 13.5.1, plus ``chord``) each
write one marker, the *target*, and read others. Declarations (``param``,
``units``, ``singular``, ``pass``, ``joint``, ``angles``) shape the run but build
no marker.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from ..errors import ScriptError
from ..tokens import Axis
from ..skeleton import Joint  # noqa: F401  (a script's joint lines are skeleton joints)
from .expr import Expr, ExprError


@dataclass
class Command:
    """Base of every marker command: where it stands in the script."""

    line: int
    column: int
    text: str
    pass_name: str

    #: the marker this command writes
    target: str = ""
    #: run only if the trial has all these markers (``if=``) / none of them (``unless=``)
    when: tuple = ()
    unless: tuple = ()

    @property
    def kind(self) -> str:
        return type(self).__name__.lower()

    #: the fields that name the markers read (in argument order; the target only if its old
    #: value is used), the fields that hold number arguments, and whether it may create its target
    READS: ClassVar[tuple] = ("target",)
    NUMBERS: ClassVar[tuple] = ()
    CREATES: ClassVar[bool] = False

    def reads(self) -> list:
        """Names of markers read, in argument order."""
        return [getattr(self, f) for f in self.READS]

    def exprs(self) -> list:
        """Number arguments."""
        return [getattr(self, f) for f in self.NUMBERS]

    def applies(self, labels) -> bool:
        """Whether the command runs on a trial with these marker labels (``if=`` / ``unless=``)."""
        return all(m in labels for m in self.when) and not any(m in labels for m in self.unless)

    def frame_mask(self, markers: dict, n_frames: int):
        """The frames the command runs in, shape (F,) bool, or None when it has no condition.

        ``if=`` markers must be present (captured, not NaN) in the frame, ``unless=`` markers
        absent from it; a marker the trial does not have at all is absent in every frame.
        """
        if not self.when and not self.unless:
            return None
        mask = np.ones(n_frames, bool)
        for names, want in ((self.when, True), (self.unless, False)):
            for m in names:
                a = markers.get(m)
                present = np.zeros(n_frames, bool) if a is None else ~np.isnan(a).any(axis=1)
                mask &= present if want else ~present
        return mask

    def creates(self) -> bool:
        """Whether the command may create its target (else the target must already exist)."""
        return self.CREATES

    def param_names(self) -> set:
        out = set()
        for e in self.exprs():
            out |= e.names
        return out


@dataclass
class Position(Command):
    """``position m1 m2 m3 t``: m1 on the line m2 -> m3 at portion t; R1 = R2."""

    m2: str = ""
    m3: str = ""
    t: Expr = None
    READS: ClassVar[tuple] = ("m2", "m3")
    NUMBERS: ClassVar[tuple] = ("t",)
    CREATES: ClassVar[bool] = True


@dataclass
class Move(Command):
    """``move m x y z``: displace m along its own axes."""

    offset: tuple = ()

    def exprs(self):
        return list(self.offset)


@dataclass
class Orient(Command):
    """``orient m1 m2 a1 m3 a2``: axis a1 at m2, axis a2 towards m3."""

    m2: str = ""
    a1: Axis = None
    m3: str = ""
    a2: Axis = None
    policy: str | None = None  # None: the script's or the run's default
    fallback: str | None = None
    tol: Expr | None = None
    form: str = "chapter-example"  # or "chapter-syntax" (orient m1 a1 m2 a2 m3)

    def reads(self):
        return [self.target, self.m2, self.m3] + ([self.fallback] if self.fallback else [])

    def exprs(self):
        return [self.tol] if self.tol is not None else []


@dataclass
class Rotate(Command):
    """``rotate m a deg``: turn m about its own axis a."""

    axis: Axis = None
    degrees: Expr = None
    NUMBERS: ClassVar[tuple] = ("degrees",)


@dataclass
class Copy(Command):
    """``copy m1 m2``: m1 gets m2's position and orientation."""

    source: str = ""
    READS: ClassVar[tuple] = ("source",)
    CREATES: ClassVar[bool] = True


@dataclass
class Chord(Command):
    """``chord NEW J T S DELTA``: Plug-in Gait's joint-centre construction (see frames.chord)."""

    j: str = ""
    t: str = ""
    s: str = ""
    delta: Expr = None
    READS: ClassVar[tuple] = ("j", "t", "s")
    NUMBERS: ClassVar[tuple] = ("delta",)
    CREATES: ClassVar[bool] = True


MARKER_COMMANDS = {
    "position": Position,
    "move": Move,
    "orient": Orient,
    "rotate": Rotate,
    "copy": Copy,
    "chord": Chord,
}


@dataclass
class Param:
    """``param NAME VALUE``: a named number; VALUE may use earlier parameters."""

    name: str
    expr: Expr
    line: int
    column: int


@dataclass
class AngleOutput:
    """``angles NAME PROXIMAL DISTAL SEQ [sign=+-+] [order=123] [offset=a,b,c]``.

    output[i] = sign[i] * raw[order[i] - 1] + offset[i], with raw the angles of
    R_proximalᵀ R_distal in SEQ. ``PROXIMAL`` may be ``lab``.
    """

    name: str
    proximal: str | None
    distal: str
    sequence: str
    sign: tuple = (1, 1, 1)
    order: tuple = (0, 1, 2)
    offset: tuple = ()  # of Expr
    line: int = 0
    column: int = 0


@dataclass
class Lint:
    """A warning about a line that is accepted (e.g. the book's trailing punctuation)."""

    line: int
    column: int
    message: str
    severity: str = "warning"
    source: str = "<script>"

    def __str__(self) -> str:
        return f"{self.source}:{self.line}:{self.column}: {self.message}"


@dataclass
class Script:
    """A parsed script.

    Attributes
    ----------
    commands : list of Command
        Marker commands in order.
    params : dict of str to float
        Default value of every parameter (evaluated in order).
    param_defs : dict of str to Param
    units : str or None
        Declared length unit; None means "use the trial's".
    singular : str
        Script-wide default policy for ``orient``.
    tol : float or None
        Script-wide singular tolerance (None: the library default).
    joints : list of Joint
    angle_outputs : list of AngleOutput
    passes : list of str
        Pass names in order of appearance.
    warnings : list of Lint
    source : str
    text : str
    """

    commands: list = field(default_factory=list)
    params: dict = field(default_factory=dict)
    param_defs: dict = field(default_factory=dict)
    units: str | None = None
    singular: str = "flag"
    tol: float | None = None
    joints: list = field(default_factory=list)
    angle_outputs: list = field(default_factory=list)
    passes: list = field(default_factory=list)
    warnings: list = field(default_factory=list)
    source: str = "<script>"
    text: str = ""

    @property
    def lines(self) -> list:
        return self.text.splitlines()

    def pass_commands(self, name: str) -> list:
        """The commands of one pass."""
        return [c for c in self.commands if c.pass_name == str(name)]

    def defined(self) -> list:
        """Virtual markers the script makes, in order of creation."""
        seen = []
        for c in self.commands:
            if c.creates() and c.target not in seen:
                seen.append(c.target)
        return seen

    def joint(self, name: str):
        for j in self.joints:
            if j.name == name:
                return j
        return None

    def resolve_params(self, overrides: dict | None = None, subject: dict | None = None) -> dict:
        """Values of every parameter: overrides, else the trial's subject value, else the default.

        Parameters are evaluated in order, so a parameter's expression sees the
        resolved values of those above it.
        """
        overrides = dict(overrides or {})
        subject = subject or {}
        unknown = [k for k in overrides if k not in self.param_defs]
        if unknown:
            import difflib

            hint = difflib.get_close_matches(unknown[0], list(self.param_defs), n=1)
            more = f"; did you mean {hint[0]}?" if hint else ""
            known = ", ".join(self.param_defs) or "none"
            raise ScriptError(
                f"the script has no parameter {unknown[0]!r}{more} (parameters: {known})",
                source=self.source,
            )
        values = {}
        for name, p in self.param_defs.items():
            if name in overrides:
                values[name] = float(overrides[name])
            elif name in subject:
                values[name] = float(subject[name])
            else:
                values[name] = self.value(p.expr, values, p)
        return values

    def value(self, expr, values: dict, where) -> float:
        """Evaluate a number argument with these parameter values; an error names ``where``'s line."""
        try:
            return expr.evaluate(values)
        except ExprError as e:
            raise ScriptError(e.message, where.line, where.column, self.source) from None
