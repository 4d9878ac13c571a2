"""From the LFT to a controller file: the weights of Eq. (18) (:mod:`.weights`), the
generalized plant of Fig. 2 (:mod:`.plant`), and the paper's designs with their checks
(:mod:`.design`).

The D-K design itself is ``design.design``: the name ``design`` here is the module (``from
dexlib.synthesis import design as dz``), so the function is not re-exported under it."""
from . import design, plant, weights
from .design import (
                     PrintedWeights,
                     RobustDesign,
                     SampledLoop,
                     brute_force,
                     design_without_fl,
                     designs_table,
                     dk_fixed,
                     expand_delta,
                     nominal_floor,
                     nominal_performance,
                     order_table,
                     printed_weights,
                     reduce_controller,
                     sampled_brute_force,
                     sampled_loop_radius,
                     sampled_margin,
                     save,
                     save_or_keep,
                     save_synthesized,
                     scale_performance,
                     synthesis_table,
                     uncertainty_loop,
)
from .plant import (
                    close_lower,
                    disturbance_response,
                    generalized_plant,
                    nominal,
                    sizes,
                    tracking_loop,
                    tracking_step,
)
from .weights import WeightSpec, from_spec, pole, weight

__all__ = ["weights", "plant", "design",
           # weights
           "WeightSpec", "pole", "weight", "from_spec",
           # plant
           "generalized_plant", "sizes", "nominal", "close_lower", "tracking_loop", "tracking_step",
           "disturbance_response",
           # design (the module; its function design is design.design)
           "RobustDesign", "uncertainty_loop", "reduce_controller", "nominal_floor", "scale_performance",
           "dk_fixed", "nominal_performance", "synthesis_table", "expand_delta", "brute_force", "save",
           "save_or_keep", "save_synthesized", "designs_table", "order_table", "SampledLoop",
           "sampled_loop_radius", "sampled_brute_force", "sampled_margin", "design_without_fl",
           "PrintedWeights", "printed_weights"]
