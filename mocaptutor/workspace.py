"""A student's folder of lessons: copying the notebooks, keeping their changes, starting Jupyter.

:func:`copy_lessons` copies the shipped notebooks (:func:`mocaptutor.paths.notebooks_dir`)
into a folder and records the SHA-256 of each copy in ``.mocaptutor-lessons.json``
there. That record is how a later run tells a notebook the student has changed
(its hash differs from the one recorded) from one that is still as copied:

- the first run into a folder copies every lesson;
- a later run copies nothing and says what ``update=True`` would do;
- ``update=True`` adds lessons that are not there and refreshes the ones that
  are still as copied but have a newer shipped version;
- a changed notebook, or a file of the same name that was not copied here, is
  never overwritten, and every run names it.

:func:`launch` starts JupyterLab (or Notebook 7) in the folder, with
``--allow-root`` when run as root, as in containers and classroom servers.
The notebooks need nothing from the folder: they find the data through the package.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import sys
from dataclasses import dataclass, field
from pathlib import Path

from .errors import DataError

__all__ = ["MANIFEST", "LessonsReport", "copy_lessons", "jupyter_command", "launch"]

#: The file in a lessons folder that records what was copied.
MANIFEST = ".mocaptutor-lessons.json"


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@dataclass
class LessonsReport:
    """What :func:`copy_lessons` did, notebook by notebook (file names).

    Attributes
    ----------
    directory : Path
    copied : list of str
        Copied now (the first run, or new lessons with ``update``).
    refreshed : list of str
        Replaced by a newer shipped version; they were still as copied.
    kept : list of str
        Changed since they were copied: left alone.
    foreign : list of str
        Files of a lesson's name that were here before and differ from it: left alone.
    current : list of str
        Already the same as the shipped version.
    to_add, to_refresh : list of str
        What ``update=True`` would add or refresh (only without ``update``).
    """

    directory: Path
    copied: list = field(default_factory=list)
    refreshed: list = field(default_factory=list)
    kept: list = field(default_factory=list)
    foreign: list = field(default_factory=list)
    current: list = field(default_factory=list)
    to_add: list = field(default_factory=list)
    to_refresh: list = field(default_factory=list)

    @property
    def first(self) -> Path | None:
        """The first lesson in the folder (the one Jupyter opens)."""
        names = sorted(self.copied + self.refreshed + self.kept + self.foreign + self.current)
        return self.directory / names[0] if names else None

    def lines(self) -> list:
        """What happened, in a few lines for the terminal."""
        d = self.directory
        out = []
        if self.copied:
            names = f": {', '.join(self.copied)}" if len(self.copied) <= 3 else ""
            out.append(f"{d}: copied {len(self.copied)} lesson{'s' * (len(self.copied) != 1)}{names}")
        if self.refreshed:
            out.append(f"{d}: refreshed {len(self.refreshed)} you had not changed: {', '.join(self.refreshed)}")
        for name in self.kept:
            out.append(f"{d / name}: changed since it was copied; left alone (rename it and run "
                       f"`mocaptutor lessons {d} --update` to get the shipped version beside it)")
        for name in self.foreign:
            out.append(f"{d / name}: was here before and is not the shipped lesson; left alone")
        if self.to_add or self.to_refresh:
            what = []
            if self.to_add:
                what.append(f"add {', '.join(self.to_add)}")
            if self.to_refresh:
                what.append(f"refresh {', '.join(self.to_refresh)} (unchanged by you)")
            out.append(f"{d}: `mocaptutor lessons {d} --update` would {' and '.join(what)}")
        if self.current and not (self.copied or self.refreshed):
            out.append(f"{d}: {len(self.current)} lesson{'s' * (len(self.current) != 1)} as shipped")
        return out


def _read_manifest(path: Path) -> dict:
    if not path.exists():
        return {}
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        return {str(k): str(v) for k, v in dict(data.get("notebooks", {})).items()}
    except (OSError, ValueError, TypeError, AttributeError) as exc:
        raise DataError(f"{path}: cannot read the record of copied lessons ({exc}); "
                        f"move it away to start the record again (no notebook will be overwritten)") from None


def _copy(src: Path, dst: Path) -> None:
    from .io.safe import atomic_output

    with atomic_output(dst, suffix=".ipynb") as tmp:
        shutil.copyfile(src, tmp)


def copy_lessons(directory, update: bool = False) -> LessonsReport:
    """Copy the shipped lesson notebooks into ``directory``, never over a changed one.

    Parameters
    ----------
    directory : str or os.PathLike
        Created if missing.
    update : bool
        Add lessons that are missing and refresh those still as copied.

    Returns
    -------
    LessonsReport

    Raises
    ------
    DataError
        When ``directory`` is a file, or the installation has no notebooks.
    """
    from . import __version__
    from .io.safe import write_text
    from .paths import notebooks_dir

    shipped = sorted(notebooks_dir().glob("*.ipynb"))
    d = Path(directory)
    if d.exists() and not d.is_dir():
        raise DataError(f"{d}: is a file; the lessons need a folder")
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise DataError(f"{d}: cannot make the folder: {exc.strerror or exc}") from None
    record_path = d / MANIFEST
    fresh = not record_path.exists()
    record = _read_manifest(record_path)
    report = LessonsReport(directory=d)
    for src in shipped:
        name, new = src.name, _sha256(src)
        dst = d / name
        if not dst.exists():
            if fresh or update:
                _copy(src, dst)
                record[name] = new
                report.copied.append(name)
            else:
                report.to_add.append(name)
            continue
        now = _sha256(dst)
        if now == new:
            record[name] = new
            report.current.append(name)
        elif record.get(name) == now:  # as we copied it; the shipped one is newer
            if update:
                _copy(src, dst)
                record[name] = new
                report.refreshed.append(name)
            else:
                report.to_refresh.append(name)
        elif name in record:
            report.kept.append(name)
        else:
            report.foreign.append(name)
    text = json.dumps({"mocaptutor": __version__, "notebooks": dict(sorted(record.items()))}, indent=1) + "\n"
    write_text(record_path, text)
    return report


def jupyter_command(notebook: bool = False, first=None, extra=()) -> list:
    """The command that starts JupyterLab (or Notebook 7) with this Python.

    Parameters
    ----------
    notebook : bool
        Notebook 7 instead of JupyterLab.
    first : path, optional
        A notebook to open (a name relative to the folder Jupyter starts in).
    extra : sequence of str
        More options for Jupyter (``--no-browser``, ``--port=8890``, ``--ip=0.0.0.0``...).

    Returns
    -------
    list of str
        ``[python, '-m', 'jupyterlab', ...]``, with ``--allow-root`` when this
        process runs as root (Jupyter refuses to start as root without it).
    """
    cmd = [sys.executable, "-m", "notebook" if notebook else "jupyterlab"]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        cmd.append("--allow-root")
    cmd += list(extra)
    if first is not None:
        cmd.append(os.fspath(first))
    return cmd


def launch(directory, notebook: bool = False, first=None, extra=()) -> int:
    """Start Jupyter in ``directory`` (this process becomes Jupyter where the system allows).

    Returns
    -------
    int
        Jupyter's exit status (only where the process cannot be replaced).

    Raises
    ------
    DataError
        When JupyterLab (or Notebook) is not installed in this Python.
    """
    import importlib.util

    module = "notebook" if notebook else "jupyterlab"
    if importlib.util.find_spec(module) is None:
        raise DataError(f"{module} is not installed in this Python ({sys.executable}); "
                        f"`pip install {module}`, or open the notebooks in {directory} with another Jupyter")
    rel = Path(first).name if first is not None else None
    cmd = jupyter_command(notebook=notebook, first=rel, extra=extra)
    print(f"{directory}: starting {'Notebook' if notebook else 'JupyterLab'}: {' '.join(cmd[2:])}", file=sys.stderr)
    sys.stdout.flush()
    sys.stderr.flush()
    if os.name == "posix":
        os.chdir(directory)
        os.execv(cmd[0], cmd)  # Ctrl-C and the exit status are Jupyter's own
    import subprocess

    return subprocess.call(cmd, cwd=os.fspath(directory))
