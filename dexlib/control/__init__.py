"""The controllers of the comparison (Sec. VI-B), one file each, one interface.

Each is a small object with ``reset(x_o0)`` and ``step(t, meas, terms) -> F``: from a
:class:`Measurement` and the nominal grasp terms (:class:`dexlib.model.dynamics.GraspTerms`, which
the manipulation controller shares) it returns the desired object wrench F.  The
manipulation controller (QP (19) + tau = J_h^T f, :mod:`dexlib.control.forceopt`) and the simulation
(:mod:`dexlib.sim`) are the same for all of them.

- :class:`DualStage`   K (mu-synthesis) + feedback linearization (13): the paper's controller
- :class:`RobustNoFL`  a robust controller on Eq. (12), without feedback linearization (Fig. 7)
- :class:`DOB`         disturbance-observer-based tracking control, after Liu & Peng (Fig. 9)
- :class:`MIC`         modified impedance control (Fig. 10)
- ``dual_stage_hinf``   the dual-stage loop with a plain H-infinity K (beyond the paper); and
  ``dual_stage_printed``, the dual-stage loop with D-K on the weights as printed

Each module registers its variants in :mod:`dexlib.control.registry`, the one list of
controllers.
"""
from . import registry
from .base import Measurement, Reference, StepReference
# registration order is the order of the rows in every table: the paper's controller first
from .dual_stage import DualStage
from .robust_no_fl import RobustNoFL
from .dob import DOB, DOBGains, dob_gains
from .mic import MIC
from . import hinf  # noqa: F401  (registers dual_stage_hinf)
from .registry import Controller, register

__all__ = ["Measurement", "Reference", "StepReference", "DOB", "DOBGains", "dob_gains", "DualStage",
           "MIC", "RobustNoFL", "Controller", "register", "registry"]
