"""The Acclaim ASF/AMC reader lives in the package (mocaptutor.io.amc); the CMU tests import it from here."""
from mocaptutor.io.amc import euler, forward_kinematics, read_amc, read_asf  # noqa: F401
