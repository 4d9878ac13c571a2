"""The dual-stage loop with a plain H-infinity K (beyond the paper).

The same two stages as :class:`~dexlib.control.DualStage` (K, then feedback linearization (13)
and QP (19)), but K is the nominal H-infinity controller of P_general with Delta = 0 on the
paper's weights: no D-scales, no mu (:func:`dexlib.synthesis.design.design_hinf`, ``K_2d_hinf.npz``).
It is the ablation the paper never ran: does the structured-uncertainty design matter?
"""
from . import registry
from .dual_stage import design_factory

registry.register("dual_stage_hinf", design_factory("hinf"),
                  family="dual_stage", label="dual-stage, plain H-inf K",
                  change="nominal H-infinity K on the same weights (no D-scales, no mu)", paper=False)
