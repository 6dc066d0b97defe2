"""A code editor for scripts: CodeMirror 6 in the notebook, through anywidget.

CodeMirror is a well-kept editor with line numbers, undo and keyboard handling that
behave as students expect, and anywidget ships its front end prebuilt, so nothing is
built when mocaptutor is installed. The editor is one ES module bundled from exactly
pinned npm packages (``js/package.json``, ``js/package-lock.json``, entry ``js/src/editor.js``;
``cd js && npm ci && npm run build`` rebuilds it byte for byte); the built file
``js/editor.js`` and CodeMirror's MIT licence (``js/LICENSE-codemirror.txt``) ship with the
package.

>>> ed = CodeEditor(text="position root RHIP LHIP .5")   # doctest: +SKIP
>>> ed.error_line = 1                                   # doctest: +SKIP

Synced traits
-------------
text : str
    The editor's contents. Typing sends the text after ``debounce_ms`` of quiet (so a
    burst of keys arrives as one change); setting it from Python replaces the document,
    and that change is not sent back.
error_line : int
    1-based line to mark as wrong (0: none); the line gets the class ``mt-error-line``
    and its line number ``mt-error-gutter``.
warning_lines : list of int
    1-based lines with a lint warning (classes ``mt-warning-line``, ``mt-warning-gutter``).
step_line : int
    1-based line of the command a stepper stopped after (0: none): class ``mt-step-line``.
debounce_ms : int
    Quiet time before typed text is sent (150 ms).
height : str
    CSS height of the editor.
"""
from __future__ import annotations

from pathlib import Path

import anywidget
import traitlets

__all__ = ["CodeEditor", "BUNDLE"]

#: The built editor module.
BUNDLE = Path(__file__).with_name("js") / "editor.js"


class CodeEditor(anywidget.AnyWidget):
    """CodeMirror 6 with line numbers and an error mark (see the module text for the traits)."""

    _esm = BUNDLE
    text = traitlets.Unicode("").tag(sync=True)
    error_line = traitlets.Int(0).tag(sync=True)
    warning_lines = traitlets.List(traitlets.Int()).tag(sync=True)
    step_line = traitlets.Int(0).tag(sync=True)
    debounce_ms = traitlets.Int(150).tag(sync=True)
    height = traitlets.Unicode("420px").tag(sync=True)
