"""Beyond the simple processor: inverse kinematics of the whole skeleton (after section 13.5.7).

Section 13.5.7 says the processor's pros and cons are the key to the more sophisticated
methods, and sections 13.5 and 13.5.6 name them: an optimisation that fits the whole skeleton
to all the markers at once. :func:`solve` is one. It takes the skeleton a script defines
(its ``joint`` lines and constant pass-2 bones), attaches every marker to one segment at a
constant offset, and finds, frame by frame, the root position and joint angles whose markers
come closest to the captured ones:

>>> import mocaptutor as mt
>>> walk = mt.synth.load("data/synthetic/walk.c3d")                        # doctest: +SKIP
>>> fit = mt.ik.solve("data/scripts/full_body.mcs", walk.trial,
...                   calibration="data/synthetic/calibration.c3d", known="truth")  # doctest: +SKIP
>>> fit.angles("rknee")      # (F, 3) as a Result gives them; fit.residual (F,) marker RMS  # doctest: +SKIP

Modules, one idea each:

- :mod:`.kinematics`: forward kinematics of one frame and its analytic Jacobian (:class:`Chain`);
- :mod:`.model`: the skeleton and the marker offsets (:func:`build_model`, :class:`Model`);
- :mod:`.solve`: the per-frame least-squares fit (:func:`solve`);
- :mod:`.fit`: what it returns (:class:`Fit`, a Result of the fitted joints, plus residuals);
- :mod:`.report`: ``python -m mocaptutor.ik.report``, the fit beside the processor on the
  synthetic performer (the README's table).
"""
from .fit import Fit
from .kinematics import Chain
from .model import Model, build_model
from .solve import solve

__all__ = ["solve", "build_model", "Model", "Fit", "Chain"]
