"""Writing outputs without losing anything.

Every writer of mocaptutor goes through :func:`atomic_output`:

- the data are written to a temporary file in the output's own directory
  (same file system, so the final rename is atomic) and moved into place with
  :func:`os.replace` only when writing succeeded;
- on any failure the temporary file is removed: no partial output is left and
  an existing file of that name is untouched;
- an output path that is one of the inputs (the same file, also through a
  symbolic link, a hard link or another spelling of the path) is refused before
  anything is written;
- an existing output that is read-only is refused, not replaced; a writable one
  that is replaced keeps its permission bits;
- the temporary file has a recognisable name, ``.NAME.mocaptutor-PID-XXXX.tmpEXT``.
  A writer killed outright (SIGKILL, power loss) cannot remove it, so the next
  write of the same output removes every such file whose process is gone.
"""
from __future__ import annotations

import contextlib
import glob
import os
import re
import stat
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


_TMP_TAG = ".mocaptutor-"


def _temp_prefix(path) -> str:
    return "." + os.path.basename(path) + _TMP_TAG


def _alive(pid: int) -> bool:
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # e.g. PermissionError: it exists but belongs to someone else
        return True
    return True


def remove_stale_temporaries(path) -> list:
    """Remove the temporary files a killed writer of ``path`` left behind; returns their paths.

    Only files named like :func:`atomic_output`'s temporaries of this very output
    (``.NAME.mocaptutor-PID-...``) whose process ``PID`` no longer runs are removed.
    """
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    prefix = _temp_prefix(path)
    removed = []
    for tmp in glob.glob(os.path.join(glob.escape(directory), glob.escape(prefix) + "*")):
        m = re.match(r"(\d+)-", os.path.basename(tmp)[len(prefix):])
        if m is None or _alive(int(m.group(1))):
            continue
        with contextlib.suppress(OSError):
            os.unlink(tmp)
            removed.append(tmp)
    return removed


def _check_destination(path):
    """Refuse to replace a read-only file; return the mode a replacement keeps (None: a new file)."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return None
    except OSError as exc:
        raise DataError(f"{path}: cannot check the output: {exc.strerror or exc}") from None
    if not stat.S_ISREG(st.st_mode):
        return None
    mode = stat.S_IMODE(st.st_mode)
    if not mode & 0o222 or not os.access(path, os.W_OK):
        raise DataError(f"{path}: the file is read-only; it is not replaced (make it writable, "
                        "or write to another name)")
    return mode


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
    keep_mode = _check_destination(path)
    if suffix is None:
        suffix = os.path.splitext(path)[1]
    remove_stale_temporaries(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=_temp_prefix(path) + f"{os.getpid()}-", suffix=".tmp" + suffix,
                                   dir=directory)
    except OSError as exc:
        raise DataError(f"{path}: cannot write in {directory}: {exc.strerror or exc}") from None
    os.close(fd)
    try:
        yield tmp
        if not os.path.exists(tmp):
            raise DataError(f"{path}: the writer produced no file")
        # a replaced file keeps its mode; a new one gets the usual permissions (mkstemp makes 0600)
        if keep_mode is None:
            umask = os.umask(0)
            os.umask(umask)
            keep_mode = 0o666 & ~umask
        os.chmod(tmp, keep_mode)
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
