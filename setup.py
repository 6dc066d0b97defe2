"""Build step that puts the shipped data and lessons into the package.

The repository keeps the data once, in ``data/``, and the lessons in ``notebooks/``.
Building a wheel (``pip install .``, ``pip wheel .``, ``python -m build``) copies
them into the package as ``mocaptutor/_data/`` and ``mocaptutor/_notebooks/``,
where :mod:`mocaptutor.paths` finds them through importlib.resources. An editable
install copies nothing: ``mocaptutor.paths`` then reads ``data/`` and
``notebooks/`` of the source tree. Everything else is in pyproject.toml.
"""
import os
import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
#: source directory in the repository -> directory inside the package, and which files go
SHIPPED = {"data": ("_data", "*"), "notebooks": ("_notebooks", "*.ipynb")}


def shipped_files(src: Path, pattern: str):
    """Files under ``src`` matching ``pattern``, leaving out hidden files, caches and checkpoints."""
    for path in sorted(src.rglob(pattern)):
        rel = path.relative_to(src)
        if path.is_file() and not any(part.startswith((".", "__pycache__")) for part in rel.parts):
            yield rel


class build_py_with_data(build_py):
    """build_py, then copy data/ and notebooks/ into the built package."""

    def run(self):
        super().run()
        if getattr(self, "editable_mode", False):
            return
        for src_name, (dest_name, pattern) in SHIPPED.items():
            src = HERE / src_name
            if not src.is_dir():
                raise SystemExit(f"setup.py: {src} is missing; the wheel would ship without it")
            dest = Path(self.build_lib) / "mocaptutor" / dest_name
            if dest.exists():
                shutil.rmtree(dest)
            for rel in shipped_files(src, pattern):
                (dest / rel).parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(src / rel, dest / rel)

    def get_outputs(self, include_bytecode=1):
        outputs = list(super().get_outputs(include_bytecode))
        for src_name, (dest_name, pattern) in SHIPPED.items():
            src = HERE / src_name
            if src.is_dir():
                outputs += [os.path.join(self.build_lib, "mocaptutor", dest_name, str(rel))
                            for rel in shipped_files(src, pattern)]
        return outputs


setup(cmdclass={"build_py": build_py_with_data})
