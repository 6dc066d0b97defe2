"""Number arguments: literals, named parameters and small arithmetic.

Wherever a script wants a number it may write an expression of the script's
parameters: ``-thigh``, ``2*knee_offset``, ``(InterAsisDistance/2 - 15)``,
``sin(radians(30))``. Expressions are read with Python's own ``ast`` parser and
evaluated by walking a small whitelist of node types, never with ``eval``.
"""
from __future__ import annotations

import ast
import math
from dataclasses import dataclass

#: Functions an expression may call.
FUNCTIONS = {
    "sin": lambda x: math.sin(x),
    "cos": lambda x: math.cos(x),
    "tan": lambda x: math.tan(x),
    "asin": lambda x: math.asin(x),
    "acos": lambda x: math.acos(x),
    "atan": lambda x: math.atan(x),
    "atan2": lambda y, x: math.atan2(y, x),
    "sqrt": lambda x: math.sqrt(x),
    "radians": lambda x: math.radians(x),
    "degrees": lambda x: math.degrees(x),
    "abs": lambda x: abs(x),
    "min": lambda *a: min(a),
    "max": lambda *a: max(a),
    # ifzero(a, b): a, or b where a is 0 ("0 means not measured", as subject parameters often say)
    "ifzero": lambda a, b: b if a == 0 else a,
}
CONSTANTS = {"pi": math.pi}
MAX_LENGTH = 500


class ExprError(Exception):
    """A problem inside an expression; ``offset`` is the 0-based column within it."""

    def __init__(self, message: str, offset: int = 0):
        super().__init__(message)
        self.message = message
        self.offset = offset


@dataclass(frozen=True)
class Expr:
    """A parsed number argument.

    Attributes
    ----------
    text : str
        As written.
    names : frozenset of str
        Parameters it reads.
    """

    text: str
    tree: ast.AST
    names: frozenset

    @property
    def is_constant(self) -> bool:
        return not self.names

    def evaluate(self, params: dict) -> float:
        """The value with ``params`` (name -> float); raises ExprError."""
        try:
            value = _eval(self.tree, params)
        except ExprError:
            raise
        except ZeroDivisionError:
            raise ExprError(f"division by zero in {self.text!r}") from None
        except (OverflowError, ValueError, TypeError) as exc:
            raise ExprError(f"cannot compute {self.text!r}: {exc}") from None
        if not math.isfinite(value):
            raise ExprError(f"{self.text!r} is not a finite number")
        return value

    def __str__(self) -> str:
        return self.text


def parse_expr(text: str) -> Expr:
    """Parse an expression; raises ExprError with the offending column."""
    if len(text) > MAX_LENGTH:
        raise ExprError(f"expression longer than {MAX_LENGTH} characters")
    try:
        tree = ast.parse(text.strip(), mode="eval").body
    except SyntaxError as exc:
        off = max((exc.offset or 1) - 1, 0)
        raise ExprError(f"{text!r} is not a number or an expression", off) from None
    except (ValueError, RecursionError, MemoryError):
        raise ExprError(f"{text!r} is not a number or an expression") from None
    names = set()
    try:
        _check(tree, names)
    except RecursionError:
        raise ExprError(f"{text!r} is nested too deeply") from None
    return Expr(text, tree, frozenset(names))


_BINOPS = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
    ast.Pow: lambda a, b: math.pow(a, b),
    ast.Mod: lambda a, b: math.fmod(a, b),
}


def _check(node, names):
    """Reject every node type an expression may not contain; collect parameter names."""
    col = getattr(node, "col_offset", 0)
    if isinstance(node, ast.Constant):
        if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
            raise ExprError(f"{node.value!r} is not a number", col)
        return
    if isinstance(node, ast.Name):
        if node.id in FUNCTIONS:
            raise ExprError(f"{node.id} is a function: write {node.id}(...)", col)
        if node.id not in CONSTANTS:
            names.add(node.id)
        return
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.UAdd, ast.USub)):
        _check(node.operand, names)
        return
    if isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
        _check(node.left, names)
        _check(node.right, names)
        return
    if isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
            fname = getattr(node.func, "id", "this")
            raise ExprError(
                f"{fname} is not a function mocaptutor knows; use one of {', '.join(FUNCTIONS)}", col
            )
        if node.keywords:
            raise ExprError("functions take plain arguments, no name=value", col)
        for a in node.args:
            _check(a, names)
        return
    raise ExprError("only numbers, parameter names, + - * / ** % ( ) and functions are allowed", col)


def _eval(node, params):
    if isinstance(node, ast.Constant):
        return float(node.value)
    if isinstance(node, ast.Name):
        if node.id in CONSTANTS:
            return CONSTANTS[node.id]
        try:
            return float(params[node.id])
        except KeyError:
            raise ExprError(f"undefined parameter {node.id!r}", node.col_offset) from None
    if isinstance(node, ast.UnaryOp):
        v = _eval(node.operand, params)
        return -v if isinstance(node.op, ast.USub) else v
    if isinstance(node, ast.BinOp):
        return float(_BINOPS[type(node.op)](_eval(node.left, params), _eval(node.right, params)))
    if isinstance(node, ast.Call):
        args = [_eval(a, params) for a in node.args]
        return float(FUNCTIONS[node.func.id](*args))
    raise ExprError("unexpected expression")  # pragma: no cover - _check rejects it first
