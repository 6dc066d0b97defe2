"""Writing outputs without losing anything.

Every writer of mocaptutor goes through :func:`atomic_output`:

- the data are written to a temporary file in the output's own directory
  (same file system, so the final rename is atomic) and moved into place with
  :func:`os.replace` only when writing succeeded;
- on any failure the temporary file is removed: no partial output is left and
  an existing file of that name is untouched;
- an output path that is one of the inputs (the same file, also through a
  symbolic link, a hard link or another spelling of the path) is refused before
  anything is written.
"""
from __future__ import annotations

import contextlib
import os
import tempfile

from ..errors import DataError


def same_file(a, b) -> bool:
    """True when paths ``a`` and ``b`` name the same file.

    Uses :func:`os.path.samefile` when both exist (catches hard and symbolic
    links), else compares the fully resolved paths.
    """
    a, b = os.fspath(a), os.fspath(b)
    try:
        if os.path.exists(a) and os.path.exists(b):
            return os.path.samefile(a, b)
    except OSError:
        pass
    return os.path.realpath(a) == os.path.realpath(b)


def refuse_overwrite(path, inputs) -> None:
    """Raise DataError if ``path`` is one of ``inputs``.

    Parameters
    ----------
    path : str or os.PathLike
        The output about to be written.
    inputs : iterable of str or os.PathLike
        Files that must not be overwritten. ``None`` entries are ignored.
    """
    for inp in inputs or ():
        if inp is None:
            continue
        if same_file(path, inp):
            raise DataError(f"{os.fspath(path)}: refusing to overwrite the input file {os.fspath(inp)}")


@contextlib.contextmanager
def atomic_output(path, inputs=(), suffix: str | None = None):
    """Context manager giving a temporary path that becomes ``path`` on success.

    Parameters
    ----------
    path : str or os.PathLike
        Final output file.
    inputs : iterable of path, optional
        Input files that ``path`` must not be (see :func:`refuse_overwrite`).
    suffix : str, optional
        Ending of the temporary file name (some writers, e.g. ezc3d, insist
        on ``.c3d``). Default: the extension of ``path``.

    Yields
    ------
    str
        Path of the temporary file to write. It is created empty; the writer
        may overwrite it.

    Raises
    ------
    DataError
        When ``path`` is an input, its directory does not exist, or it is a directory.

    Examples
    --------
    >>> import os, tempfile
    >>> d = tempfile.mkdtemp()
    >>> with atomic_output(os.path.join(d, "a.txt")) as tmp:
    ...     _ = open(tmp, "w").write("hello")
    >>> open(os.path.join(d, "a.txt")).read()
    'hello'
    """
    path = os.fspath(path)
    refuse_overwrite(path, inputs)
    directory = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(directory):
        raise DataError(f"{path}: the directory {directory} does not exist")
    if os.path.isdir(path):
        raise DataError(f"{path}: is a directory, expected a file name")
    if suffix is None:
        suffix = os.path.splitext(path)[1]
    try:
        fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp" + suffix, dir=directory)
    except OSError as exc:
        raise DataError(f"{path}: cannot write in {directory}: {exc.strerror or exc}") from None
    os.close(fd)
    try:
        yield tmp
        if not os.path.exists(tmp):
            raise DataError(f"{path}: the writer produced no file")
        # keep the usual permissions of a new file (mkstemp makes it 0600)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def write_text(path, text: str, inputs=()) -> None:
    """Write ``text`` to ``path`` atomically (UTF-8, ``\\n`` line ends)."""
    with atomic_output(path, inputs=inputs) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
