"""Reading scripts: one command per line.

The grammar is the chapter's (section 13.5.1): a command name, then its
arguments separated by spaces; marker names, numbers and two-character axis
names. mocaptutor adds declarations (``units``, ``param``, ``singular``,
``pass``, ``joint``, ``angles``), ``#`` comments, ``name=value`` options, and
expressions wherever a number goes (parenthesise an expression that has spaces).

Every problem is a :class:`~mocaptutor.errors.ScriptError` with the line and
column, and words a student can act on.
"""
from __future__ import annotations

import difflib
import os
import re
from pathlib import Path

from ..errors import ScriptError
from ..frames import parse_axis
from ..singular import POLICIES, check_tol
from ..trial import normalize_units
from ..angles import check_sequence
from .commands import (
    MARKER_COMMANDS,
    AngleOutput,
    Chord,
    Copy,
    Joint,
    Lint,
    Move,
    Orient,
    Param,
    Position,
    Rotate,
    Script,
)
from .expr import FUNCTIONS, CONSTANTS, ExprError, parse_expr

NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
AXIS_RE = re.compile(r"[xyzXYZ][+-]\Z")
DECLARATIONS = ("units", "param", "singular", "pass", "joint", "angles")
KEYWORDS = tuple(MARKER_COMMANDS) + DECLARATIONS
MAX_LINE = 2000

_USAGE = {
    "position": "position NEW FROM TO PORTION   (e.g. position root RHIP LHIP .5)",
    "move": "move MARKER X Y Z   (e.g. move rhips 6 0 0)",
    "orient": "orient MARKER AIM AXIS1 TOWARDS AXIS2   (e.g. orient rknee RANK y- RHIP z+)",
    "rotate": "rotate MARKER AXIS DEGREES   (e.g. rotate root x+ 45)",
    "copy": "copy NEW SOURCE   (e.g. copy pelvis root)",
    "chord": "chord NEW J T S DELTA   (e.g. chord RKJC RKNE RHJC RTHI (KneeWidth/2 + 7))",
    "units": "units in|mm|cm|m",
    "param": "param NAME VALUE   (e.g. param thigh 15)",
    "singular": "singular flag|hold|error [tol=0.001]",
    "if": "any marker command may end with if=NAME[,NAME] or unless=NAME[,NAME]",
    "pass": "pass NAME   (e.g. pass 2)",
    "joint": "joint CHILD [PARENT] [SEQUENCE]   (e.g. joint rknee rhips ZXY)",
    "angles": "angles NAME PROXIMAL DISTAL SEQUENCE [sign=+++] [order=123] [offset=0,0,0]",
}


class _Tok:
    __slots__ = ("text", "col")

    def __init__(self, text, col):
        self.text = text
        self.col = col

    def __repr__(self):  # pragma: no cover - debugging aid
        return f"{self.text}@{self.col}"


def tokenize(line: str, lineno: int, source: str):
    """Split a line into tokens with 1-based columns; parentheses keep spaces inside one token."""
    toks = []
    i, n = 0, len(line)
    while i < n:
        ch = line[i]
        if ch == "#":
            break
        if ch.isspace():
            i += 1
            continue
        start = i
        depth = 0
        while i < n:
            ch = line[i]
            if ch == "#" and depth == 0:
                break
            if ch == "(":
                depth += 1
            elif ch == ")":
                depth -= 1
                if depth < 0:
                    raise ScriptError("a ')' without its '('", lineno, i + 1, source)
            elif ch.isspace() and depth == 0:
                break
            i += 1
        if depth > 0:
            raise ScriptError("a '(' is not closed on this line", lineno, start + 1, source)
        toks.append(_Tok(line[start:i], start + 1))
    return toks


def parse_script(text: str, source: str = "<script>") -> Script:
    """Parse a script's text.

    Parameters
    ----------
    text : str
    source : str
        Name used in messages (a file name).

    Returns
    -------
    Script

    Raises
    ------
    ScriptError
        With ``.line``, ``.column`` and ``.message``.
    """
    if not isinstance(text, str):
        raise ScriptError("a script is text", source=source)
    if text.startswith("\ufeff"):  # a byte-order mark some editors write first: not part of line 1
        text = text[1:]
    return _Parser(text, source).parse()


def load_script(path) -> Script:
    """Read and parse a script file (UTF-8), or a shipped script by name.

    Parameters
    ----------
    path : str or os.PathLike
        A script file; where no such file exists, a bare name (``'chapter_leg'``,
        with or without ``.mcs``) is the shipped script of that name. A file
        always wins; ``script.source`` says which was read.
    """
    p = Path(path)
    if not p.exists():
        from ..paths import is_name, shipped_scripts

        name = str(path)
        if is_name(name):
            scripts = shipped_scripts()
            stem = name[:-4] if name.endswith(".mcs") else name
            if stem not in scripts:
                raise ScriptError(f"no such script file, and no shipped script of that name (shipped scripts: "
                                  f"{', '.join(scripts)})", source=name)
            p = scripts[stem]
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ScriptError(f"not a text file (byte {exc.start} is not UTF-8)", source=str(p)) from None
    except OSError as exc:
        raise ScriptError(f"cannot read the script: {exc.strerror or exc}", source=str(p)) from None
    return parse_script(text, source=str(p))


def as_script(script) -> Script:
    """A Script as it is; a script file's path (str or PathLike) read; any other text parsed."""
    if isinstance(script, Script):
        return script
    if isinstance(script, os.PathLike) or (isinstance(script, str) and "\n" not in script
                                           and os.path.isfile(script)):
        return load_script(script)
    if isinstance(script, str):
        return parse_script(script)
    raise TypeError("script must be a Script, a script file or a script's text")


class _Parser:
    def __init__(self, text, source):
        self.text = text
        self.source = source
        self.script = Script(source=source, text=text)
        self.pass_name = "1"
        self.made = {}  # virtual marker -> line where first made
        self.made_later = {}
        self._joint_names = set()
        self._angle_names = set()

    def err(self, msg, line, col):
        return ScriptError(msg, line, col, self.source)

    def parse(self):
        lines = self.text.splitlines()
        # where each virtual marker is first made, to tell "used before it exists"
        for n, raw in enumerate(lines, 1):
            try:
                toks = tokenize(raw[:MAX_LINE], n, self.source)
            except ScriptError:
                continue
            if len(toks) >= 2 and toks[0].text.lower() in ("position", "copy", "chord"):
                self.made_later.setdefault(toks[1].text.rstrip(",."), n)
        for n, raw in enumerate(lines, 1):
            if len(raw) > MAX_LINE:
                raise self.err(f"line longer than {MAX_LINE} characters", n, MAX_LINE)
            if "\x00" in raw:
                raise self.err("the line holds a NUL character", n, raw.index("\x00") + 1)
            toks = tokenize(raw, n, self.source)
            if not toks:
                continue
            self._strip_punctuation(toks, n)
            if not toks:
                continue
            self._line(toks, n, raw)
        s = self.script
        if not s.passes and s.commands:
            s.passes = ["1"]
        self._check_joints()
        return s

    def _strip_punctuation(self, toks, n):
        last = toks[-1]
        t = last.text
        if t and t[-1] in ",." and not t.endswith(")") and len(t) >= 1:
            mark = t[-1]
            stripped = t[:-1]
            self.script.warnings.append(
                Lint(n, last.col + len(t) - 1,
                     f"trailing {mark!r} is book punctuation; it is ignored", source=self.source)
            )
            if stripped:
                last.text = stripped
            else:
                toks.pop()

    # --- one line -------------------------------------------------------------------------
    def _line(self, toks, n, raw):
        head = toks[0]
        word = head.text.lower()
        args = toks[1:]
        if word in MARKER_COMMANDS:
            allowed = ("if", "unless") + (("policy", "fallback", "tol") if word == "orient" else ())
            pos, self._opts = self._split_options(args, allowed, n)
            cmd = getattr(self, "_" + word)(pos, n, head, raw.strip())
            for key in ("if", "unless"):
                if key in self._opts:
                    tok = self._opts[key]
                    names = tuple(self._name(_Tok(t, tok.col), n) for t in tok.text.split(","))
                    setattr(cmd, "when" if key == "if" else "unless", names)
            self.script.commands.append(cmd)
            if word in ("position", "copy", "chord"):
                self.made.setdefault(cmd.target, n)
            return
        if word in DECLARATIONS:
            getattr(self, "_decl_" + word)(args, n, head)
            return
        close = difflib.get_close_matches(word, KEYWORDS, n=1, cutoff=0.6)
        hint = f"; did you mean {close[0]}?" if close else ""
        raise self.err(
            f"unknown command {head.text!r}{hint} (commands: {', '.join(KEYWORDS)})", n, head.col
        )

    def _split_options(self, args, allowed, n):
        pos, opts = [], {}
        for t in args:
            if "=" in t.text and not t.text.startswith("("):
                key, _, value = t.text.partition("=")
                key = key.lower()
                if key not in allowed:
                    raise self.err(
                        f"unknown option {key!r}" + (f"; options here: {', '.join(allowed)}" if allowed
                                                      else "; this command takes no options"),
                        n, t.col)
                if key in opts:
                    raise self.err(f"option {key!r} given twice", n, t.col)
                if not value:
                    raise self.err(f"option {key!r} needs a value after '='", n, t.col)
                opts[key] = _Tok(value, t.col + len(key) + 1)
            else:
                if opts:
                    raise self.err("options (name=value) go after the other arguments", n, t.col)
                pos.append(t)
        return pos, opts

    def _count(self, word, args, want, n, head):
        if len(args) != want:
            where = args[want].col if len(args) > want else (args[-1].col if args else head.col)
            raise self.err(
                f"{word} takes {want} argument{'s' if want != 1 else ''}, got {len(args)}: "
                f"{_USAGE[word]}", n, where)

    def _name(self, tok, n, what="marker"):
        t = tok.text
        if not NAME_RE.match(t):
            if AXIS_RE.match(t):
                raise self.err(f"expected a {what} name here, not the axis {t!r}", n, tok.col)
            if _is_number(t):
                raise self.err(f"expected a {what} name here, not the number {t!r}", n, tok.col)
            raise self.err(
                f"{t!r} is not a valid {what} name (letters, digits and _, starting with a letter)",
                n, tok.col)
        if t.lower() in KEYWORDS:
            raise self.err(f"{t!r} is a command word and cannot name a {what}", n, tok.col)
        return t

    def _read(self, tok, n):
        """A marker that is read: it must not be one the script makes only later."""
        name = self._name(tok, n)
        if name not in self.made and name in self.made_later:
            raise self.err(
                f"marker {name!r} is used before it exists: it is made at line {self.made_later[name]}",
                n, tok.col)
        return name

    def _existing(self, tok, n, word):
        """The target of move/orient/rotate: a virtual marker made above."""
        name = self._name(tok, n)
        if name not in self.made:
            if name in self.made_later:
                raise self.err(
                    f"{word} {name}: {name!r} does not exist yet; it is made at line "
                    f"{self.made_later[name]}", n, tok.col)
            close = difflib.get_close_matches(name, list(self.made), n=1)
            hint = f"; did you mean {close[0]}?" if close else ""
            raise self.err(
                f"{word} {name}: {name!r} is not a virtual marker made above{hint} "
                "(make it first with position or copy; captured markers cannot be moved)",
                n, tok.col)
        return name

    def _axis(self, tok, n):
        try:
            return parse_axis(tok.text)
        except ValueError:
            raise self.err(
                f"{tok.text!r} is not an axis; write one of x+ x- y+ y- z+ z-", n, tok.col) from None

    def _expr(self, tok, n):
        try:
            e = parse_expr(tok.text)
        except ExprError as exc:
            raise self.err(exc.message, n, tok.col + exc.offset) from None
        for name in sorted(e.names):
            if name not in self.script.param_defs:
                close = difflib.get_close_matches(name, list(self.script.param_defs), n=1)
                hint = f"; did you mean {close[0]}?" if close else ""
                col = tok.col + max(tok.text.find(name), 0)
                raise self.err(
                    f"undefined parameter {name!r}{hint} (declare it with: param {name} VALUE)",
                    n, col)
        try:
            e.evaluate(self.script.params)
        except ExprError as exc:
            raise self.err(exc.message, n, tok.col) from None
        return e

    # --- marker commands -------------------------------------------------------------------
    def _base(self, n, head, raw):
        return dict(line=n, column=head.col, text=raw, pass_name=self.pass_name)

    def _position(self, args, n, head, raw):
        self._count("position", args, 4, n, head)
        target = self._name(args[0], n)
        m2 = self._read(args[1], n)
        m3 = self._read(args[2], n)
        return Position(target=target, m2=m2, m3=m3, t=self._expr(args[3], n), **self._base(n, head, raw))

    def _move(self, args, n, head, raw):
        self._count("move", args, 4, n, head)
        target = self._existing(args[0], n, "move")
        offset = tuple(self._expr(t, n) for t in args[1:4])
        return Move(target=target, offset=offset, **self._base(n, head, raw))

    def _rotate(self, args, n, head, raw):
        self._count("rotate", args, 3, n, head)
        target = self._existing(args[0], n, "rotate")
        return Rotate(target=target, axis=self._axis(args[1], n), degrees=self._expr(args[2], n),
                      **self._base(n, head, raw))

    def _copy(self, args, n, head, raw):
        self._count("copy", args, 2, n, head)
        return Copy(target=self._name(args[0], n), source=self._read(args[1], n), **self._base(n, head, raw))

    def _chord(self, args, n, head, raw):
        self._count("chord", args, 5, n, head)
        target = self._name(args[0], n)
        j, t, s = (self._read(a, n) for a in args[1:4])
        return Chord(target=target, j=j, t=t, s=s, delta=self._expr(args[4], n), **self._base(n, head, raw))

    def _orient(self, pos, n, head, raw):
        opts = self._opts
        self._count("orient", pos, 5, n, head)
        is_ax = [bool(AXIS_RE.match(t.text)) for t in pos]
        if is_ax[2] and is_ax[4] and not is_ax[1] and not is_ax[3]:
            form = "chapter-example"  # orient m1 m2 a1 m3 a2
            m2t, a1t, m3t, a2t = pos[1], pos[2], pos[3], pos[4]
        elif is_ax[1] and is_ax[3] and not is_ax[2] and not is_ax[4]:
            form = "chapter-syntax"  # orient m1 a1 m2 a2 m3
            a1t, m2t, a2t, m3t = pos[1], pos[2], pos[3], pos[4]
        else:
            # point at the first token that is not where an axis should be
            bad = next((t for t, ok in zip((pos[2], pos[4]), (is_ax[2], is_ax[4])) if not ok), pos[2])
            if not AXIS_RE.match(bad.text) and len(bad.text) == 2 and bad.text[1] in "+-":
                raise self.err(f"{bad.text!r} is not an axis; write one of x+ x- y+ y- z+ z-", n, bad.col)
            raise self.err(
                "orient needs two axes: " + _USAGE["orient"]
                + "; the order orient MARKER AXIS1 AIM AXIS2 TOWARDS works too", n, bad.col)
        target = self._existing(pos[0], n, "orient")
        m2 = self._read(m2t, n)
        m3 = self._read(m3t, n)
        a1 = self._axis(a1t, n)
        a2 = self._axis(a2t, n)
        if a1.index == a2.index:
            raise self.err(
                f"orient uses the letter {a1.letter} twice ({a1t.text} and {a2t.text}): the two axes "
                "must be different letters", n, a2t.col)
        policy = fallback = tol = None
        if "policy" in opts:
            policy = opts["policy"].text.lower()
            if policy not in POLICIES:
                raise self.err(f"unknown singular policy {policy!r}; use one of {', '.join(POLICIES)}",
                               n, opts["policy"].col)
        if "fallback" in opts:
            fallback = self._read(opts["fallback"], n)
            if policy not in (None, "fallback"):
                raise self.err("fallback= goes with policy=fallback (or no policy)", n, opts["fallback"].col)
            policy = "fallback"
        elif policy == "fallback":
            raise self.err("policy=fallback needs a marker: add fallback=NAME", n, opts["policy"].col)
        if "tol" in opts:
            tol = self._expr(opts["tol"], n)
            self._tol(tol.evaluate(self.script.params), n, opts["tol"].col)
        return Orient(target=target, m2=m2, a1=a1, m3=m3, a2=a2, policy=policy, fallback=fallback,
                      tol=tol, form=form, **self._base(n, head, raw))

    # --- declarations ----------------------------------------------------------------------
    def _decl_units(self, args, n, head):
        self._count("units", args, 1, n, head)
        if self.script.units is not None:
            raise self.err("units are declared twice", n, head.col)
        try:
            self.script.units = normalize_units(args[0].text)
        except ValueError:
            raise self.err(f"unknown unit {args[0].text!r}; use in, mm, cm or m", n, args[0].col) from None

    def _decl_param(self, args, n, head):
        if len(args) < 2:
            raise self.err(f"param needs a name and a value: {_USAGE['param']}", n,
                           args[-1].col if args else head.col)
        name = self._name(args[0], n, "parameter")
        if name in FUNCTIONS or name in CONSTANTS:
            raise self.err(f"{name!r} is a built-in function or constant; choose another name", n, args[0].col)
        if name in self.script.param_defs:
            raise self.err(f"parameter {name!r} is declared twice (first at line "
                           f"{self.script.param_defs[name].line})", n, args[0].col)
        rest = args[1:]
        joined = _Tok(" ".join(t.text for t in rest), rest[0].col)
        if len(rest) > 1:
            joined = _Tok("(" + joined.text + ")", rest[0].col - 1)
        e = self._expr(joined, n)
        self.script.param_defs[name] = Param(name, e, n, args[0].col)
        self.script.params[name] = e.evaluate(self.script.params)

    def _decl_singular(self, args, n, head):
        pos, opts = self._split_options(args, ("tol",), n)
        self._count("singular", pos, 1, n, head)
        policy = pos[0].text.lower()
        if policy not in ("flag", "hold", "error"):
            extra = " (a fallback marker is chosen per orient: fallback=NAME)" if policy == "fallback" else ""
            raise self.err(f"unknown singular policy {pos[0].text!r}; use flag, hold or error{extra}",
                           n, pos[0].col)
        self.script.singular = policy
        if "tol" in opts:
            self.script.tol = self._tol(self._expr(opts["tol"], n).evaluate(self.script.params), n, opts["tol"].col)

    def _tol(self, value, n, col):
        try:
            return check_tol(value, "tol=")
        except ValueError as exc:
            raise self.err(str(exc), n, col) from None

    def _decl_pass(self, args, n, head):
        self._count("pass", args, 1, n, head)
        name = args[0].text
        if not re.match(r"[A-Za-z0-9_]+\Z", name):
            raise self.err(f"{name!r} is not a pass name (letters, digits, _)", n, args[0].col)
        if name in self.script.passes:
            raise self.err(f"pass {name} is declared twice", n, args[0].col)
        self.pass_name = name
        self.script.passes.append(name)

    def _decl_joint(self, args, n, head):
        if not 1 <= len(args) <= 3:
            raise self.err(f"joint takes 1 to 3 arguments: {_USAGE['joint']}", n,
                           args[3].col if len(args) > 3 else head.col)
        seq = "ZXY"
        rest = list(args)
        if len(rest) >= 2 and _looks_like_sequence(rest[-1].text):
            seq = self._sequence(rest.pop(), n)
        if len(rest) > 2:
            raise self.err(f"{rest[2].text!r}: expected an Euler sequence such as ZXY", n, rest[2].col)
        name = self._name(rest[0], n, "joint")
        parent = self._name(rest[1], n, "joint") if len(rest) == 2 else None
        if name in self._joint_names:
            raise self.err(f"joint {name!r} is declared twice", n, rest[0].col)
        self._joint_names.add(name)
        if parent == name:
            raise self.err(f"joint {name!r} cannot be its own parent", n, rest[1].col)
        self.script.joints.append(Joint(name, parent, seq, line=n, column=rest[0].col))

    def _decl_angles(self, args, n, head):
        pos, opts = self._split_options(args, ("sign", "order", "offset"), n)
        self._count("angles", pos, 4, n, head)
        name = self._name(pos[0], n, "output")
        prox = None if pos[1].text.lower() == "lab" else self._name(pos[1], n)
        dist = self._name(pos[2], n)
        seq = self._sequence(pos[3], n)
        sign = (1, 1, 1)
        order = (0, 1, 2)
        offset = ()
        if "sign" in opts:
            t = opts["sign"]
            if not re.match(r"[+-]{3}\Z", t.text):
                raise self.err("sign= takes three signs, e.g. sign=-++", n, t.col)
            sign = tuple(1 if c == "+" else -1 for c in t.text)
        if "order" in opts:
            t = opts["order"]
            if not re.match(r"[123]{3}\Z", t.text) or len(set(t.text)) != 3:
                raise self.err("order= takes 1, 2 and 3 in some order, e.g. order=132", n, t.col)
            order = tuple(int(c) - 1 for c in t.text)
        if "offset" in opts:
            t = opts["offset"]
            parts = t.text.split(",")
            if len(parts) != 3:
                raise self.err("offset= takes three numbers separated by commas, e.g. offset=-90,0,0", n, t.col)
            col = t.col
            offs = []
            for p in parts:
                offs.append(self._expr(_Tok(p, col), n))
                col += len(p) + 1
            offset = tuple(offs)
        if name in self._angle_names:
            raise self.err(f"angle output {name!r} is declared twice", n, pos[0].col)
        self._angle_names.add(name)
        self.script.angle_outputs.append(
            AngleOutput(name, prox, dist, seq, sign, order, offset, n, pos[0].col))

    def _sequence(self, tok, n):
        try:
            return check_sequence(tok.text)
        except ValueError as exc:
            raise self.err(str(exc), n, tok.col) from None

    def _check_joints(self):
        names = {j.name for j in self.script.joints}
        for j in self.script.joints:
            if j.parent is not None and j.parent not in names:
                raise self.err(f"joint {j.name!r} has parent {j.parent!r}, which is not a joint "
                               f"(add: joint {j.parent} ...)", j.line, j.column)
        # no cycles: walk up from each joint, stopping at a joint already known to reach a root
        # (so every joint is visited once: linear in the number of joints)
        parent = {j.name: j.parent for j in self.script.joints}
        rooted = set()
        for j in self.script.joints:
            path, on_path = [], set()
            k = j.name
            while k is not None and k not in rooted:
                if k in on_path:
                    raise self.err(f"the joints around {j.name!r} form a loop; a skeleton is a tree",
                                   j.line, j.column)
                on_path.add(k)
                path.append(k)
                k = parent.get(k)
            rooted.update(path)


def _is_number(t: str) -> bool:
    try:
        float(t)
        return True
    except ValueError:
        return False


def _looks_like_sequence(t: str) -> bool:
    return len(t) == 3 and all(c in "xyzXYZ" for c in t) and (t.isupper() or t.islower())
