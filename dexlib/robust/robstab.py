"""Robust stability margin of an M-Delta loop, with MATLAB's robstab meaning:
the largest factor k such that the loop is stable for every Delta in the structure with
||Delta|| < k (the uncertainty box scaled by k), given as bounds lower <= k <= upper."""
from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

from . import blocks as bl
from .mu import MuResult, mussv


@dataclass
class RobstabResult:
    lower: float                  #: margin lower bound, 1 / peak mu upper bound
    upper: float                  #: margin upper bound, 1 / peak mu lower bound (a Delta of that size destabilizes)
    critical_frequency: float     #: rad/s where ``delta`` destabilizes (inf: loss of well-posedness)
    delta: np.ndarray | None      #: the destabilizing perturbation (||delta|| = upper)
    mu: MuResult                  #: the mu bounds this came from

    def __str__(self):
        return (f"robust stability margin: {self.lower:.4g} <= k <= {self.upper:.4g}, "
                f"destabilizing at {self.critical_frequency:.4g} rad/s")


def robstab(M: ct.StateSpace, blk, omega=None, **kw) -> RobstabResult:
    """Robust stability margin of the loop w = Delta z around the stable system M (z = M w).

    Raises
    ------
    ValueError
        When M itself is unstable (the margin is then zero by definition and not what
        one wants to compute).
    """
    if M.nstates and np.linalg.eigvals(np.asarray(M.A, float)).real.max() >= 0:
        raise ValueError("M is unstable: the nominal loop must be stable before its margin means anything")
    res = mussv(M, blk, omega, **kw)
    lower = 1.0 / res.peak_upper if res.peak_upper > 0 else np.inf
    upper = 1.0 / res.peak_lower if res.peak_lower > 0 else np.inf
    return RobstabResult(lower, upper, res.delta_omega if res.delta_omega is not None else np.nan,
                         res.delta, res)


def close_upper(M: ct.StateSpace, Delta) -> ct.StateSpace:
    """The state matrix of F_u(M, Delta) as a system with no inputs or outputs: the loop
    w = Delta z closed around z = M w (for stability checks).

    Raises
    ------
    ValueError
        When I - D Delta is singular (the loop is ill-posed).
    """
    Delta = np.asarray(Delta)
    A, B, C, D = (np.asarray(X, float) for X in (M.A, M.B, M.C, M.D))
    X = np.eye(D.shape[0]) - D @ Delta
    if np.linalg.cond(X) > 1e12:
        raise ValueError("I - D Delta is singular: the loop is ill-posed for this Delta")
    Acl = A + B @ Delta @ np.linalg.solve(X, C)
    return Acl


def spectral_abscissa(M: ct.StateSpace, Delta) -> float:
    """Largest real part of the closed loop's poles for a constant Delta (inf if ill-posed)."""
    try:
        return float(np.linalg.eigvals(close_upper(M, Delta)).real.max())
    except ValueError:
        return np.inf
