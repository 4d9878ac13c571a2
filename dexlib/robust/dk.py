"""D-K iteration (mu-synthesis), Eq. (17): min_K inf_D ||D F_l(P, K) D^-1||_inf.

Like MATLAB's musyn: the first inputs/outputs of P are the uncertainty channels (w, z), then
the performance channels (d, e), then the control channels (u, y).  The D-step uses complex-mu
D-scales (real blocks relaxed to complex, the classical D-K iteration of the mu-Analysis and
Synthesis Toolbox the paper cites); the robust stability of the result is then analysed with
real mu (:func:`dexlib.robust.robstab`).

At the defaults nothing needs tuning (as musyn): the mu grid is chosen from the first closed
loop, dense where its mu peaks; each D-scale's fit order is the lowest (0 up to ``fit_order``)
whose fitted scaling keeps the scaled bound within ``fit_tol`` of the unfitted mu bound; the
iteration keeps the best controller and stops when the peak improves by less than ``tol``.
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
from .mu import default_omega, freqresp, mussv


@dataclass
class DKResult:
    K: ct.StateSpace               #: the controller with the smallest peak mu
    mu_peak: float                 #: its peak mu upper bound (robust performance, complex D-scales)
    history: pd.DataFrame          #: iteration, gamma, mu_upper, mu_lower, fit_order, K_order, best
    omega: np.ndarray
    mu_upper: np.ndarray           #: mu upper bound of the best K per frequency
    dscales: np.ndarray            #: the D-scales of the best K's mu analysis (per frequency, per block)
    fits: list = field(default_factory=list)   #: the fitted D(s) used to design the best K
    best_iteration: int = 1        #: which K-step (1-based, as in ``history``) gave K


def _fit_weight(r):
    """Weight of each frequency in the D-fit, from mu there relative to its peak."""
    return r ** 2 + 1e-3


def _inv(D: ct.StateSpace) -> ct.StateSpace:
    A, B, C, Dd = (np.asarray(X, float) for X in (D.A, D.B, D.C, D.D))
    Di = np.linalg.inv(Dd)
    if A.shape[0] == 0:
        return ct.ss([], [], [], Di)
    return ct.ss(A - B @ Di @ C, B @ Di, -Di @ C, Di)


def split_blk(blk, ninputs: int, noutputs: int, nmeas: int, ncon: int):
    """The uncertainty blocks of ``blk``, accepting both conventions: the uncertainty blocks
    alone (the performance block is added), or, as dkpy and the mu toolbox write it, with the
    performance block last (the sizes tell which).

    Raises
    ------
    ValueError
        When the sizes fit neither.
    """
    blocks = bl.parse_blk(blk)
    nr, nc = bl.dims(blocks)
    nd, ne = ninputs - nr - ncon, noutputs - nc - nmeas
    if nd > 0 and ne > 0:
        return blocks
    last = blocks[-1]
    if nd == 0 and ne == 0 and len(blocks) > 1 and last.kind == "full":
        nr1, nc1 = bl.dims(blocks[:-1])
        if (ninputs - nr1 - ncon, noutputs - nc1 - nmeas) == (last.rows, last.cols):
            return blocks[:-1]
    raise ValueError(f"blk does not fit P: with nmeas = {nmeas}, ncon = {ncon} its blocks leave "
                     f"nd = {nd} performance inputs and ne = {ne} outputs; give the uncertainty "
                     f"blocks alone, or with the performance block [nd, ne] last")


def loop_omega(CL: ct.StateSpace, blk_an, n: int = 60, n_peak: int = 30) -> np.ndarray:
    """A mu grid chosen from the closed loop: a coarse scan over its poles' range, cut where
    mu has gone flat (a slow weight pole far below the dynamics would otherwise pull the grid
    decades down), then ``n`` log-spaced points over what is left and ``n_peak`` more within
    half a decade of the peak."""
    om0 = default_omega(CL, 90)[1:]
    up = mussv(CL, blk_an, om0, refine=False, lower=False, peak_search=False).upper
    lw = np.log10(om0)
    flat_lo = np.abs(up / up[0] - 1) < 0.01
    flat_hi = np.abs(up / up[-1] - 1) < 0.01
    i0 = int(np.argmin(flat_lo)) if not flat_lo.all() else 0
    i1 = len(up) - 1 - int(np.argmin(flat_hi[::-1])) if not flat_hi.all() else len(up) - 1
    lo, hi = lw[i0] - 1.0, lw[i1] + 1.0
    lo, hi = max(lo, lw[0]), min(hi, lw[-1])
    if hi - lo < 2:
        c = 0.5 * (lo + hi)
        lo, hi = c - 1, c + 1
    wp = lw[int(np.argmax(up))]
    grid = np.union1d(np.logspace(lo, hi, n), np.logspace(wp - 0.5, wp + 0.5, n_peak))
    return np.concatenate([[0.0], grid])


def _scaled_bound(H, fits_mag, sizes_z, sizes_w):
    """sigma_max(D_z M D_w^-1) per frequency, with the fitted magnitudes."""
    m = np.stack(fits_mag, axis=1)                         # (frequency, block)
    dz = np.repeat(m, sizes_z, axis=1)
    dw = np.repeat(m, sizes_w, axis=1)
    return np.linalg.svd(dz[:, :, None] * H / dw[:, None, :], compute_uv=False)[:, 0]


def fit_dscales(omega, dscales, mu_upper, H, unc, nd, ne, max_order: int = 5,
                fit_tol: float = 0.02, auto: bool = True):
    """Fit each block's D-scale by a stable minimum-phase D_i(s); with ``auto`` the order of
    each is raised, one block at a time (the one that lowers the excess most), from 0 until
    the scaled bound of the fitted scalings exceeds the unfitted mu upper bound by at most
    ``fit_tol`` times its peak at every frequency, or every order is ``max_order``.  Returns
    (fits, orders)."""
    k = omega > 0
    om = omega[k]
    weight = _fit_weight(mu_upper[k] / mu_upper.max())
    cache = {}

    def fit(i, o):
        if (i, o) not in cache:
            f = fit_magnitude(om, np.sqrt(dscales[k, i]), o, weight)
            cache[i, o] = (f, np.abs(freqresp(f, om)[:, 0, 0]))
        return cache[i, o]
    nb = len(unc)
    sizes_z = [b.cols for b in unc] + [ne]
    sizes_w = [b.rows for b in unc] + [nd]
    one = np.ones(len(om))
    Hk = H[k]
    mu_k, mu_max = mu_upper[k], mu_upper.max()

    def excess(orders):
        """How far the fitted scaled bound rises above the unfitted one, relative to the peak
        (the worst frequency counts: a fit that is off below the peak misleads the K-step)."""
        sb = _scaled_bound(Hk, [fit(i, o)[1] for i, o in enumerate(orders)] + [one], sizes_z, sizes_w)
        return float(np.max(sb - mu_k)) / mu_max
    if not auto:
        orders = [max_order] * nb
        return [fit(i, o)[0] for i, o in enumerate(orders)], orders
    orders = [0] * nb
    cur = excess(orders)
    while cur > fit_tol and min(orders) < max_order:
        trials = []
        for i in range(nb):
            if orders[i] < max_order:
                o2 = list(orders)
                o2[i] += 1
                trials.append((excess(o2), o2))
        cur, orders = min(trials, key=lambda t: t[0])
    return [fit(i, o)[0] for i, o in enumerate(orders)], orders


def dksyn(P: ct.StateSpace, nmeas: int, ncon: int, blk, omega=None, max_iter: int = 10,
          fit_order: int = 5, tol: float = 0.01, auto_order: bool = True, fit_tol: float = 0.02,
          progress: bool = True, verbose: bool = True, lower: bool = True) -> DKResult:
    """D-K iteration on the generalized plant P.

    Parameters
    ----------
    P : control.StateSpace
        Inputs [w, d, u], outputs [z, e, y]; w, z the uncertainty channels of ``blk``.
    nmeas, ncon : int
        Sizes of y and u.
    blk : array-like
        Uncertainty structure (MATLAB rows); the performance block is added as a full block.
        A ``blk`` that already ends with the performance block is accepted too.
    omega : array, optional
        Frequency grid of the mu-step (default: chosen from the first closed loop,
        :func:`loop_omega`).
    max_iter : int
        At most this many K-steps after the first.
    fit_order : int
        Largest order of a fitted D-scale (pole/zero pairs); with ``auto_order`` False, the
        order of every fit.
    tol : float
        Stop when a K-step improves the best peak mu by less than this fraction.
    auto_order : bool
        Choose each block's fit order (see :func:`fit_dscales`).
    fit_tol : float
        How close to the unfitted mu bound the fitted scalings must keep the scaled bound.
    progress, verbose : bool
        Show a tqdm bar; print the iteration table as musyn does.
    lower : bool
        Also compute mu lower bounds near the peak for the table.

    Raises
    ------
    ValueError
        When ``blk`` does not fit P's sizes.
    AssumptionError, RuntimeError
        From the H-infinity steps (see :func:`dexlib.robust.hinf.hinfsyn`).
    """
    unc = split_blk(blk, P.ninputs, P.noutputs, nmeas, ncon)
    nr, nc = bl.dims(unc)                 # Delta: nr x nc, so w has nr, z has nc entries
    nd = P.ninputs - nr - ncon
    ne = P.noutputs - nc - nmeas
    blk_an = np.array([[b.rows, 0 if b.scalar else b.cols] for b in bl.as_complex(unc)] + [[nd, ne]])
    omega = None if omega is None else np.asarray(omega, float)
    try:
        from tqdm.auto import tqdm
        bar = tqdm(total=max_iter + 1, desc="D-K iteration", disable=not progress)
    except ImportError:  # pragma: no cover
        bar = None
    rows = []
    best = None
    fits, orders = [], [0] * len(unc)
    Pk = P
    for it in range(max_iter + 1):
        syn = hinfsyn(Pk, nmeas, ncon)
        K = syn.K
        CL = lft_lower(P, K, nmeas, ncon)
        if np.linalg.eigvals(CL.A).real.max() >= 0:
            raise RuntimeError(f"D-K iteration {it}: the controller does not stabilize the unscaled plant")
        if omega is None:
            omega = loop_omega(CL, blk_an)
        mu = mussv(CL, blk_an, omega, refine=False, lower="peak" if lower else False)
        improved = best is None or mu.peak_upper < best[1] * (1 - tol)
        if best is None or mu.peak_upper < best[1]:
            best = (K, mu.peak_upper, mu, list(fits), it + 1)
        rows.append(dict(iteration=it + 1, gamma=syn.gamma, mu_upper=mu.peak_upper,
                         mu_lower=mu.peak_lower if lower else np.nan,
                         fit_order=",".join(str(o) for o in orders) if it else "0",
                         K_order=K.nstates))
        if verbose:
            r = rows[-1]
            if it == 0:
                print(f"{'Iter':>4} {'gamma':>10} {'peak mu (upper)':>16} {'peak mu (lower)':>16} "
                      f"{'D-fit order':>11} {'K order':>7}")
            print(f"{r['iteration']:4d} {r['gamma']:10.4g} {r['mu_upper']:16.4g} {r['mu_lower']:16.4g} "
                  f"{r['fit_order']:>11} {r['K_order']:7d}")
        if bar is not None:
            bar.update(1)
        if (not improved and it > 0) or it == max_iter:
            break
        # D-step: fit sqrt(d_i) (d_i scales z^H D z) for each uncertainty block
        H = freqresp(CL, omega)
        fits, orders = fit_dscales(omega, mu.dscales, mu.upper, H, unc, nd, ne,
                                   max_order=fit_order, fit_tol=fit_tol, auto=auto_order)
        Dz = scaling_system(fits + [ct.ss([], [], [], [[1.0]])], [b.cols for b in unc] + [ne])
        Dw = scaling_system(fits + [ct.ss([], [], [], [[1.0]])], [b.rows for b in unc] + [nd])
        L = ct.append(Dz, ct.ss([], [], [], np.eye(nmeas)))
        R = ct.append(_inv(Dw), ct.ss([], [], [], np.eye(ncon)))
        Pk = ct.ss(ct.series(R, P, L))
    if bar is not None:
        bar.close()
    K, mu_peak, mu, used, best_it = best
    hist = pd.DataFrame(rows)
    hist["best"] = hist["iteration"] == best_it
    if verbose:
        print(f"best controller: iteration {best_it}, peak mu {mu_peak:.4g}")
    return DKResult(K=K, mu_peak=mu_peak, history=hist, omega=omega, mu_upper=mu.upper,
                    dscales=mu.dscales, fits=used, best_iteration=best_it)


musyn = dksyn
