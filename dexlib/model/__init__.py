"""The hands and the object: MuJoCo models and kinematics (:mod:`.hand`), the composite
dynamics of Eqs. (1)-(4) (:mod:`.dynamics`), the LFT of Eqs. (5)-(15) (:mod:`.lft`), the
reference motions of Sec. VI-D (:mod:`.reference`) and d_LTI along them (:mod:`.trajectory`).

The names are re-exported lazily (:func:`dexlib._lazy.exports`): importing one module, say
:mod:`.reference`, does not import the others (MuJoCo, the LFT and its control toolbox).
"""
from dexlib._lazy import exports

#: each module's public names, re-exported here
_NAMES = {
    "hand": ["Contact", "ContactTable", "Hand", "contact_table", "contiguous", "load", "from_model",
        "euler_zyx_to_R", "euler_zyx_to_quat", "quat_to_euler_zyx", "Q_euler", "hold_test"],
    "dynamics": ["Composite", "GraspTerms", "NominalModel", "object_inertia", "object_terms",
        "anchor_contacts", "fast_solve", "composite_dynamics"],
    "lft": ["Uncertainty", "Plant", "uncertainty_of", "feedback_linearize", "uncertain_plant",
        "uncertain_model", "lft_agreement", "close_upper", "d_LTI", "save_plant", "load_plant"],
    "reference": ["min_jerk", "Motion"],
    "trajectory": ["track_anchors", "follow_reference", "spectrum", "spectrum_share_below"],
}
__all__, __getattr__, __dir__ = exports(__name__, _NAMES)
