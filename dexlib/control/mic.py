"""Modified impedance control (Sec. VI-B.2)."""
from __future__ import annotations

import numpy as np

from . import registry
from .base import Measurement, Reference, state_errors

#: Sec. VI-C.
K_D = 50 * np.array([1.0, 1.0, 0.2])
B_D = 5 * np.array([1.0, 1.0, 0.02])
I_D = 50 * np.array([1.0, 1.0, 0.2])


class MIC:
    """Impedance control with an integral term.

    F_imp = M^d x_ddot + B^d (x_dot - r_dot) + K^d (x - r) + I^d int (x - r) dt, and with
    M^d = M the law "M x_ddot + N_bar = F + F_imp" gives

        F = N_bar - B^d e_dot - K^d e - I^d int e dt,      e = x - r

    (the inertial terms cancel, so no acceleration is measured).  Measures the object pose
    and its velocity (taken from the simulator: the impedance needs e_dot).

    Parameters
    ----------
    reference : Reference
        The object pose to track.
    K_d, B_d, I_d : array-like
        The stiffness, damping and integral gains per pose coordinate (Sec. VI-C).
    dt : float
        The control period, s.
    """

    #: whether the simulation hands it the object velocity (Measurement.xd_o)
    needs_velocity = True
    name = "mic"

    def __init__(self, reference: Reference, K_d=K_D, B_d=B_D, I_d=I_D, dt: float = 0.002):
        self.reference = reference
        self.K_d, self.B_d, self.I_d = (np.asarray(a, float) for a in (K_d, B_d, I_d))
        self.dt = dt
        self.int_e = np.zeros_like(self.K_d)

    def reset(self, x_o0=None):
        self.int_e[:] = 0.0

    def step(self, t: float, meas: Measurement, terms) -> np.ndarray:
        e, ed, _ = state_errors(meas, self.reference, t, "MIC")
        F = terms.N - self.B_d * ed - self.K_d * e - self.I_d * self.int_e
        self.int_e += e * self.dt
        return F


registry.register("mic", lambda b: MIC(b.reference, dt=b.dt), family="mic", label="MIC as printed")
registry.register("mic_retuned", lambda b: MIC(b.reference, *b.gains, dt=b.dt), family="mic", label="MIC retuned",
                  change="K^d, B^d, I^d retuned for this hand (dexlib.experiments.baselines)", gain_groups=3,
                  default_gains=registry.searched_gains("mic_retuned"))
