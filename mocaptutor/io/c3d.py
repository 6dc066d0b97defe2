"""C3D files in and out, with ezc3d.

Reading gives a :class:`~mocaptutor.trial.Trial`: captured markers (and the
virtual points a capture program such as Vicon Nexus stored with them) go to
``trial.markers``; points that the file lists as model outputs (``POINT:ANGLES``,
``FORCES``, ``MOMENTS``, ``POWERS``, ...) go to ``trial.outputs``.

ezc3d is a C++ library. Before a file is handed to it, :func:`check_c3d` walks
the header and the parameter section in Python and checks that every count the
file declares fits in the bytes it really has, so that a truncated, random or
lying file becomes a :class:`~mocaptutor.errors.DataError` with a message
instead of a huge allocation, a silent zero-frame trial or a crash.

Writing (:func:`write_trial`, :func:`write_c3d`) always goes through
:mod:`mocaptutor.io.safe`: a temporary file in the output's directory is
renamed into place, and an output that is one of the inputs is refused.
"""
from __future__ import annotations

from .c3d_check import C3DLayout, dec_float, check_c3d  # noqa: F401
from .c3d_read import OUTPUT_GROUPS, point_labels, read_c3d  # noqa: F401
from .c3d_write import (  # noqa: F401
    ezc3d_from_points, set_param, write_ezc3d, angle_sources, axis_points, result_points, result_units,
    write_c3d, write_trial,
)

__all__ = ["check_c3d", "read_c3d", "write_trial", "write_c3d", "result_points", "axis_points", "point_labels",
           "OUTPUT_GROUPS", "C3DLayout"]
