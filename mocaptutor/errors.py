"""The errors mocaptutor raises. Each names where the problem is: file, line, column or frame."""
from __future__ import annotations


class MocaptutorError(Exception):
    """Base class of every error mocaptutor raises on purpose."""


class DataError(MocaptutorError):
    """Bad or unreadable input data (a C3D file, a trial); names the file and, where known, the frame."""


class ScriptError(MocaptutorError):
    """A problem in a script, at a line and column (both 1-based).

    Attributes
    ----------
    message : str
        What is wrong, in words a student understands.
    line, column : int
        Where (1-based); 0 when not tied to a place.
    source : str
        The script's file name, or ``'<script>'``.
    """

    def __init__(self, message: str, line: int = 0, column: int = 0, source: str = "<script>"):
        self.message = message
        self.line = line
        self.column = column
        self.source = source
        super().__init__(str(self))

    def __str__(self) -> str:
        if self.line:
            return f"{self.source}:{self.line}:{self.column}: {self.message}"
        return f"{self.source}: {self.message}"


class SingularError(ScriptError):
    """An ``orient`` met a singular frame under the ``error`` policy."""

    def __init__(self, message, line=0, column=0, source="<script>", frame=None):
        self.frame = frame
        super().__init__(message, line, column, source)
