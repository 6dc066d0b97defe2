"""mocaptutor: the simple motion processor, from markers to a moving skeleton.

The public API::

    import mocaptutor as mt
    script = mt.load_script("chapter_leg")     # a shipped script by name, or any .mcs file
    trial = mt.data.trial("walk")              # a shipped trial; mt.read_c3d("my.c3d") for a file
    result = mt.run(script, trial)
    result.angles("rknee")

``mt.data`` names the shipped trials, ``mt.paths`` says where the shipped
files live. The sub-packages ``synth`` (a synthetic performer with ground truth), ``io``
(C3D, BVH, CSV), ``calibrate`` (section 13.5.6) and ``widgets`` (JupyterLab
views) are imported the first time they are used, so ``import mocaptutor``
stays quick: so are the core names below (``run``, ``Trial``, ``parse_script``, ...), so
that the command line can check its arguments before numpy is loaded.
"""
import importlib

from .errors import DataError, MocaptutorError, ScriptError, SingularError

__version__ = "0.1.0"

_LAZY_MODULES = ("synth", "io", "calibrate", "widgets", "measure", "skeleton", "frames", "angles", "trial",
                 "script", "runner", "frame_runner", "result",
                 "singular", "lessons", "paths", "data", "batch", "workspace", "ik")
_LAZY_NAMES = {"Event": "trial", "Trial": "trial", "lint": "script", "load_script": "script",
               "parse_script": "script", "Result": "runner", "SingularReport": "runner", "Step": "runner",
               "run": "runner", "read_c3d": "io", "write_c3d": "io", "write_bvh": "io", "write_csv": "io",
               "write_trial": "io", "write_result": "io"}


def __getattr__(name):
    if name in _LAZY_MODULES:
        return importlib.import_module(f".{name}", __name__)
    if name in _LAZY_NAMES:
        return getattr(importlib.import_module(f".{_LAZY_NAMES[name]}", __name__), name)
    raise AttributeError(f"module 'mocaptutor' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))


__all__ = [
    "parse_script", "load_script", "lint", "run", "Result", "Step", "SingularReport",
    "Trial", "Event", "ScriptError", "SingularError", "DataError", "MocaptutorError",
    "read_c3d", "write_c3d", "write_bvh", "write_csv", "write_trial", "write_result",
    "synth", "io", "calibrate", "widgets", "data", "paths", "ik", "__version__",
]
