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


def robstab(M: ct.StateSpace, blk, omega=None, directions: int = 60, seed: int = 0,
            **kw) -> RobstabResult:
    """Robust stability margin of the loop w = Delta z around the stable system M (z = M w).

    Real mu is discontinuous in frequency: its peak sits where M(j w) turns real, a point a
    grid misses (here the D-G bound between grid points can be ~0 while the true value is
    large).  So, like robstab's frequency search, the margin is also searched directly for
    real structures: along directions theta of the box boundary (every vertex, ``directions``
    random ones and a local refinement from the best) the smallest k at which the closed loop
    A(k theta) loses stability; the crossing eigenvalue gives the critical frequency, where mu
    is then bounded.  The upper bound of the margin is what an actual destabilizing Delta
    attains; the lower bound is 1 / (largest mu upper bound on the grid and at the critical
    frequencies), valid at those frequencies (no interval bound between them).

    Raises
    ------
    ValueError
        When M itself is unstable (the margin is then zero by definition and not what
        one wants to compute).
    """
    if M.nstates and np.linalg.eigvals(np.asarray(M.A, float)).real.max() >= 0:
        raise ValueError("M is unstable: the nominal loop must be stable before its margin means anything")
    res = mussv(M, blk, omega, **kw)
    peak_up, peak_lo = res.peak_upper, res.peak_lower
    delta, w_crit = res.delta, res.delta_omega
    blocks = bl.parse_blk(blk)
    if all(b.kind == "real" for b in blocks):
        k_max = 1.0 / peak_lo if peak_lo > 0 else 100.0
        k, theta, w_c = _parametric_margin(M, blocks, k_max, directions, seed)
        if k < (1.0 / peak_lo if peak_lo > 0 else np.inf):
            delta = bl.assemble(blocks, k * theta).real
            w_crit = w_c
            peak_lo = 1.0 / k
            if np.isfinite(w_c):
                at = mussv(_freq1(M, w_c), blk, refine=kw.get("refine", True), lower=False)
                peak_up = max(peak_up, at.peak_upper)
    peak_up = max(peak_up, peak_lo)   # an actual destabilizing Delta bounds mu from below
    lower = 1.0 / peak_up if peak_up > 0 else np.inf
    upper = 1.0 / peak_lo if peak_lo > 0 else np.inf
    return RobstabResult(lower, upper, w_crit if w_crit is not None else np.nan, delta, res)


def _freq1(M, w):
    from .mu import freqresp
    return freqresp(M, [w])[0]


def _first_crossing(M, blocks, theta, k_max, n_scan: int = 24, iters: int = 40):
    """Smallest k in (0, k_max] with A(k theta) not stable (scan, then bisection); inf if
    none.  Returns (k, crossing frequency)."""
    def alpha(k):
        return spectral_abscissa(M, bl.assemble(blocks, k * theta).real)
    ks = np.linspace(0, k_max, n_scan + 1)[1:]
    prev = 0.0
    for k in ks:
        if alpha(k) >= 0:
            lo, hi = prev, k
            for _ in range(iters):
                mid = 0.5 * (lo + hi)
                if alpha(mid) >= 0:
                    hi = mid
                else:
                    lo = mid
            try:
                ev = np.linalg.eigvals(close_upper(M, bl.assemble(blocks, hi * theta).real))
                w = float(abs(ev[np.argmax(ev.real)].imag))
            except ValueError:
                w = np.inf   # lost well-posedness
            return hi, w
        prev = k
    return np.inf, np.nan


def _parametric_margin(M, blocks, k_max, directions, seed):
    """Smallest destabilizing scale over directions of the box boundary: (k, theta, w)."""
    from itertools import product
    import scipy.optimize as so
    nb = len(blocks)
    rng = np.random.default_rng(seed)
    cands = [np.array(v, float) for v in product((-1.0, 1.0), repeat=nb)]
    cands += list(rng.uniform(-1, 1, size=(directions, nb)))
    best = (np.inf, None, np.nan)
    for v in cands:
        th = v / np.abs(v).max()
        k, w = _first_crossing(M, blocks, th, min(k_max, best[0]) if np.isfinite(best[0]) else k_max)
        if k < best[0]:
            best = (k, th, w)
    if best[1] is None:
        return best
    # local refinement of the direction (Nelder-Mead on the boundary parameterization)
    k_hi = best[0] * 1.5

    def f(v):
        th = v / max(np.abs(v).max(), 1e-12)
        return _first_crossing(M, blocks, th, k_hi, n_scan=12, iters=30)[0]
    r = so.minimize(f, best[1], method="Nelder-Mead", options=dict(maxiter=60 * nb, xatol=1e-4, fatol=1e-6))
    if r.fun < best[0]:
        th = r.x / np.abs(r.x).max()
        k, w = _first_crossing(M, blocks, th, k_hi)
        if k < best[0]:
            best = (k, th, w)
    return best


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
