"""The hands and the object: MuJoCo models and kinematics (:mod:`.hand`), the composite
dynamics of Eqs. (1)-(4) (:mod:`.dynamics`), the LFT of Eqs. (5)-(15) (:mod:`.lft`), the
reference motions of Sec. VI-D (:mod:`.reference`) and d_LTI along them (:mod:`.trajectory`)."""
from . import dynamics, hand, lft, reference, trajectory
from .dynamics import (
                       Composite,
                       GraspTerms,
                       NominalModel,
                       anchor_contacts,
                       composite_dynamics,
                       fast_solve,
                       object_inertia,
                       object_terms,
)
from .hand import (
                   Contact,
                   ContactTable,
                   Hand,
                   Q_euler,
                   contact_table,
                   contiguous,
                   euler_zyx_to_quat,
                   euler_zyx_to_R,
                   from_model,
                   hold_test,
                   load,
                   quat_to_euler_zyx,
)
from .lft import (
                  Plant,
                  Uncertainty,
                  close_upper,
                  d_LTI,
                  feedback_linearize,
                  lft_agreement,
                  load_plant,
                  save_plant,
                  uncertain_model,
                  uncertain_plant,
                  uncertainty_of,
)
from .reference import Motion, min_jerk
from .trajectory import follow_reference, spectrum, spectrum_share_below, track_anchors

__all__ = ["hand", "dynamics", "lft", "reference", "trajectory",
           # hand
           "Contact", "ContactTable", "Hand", "contact_table", "contiguous", "load", "from_model",
           "euler_zyx_to_R", "euler_zyx_to_quat", "quat_to_euler_zyx", "Q_euler", "hold_test",
           # dynamics
           "Composite", "GraspTerms", "NominalModel", "object_inertia", "object_terms", "anchor_contacts",
           "fast_solve", "composite_dynamics",
           # lft
           "Uncertainty", "Plant", "uncertainty_of", "feedback_linearize", "uncertain_plant",
           "uncertain_model", "lft_agreement", "close_upper", "d_LTI", "save_plant", "load_plant",
           # reference, trajectory
           "min_jerk", "Motion", "track_anchors", "follow_reference", "spectrum", "spectrum_share_below"]
