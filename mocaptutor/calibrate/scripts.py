"""Fitted values written back into a script's ``param`` lines, with a note of how they were found."""
from __future__ import annotations

import os
import re

from ..errors import ScriptError
from ..script import parse_script
from ..script import as_script
from ._common import check_free

_BEGIN = "# --- calibration (mocaptutor, section 13.5.6) ---"
_END = "# --- end of calibration ---"


def _fmt(v: float) -> str:
    """A parameter value as written back into a script: 6 decimals, trailing zeros dropped."""
    s = f"{float(v):.6f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def fitted_script(script, values: dict, notes=()) -> str:
    """The script's text with new values in its ``param`` lines and a comment block at the top.

    Parameters
    ----------
    script : Script, path or text
    values : dict of str to float
        New values (other parameters keep their text).
    notes : iterable of str
        Lines for the comment block (how the values were found); a block written by an
        earlier calibration is replaced.

    Returns
    -------
    str
    """
    script = as_script(script)
    check_free(script, list(values))
    lines = script.text.splitlines()
    for name, v in values.items():
        p = script.param_defs[name]
        line = lines[p.line - 1]
        m = re.match(rf"^(\s*param\s+{re.escape(name)}\s+)(.*?)(\s*#.*)?$", line)
        if m is None:
            raise ScriptError(f"cannot rewrite the param line of {name}", p.line, p.column, script.source)
        old, new = m.group(2), _fmt(v)
        comment = m.group(3) or ""
        if comment and len(new) < len(old):
            new = new.ljust(len(old))
        lines[p.line - 1] = m.group(1) + new + comment
    if lines and lines[0].strip() == _BEGIN:
        try:
            end = lines.index(_END)
            lines = lines[end + 1:]
        except ValueError:
            pass
    block = [_BEGIN] + [("# " + n).rstrip() for t in notes for n in str(t).splitlines()] + [_END]
    text = "\n".join(block + lines) + "\n"
    parse_script(text, source=script.source)  # the result must still be a valid script
    return text


def write_fitted_script(path, script, values: dict, notes=(), inputs=()) -> str:
    """Write :func:`fitted_script` atomically to ``path`` (never over the script or ``inputs``).

    Returns the text written.
    """
    from ..io.safe import write_text

    script = as_script(script)
    text = fitted_script(script, values, notes)
    protect = list(inputs) + ([script.source] if script.source and os.path.exists(script.source) else [])
    write_text(path, text, inputs=protect)
    return text
