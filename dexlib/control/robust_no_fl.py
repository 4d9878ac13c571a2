"""The robust controller without feedback linearization (Fig. 7)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from dexlib.robust.lti import discretize

from . import registry
from .base import Measurement, Reference
from .dual_stage import LinearController, check_controller_size, sampled_design


class RobustNoFL:
    """F = u_0 + K e: a robust controller designed on Eq. (12), the plant linearized at the
    equilibrium *without* feedback linearization (its input is F - u_0, a force), with the
    constant gravity compensation u_0 = N_bar(x_eq) of the equilibrium.  Neither M_bar nor
    N_bar follows the configuration.

    Measures what :class:`DualStage` measures (pose only, no velocity).

    Parameters
    ----------
    K : control.StateSpace or path
        The robust controller, or its file.
    reference : Reference
        The object pose to track.
    u_0 : array-like
        The constant gravity compensation N_bar(x_eq).
    dt : float
        The control period, s.
    method : {"tustin", "zoh"}
        How K is discretized.
    """

    #: whether the simulation hands it the object velocity (Measurement.xd_o)
    needs_velocity = False
    name = "robust_no_fl"

    def __init__(self, K, reference: Reference, u_0, dt: float = 0.002, method: str = "tustin"):
        if isinstance(K, (str, Path)):
            K, Kd = sampled_design(K, dt, method)
        else:
            Kd = discretize(K, dt, method)
        check_controller_size(K, reference, self.name)
        self.K = LinearController(Kd)
        self.reference = reference
        self.u_0 = np.asarray(u_0, float)

    def reset(self, x_o0=None):
        self.K.reset()

    def step(self, t: float, meas: Measurement, terms) -> np.ndarray:
        r, _, _ = self.reference(t)
        return self.u_0 + self.K(r - meas.x_o)


registry.register("robust_no_fl", lambda b: RobustNoFL(b.design("nofl"), b.reference, b.terms0.N, b.dt),
                  family="robust_no_fl", label="robust without FL")
