"""From the LFT to a controller file: the weights of Eq. (18) (:mod:`.weights`), the
generalized plant of Fig. 2 (:mod:`.plant`), and the paper's designs with their checks
(:mod:`.design`).

The D-K design itself is ``design.design``: the name ``design`` here is the module (``from
dexlib.synthesis import design as dz``), so the function is not re-exported under it.

The names are re-exported lazily (:func:`dexlib._lazy.exports`): importing :mod:`.weights`
does not import :mod:`.design` and the D-K machinery.
"""
from dexlib._lazy import exports

#: each module's public names, re-exported here
_NAMES = {
    "weights": ["WeightSpec", "pole", "weight", "from_spec"],
    "plant": ["generalized_plant", "sizes", "nominal", "close_lower", "tracking_loop", "tracking_step",
        "disturbance_response"],
    "design": ["DesignOptions", "DKFixedOptions", "RobustDesign", "uncertainty_loop", "reduce_controller", "nominal_floor",
        "scale_performance", "dk_fixed", "nominal_performance", "synthesis_table", "expand_delta",
        "brute_force", "save", "save_or_keep", "save_synthesized", "designs_table", "order_table",
        "SampledLoop", "sampled_loop_radius", "sampled_brute_force", "sampled_margin",
        "design_without_fl", "PrintedWeights", "printed_weights"],
}
__all__, __getattr__, __dir__ = exports(__name__, _NAMES)
