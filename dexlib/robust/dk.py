"""D-K iteration (mu-synthesis), Eq. (17): min_K inf_D ||D F_l(P, K) D^-1||_inf.

Like MATLAB's musyn: the first inputs/outputs of P are the uncertainty channels (w, z), then
the performance channels (d, e), then the control channels (u, y).  The D-step uses complex-mu
D-scales (real blocks relaxed to complex, the classical D-K iteration of the mu-Analysis and
Synthesis Toolbox the paper cites); the robust stability of the result is then analysed with
real mu (:func:`dexlib.robust.robstab`).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import control as ct
import numpy as np
import pandas as pd

from . import blocks as bl
from .dscale import fit_magnitude, scaling_system
from .hinf import hinfsyn
from .interconnect import lft_lower
from .mu import default_omega, mussv


@dataclass
class DKResult:
    K: ct.StateSpace               #: the controller with the smallest peak mu
    mu_peak: float                 #: its peak mu upper bound (robust performance, complex D-scales)
    history: pd.DataFrame          #: iteration, gamma, mu_upper, mu_lower, fit_order, K_order
    omega: np.ndarray
    mu_upper: np.ndarray           #: mu upper bound of the best K per frequency
    dscales: np.ndarray            #: the D-scales of the best K's mu analysis (per frequency, per block)
    fits: list = field(default_factory=list)   #: the fitted D(s) used to design the best K


def _fit_weight(r):
    """Weight of each frequency in the D-fit, from mu there relative to its peak."""
    return r ** 2 + 1e-3


def _inv(D: ct.StateSpace) -> ct.StateSpace:
    A, B, C, Dd = (np.asarray(X, float) for X in (D.A, D.B, D.C, D.D))
    Di = np.linalg.inv(Dd)
    if A.shape[0] == 0:
        return ct.ss([], [], [], Di)
    return ct.ss(A - B @ Di @ C, B @ Di, -Di @ C, Di)


def dksyn(P: ct.StateSpace, nmeas: int, ncon: int, blk, omega=None, max_iter: int = 6,
          fit_order: int = 2, tol: float = 0.005, progress: bool = True, verbose: bool = True,
          lower: bool = True) -> DKResult:
    """D-K iteration on the generalized plant P.

    Parameters
    ----------
    P : control.StateSpace
        Inputs [w, d, u], outputs [z, e, y]; w, z the uncertainty channels of ``blk``.
    nmeas, ncon : int
        Sizes of y and u.
    blk : array-like
        Uncertainty structure (MATLAB rows); the performance block is added as a full block.
    omega : array, optional
        Frequency grid of the mu-step (default from P's poles).
    max_iter : int
        At most this many K-steps after the first.
    fit_order : int
        Order of each fitted D-scale (pole/zero pairs).
    tol : float
        Stop when peak mu improves by less than this fraction.
    progress, verbose : bool
        Show a tqdm bar; print the iteration table as musyn does.
    lower : bool
        Also compute mu lower bounds near the peak for the table.

    Raises
    ------
    AssumptionError, RuntimeError
        From the H-infinity steps (see :func:`dexlib.robust.hinf.hinfsyn`).
    """
    unc = bl.parse_blk(blk)
    nr, nc = bl.dims(unc)                 # Delta: nr x nc, so w has nr, z has nc entries
    nd = P.ninputs - nr - ncon
    ne = P.noutputs - nc - nmeas
    if nd <= 0 or ne <= 0:
        raise ValueError(f"P has no performance channels left: nd = {nd}, ne = {ne}")
    blk_an = np.array([[b.rows, 0 if b.scalar else b.cols] for b in bl.as_complex(unc)] + [[nd, ne]])
    omega = default_omega(P, 120) if omega is None else np.asarray(omega, float)
    om_fit = omega[omega > 0]
    try:
        from tqdm.auto import tqdm
        bar = tqdm(total=max_iter + 1, desc="D-K iteration", disable=not progress)
    except ImportError:  # pragma: no cover
        bar = None
    rows = []
    best = None
    fits = []
    Pk = P
    for it in range(max_iter + 1):
        syn = hinfsyn(Pk, nmeas, ncon)
        K = syn.K
        CL = lft_lower(P, K, nmeas, ncon)
        if np.linalg.eigvals(CL.A).real.max() >= 0:
            raise RuntimeError(f"D-K iteration {it}: the controller does not stabilize the unscaled plant")
        mu = mussv(CL, blk_an, omega, refine=False, lower="peak" if lower else False)
        rows.append(dict(iteration=it + 1, gamma=syn.gamma, mu_upper=mu.peak_upper,
                         mu_lower=mu.peak_lower if lower else np.nan,
                         fit_order=0 if it == 0 else fit_order, K_order=K.nstates))
        if verbose:
            r = rows[-1]
            if it == 0:
                print(f"{'Iter':>4} {'gamma':>10} {'peak mu (upper)':>16} {'peak mu (lower)':>16} "
                      f"{'D-fit order':>11} {'K order':>7}")
            print(f"{r['iteration']:4d} {r['gamma']:10.4g} {r['mu_upper']:16.4g} {r['mu_lower']:16.4g} "
                  f"{r['fit_order']:11d} {r['K_order']:7d}")
        if bar is not None:
            bar.update(1)
        improved = best is None or mu.peak_upper < best[1] * (1 - tol)
        if best is None or mu.peak_upper < best[1]:
            best = (K, mu.peak_upper, mu, list(fits))
        if not improved and it > 0:
            break
        if it == max_iter:
            break
        # D-step: fit sqrt(d_i) (d_i scales z^H D z) for each uncertainty block
        k = omega > 0
        weight = _fit_weight(mu.upper[k] / mu.upper.max())
        fits = [fit_magnitude(om_fit, np.sqrt(mu.dscales[k, i]), fit_order, weight)
                for i in range(len(unc))]
        Dz = scaling_system(fits + [ct.ss([], [], [], [[1.0]])], [b.cols for b in unc] + [ne])
        Dw = scaling_system(fits + [ct.ss([], [], [], [[1.0]])], [b.rows for b in unc] + [nd])
        L = ct.append(Dz, ct.ss([], [], [], np.eye(nmeas)))
        R = ct.append(_inv(Dw), ct.ss([], [], [], np.eye(ncon)))
        Pk = ct.ss(ct.series(R, P, L))
    if bar is not None:
        bar.close()
    K, mu_peak, mu, used = best
    return DKResult(K=K, mu_peak=mu_peak, history=pd.DataFrame(rows), omega=omega,
                    mu_upper=mu.upper, dscales=mu.dscales, fits=used)


musyn = dksyn
