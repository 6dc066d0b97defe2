"""mocaptutor: the simple motion processor, from markers to a moving skeleton.

The public API::

    import mocaptutor as mt
    script = mt.load_script("data/scripts/chapter_leg.mcs")
    trial = mt.read_c3d("walk.c3d")
    result = mt.run(script, trial)
    result.angles("rknee")
"""
from .errors import DataError, MocaptutorError, ScriptError, SingularError
from .trial import Event, Trial
from .script import lint, load_script, parse_script
from .runner import Result, SingularReport, Step, run

__version__ = "0.1.0"

__all__ = [
    "parse_script", "load_script", "lint", "run", "Result", "Step", "SingularReport",
    "Trial", "Event", "ScriptError", "SingularError", "DataError", "MocaptutorError", "__version__",
]
