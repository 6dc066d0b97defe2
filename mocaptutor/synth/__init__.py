"""A synthetic performer with ground truth, for testing and teaching the motion processor.

Real captures never come with the answer. Here a skeleton in the chapter's
conventions (section 13.5: +Y up, +Z back, +X right, inches; all angles zero is
the Frankenstein pose) is driven by known joint angles, markers are attached to
its segments at known offsets, and capture artefacts are added on purpose. The
processor's output can then be compared with the truth, and the parameters
of section 13.5.6 are known exactly.

>>> import mocaptutor as mt
>>> perf = mt.synth.perform("walk", seconds=1.0, noise_mm=1.0, seed=3)   # doctest: +SKIP
>>> perf.truth.angles("rknee")                                            # doctest: +SKIP

Modules: :mod:`.body` (skeleton, forward kinematics), :mod:`.anthropometry` (random
performers within human ranges), :mod:`.motions`,
:mod:`.markers` (marker sets, noise), :mod:`.perform` (truth, C3D files),
:mod:`.scripts` (the cluster script generator), :mod:`.report` (accuracy tables).
"""
from . import anthropometry
from .body import DEFAULT_DIMENSIONS, Body, Joint, Pose, forward_kinematics, local_angles
from .markers import MARKER_OFFSETS, Cluster, MarkerDef, clusters, corrupt, marker_set
from .motions import DEFAULT_SECONDS, LIMITS, MOTIONS
from .perform import Performance, Truth, load, perform, save, true_params

__all__ = [
    "anthropometry", "Body", "Joint", "Pose", "DEFAULT_DIMENSIONS", "forward_kinematics", "local_angles",
    "MarkerDef", "Cluster", "MARKER_OFFSETS", "marker_set", "clusters", "corrupt",
    "MOTIONS", "DEFAULT_SECONDS", "LIMITS",
    "perform", "Performance", "Truth", "true_params", "save", "load",
]
