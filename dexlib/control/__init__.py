"""The controllers of the comparison (Sec. VI-B), one file each, one interface.

Each is a small object with ``reset(x_o0)`` and ``step(t, meas, terms) -> F``: from a
:class:`Measurement` and the nominal grasp terms (:class:`dexlib.dynamics.GraspTerms`, which
the manipulation controller shares) it returns the desired object wrench F.  The
manipulation controller (QP (19) + tau = J_h^T f, :mod:`dexlib.forceopt`) and the simulation
(:mod:`dexlib.sim`) are the same for all of them.

- :class:`DualStage`   K (mu-synthesis) + feedback linearization (13): the paper's controller
- :class:`RobustNoFL`  a robust controller on Eq. (12), without feedback linearization (Fig. 7)
- :class:`DOB`         disturbance-observer-based tracking control, after Liu & Peng (Fig. 9)
- :class:`MIC`         modified impedance control (Fig. 10)
"""
from .base import Measurement, Reference, StepReference
from .dob import DOB, dob_gains
from .dual_stage import DualStage, discretize
from .mic import MIC
from .robust_no_fl import RobustNoFL

#: name in data files -> class
CONTROLLERS = {"dual_stage": DualStage, "robust_no_fl": RobustNoFL, "dob": DOB,
               "dob_stable": DOB, "mic": MIC}

__all__ = ["Measurement", "Reference", "StepReference", "DOB", "dob_gains", "DualStage",
           "discretize", "MIC", "RobustNoFL", "CONTROLLERS"]
