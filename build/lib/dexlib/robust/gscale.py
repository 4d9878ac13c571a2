"""G-scalings for mixed-mu synthesis (D-G-K): the D-G upper bound at a target level, the fit
of each real block's G-scale, and the stable systems that put it into an H-infinity problem.

With N = D^1/2 M D^-1/2 / beta and G~ = D^-1/2 G D^-1/2 / beta (per real block, commuting
with D), the D-G bound mu(M) <= beta holds where

    || (N - j G~) (I + G~^2)^-1/2 || <= 1                     (Young 1996, Fan-Tits-Doyle)

j G~(w) is pure imaginary and odd in w, so no stable system has it as its frequency response.
It is written f = X - X~ with X(s) = sum_k r_k / (s + p_k) stable (f(jw) = 2j Im X(jw)),
and f = b / a with the stable all-pass a(s) = prod_k (s - p_k) / (s + p_k), whose zeros
cancel f's unstable poles, so b is stable.  With c(s) stable and minimum phase,
|c(jw)|^2 ~ 1 + g~(w)^2, the channel map

    z~ = a (N w') + b w',   w' = c^-1 w~

has || w~ -> z~ || = || (N - j G~) (I + G~^2)^-1/2 || at every frequency (a is unitary there),
and it is an ordinary stable LFT of the controller: the K-step is a standard H-infinity
problem.
"""
from __future__ import annotations

import control as ct
import numpy as np
import scipy.optimize as so

from .mu import _Scaling


def scalings_at_level(H, blocks, beta: float, rho: float = 1e-2, g_max: float = 20.0):
    """D and normalized G scalings of the D-G bound at the level ``beta``, per frequency.

    At each frequency, minimizes lambda_max(M^H D_z M + j(G M - M^H G^H), D_w) / beta^2 +
    rho * sum(g~_i^2) over log d_i and g_i, g~_i = g_i / (d_i beta): the pointwise-optimal G
    grows without bound where a real block does not matter (and where M turns real), and a
    G that large cannot be fitted; the penalty keeps the smallest G that does the job.

    Returns
    -------
    d : array (frequency, block)
        D-scales (last block, the performance block, 1).
    gt : array (frequency, real block)
        Normalized G-scales g~ (0 at w = 0, where M is real and g~ must be odd).
    bound : array
        The D-G bound those scalings give, per frequency.
    """
    sc = _Scaling(blocks)
    nf, nb = H.shape[0], sc.nb
    ir = np.array(sc.real, int)
    d = np.ones((nf, nb))
    gt = np.zeros((nf, len(ir)))
    bound = np.zeros(nf)
    b2 = beta ** 2

    def to_x(y):
        """(log d, g~) -> the (log d, g) of mu._Scaling."""
        dd = np.exp(np.concatenate([y[: nb - 1], [0.0]]))
        return np.concatenate([y[: nb - 1], y[nb - 1:] * dd[ir] * beta]), dd

    def f(y, M):
        x, dd = to_x(y)
        lam, gx = sc.value_grad(x, M)
        gtil = y[nb - 1:]
        gy = np.empty_like(y)
        gy[: nb - 1] = gx[: nb - 1]
        gy[nb - 1:] = gx[nb - 1:] * dd[ir] * beta
        for k, i in enumerate(ir):       # g = g~ d_i beta moves with log d_i
            if i < nb - 1:
                gy[i] += gx[nb - 1 + k] * x[nb - 1 + k]
        return lam / b2 + rho * np.sum(gtil ** 2), gy / b2 + np.concatenate(
            [np.zeros(nb - 1), 2 * rho * gtil])
    y = np.zeros(sc.nx)
    for k in range(nf):
        M = H[k]
        real_point = np.allclose(M.imag, 0)   # w = 0: g~ is odd in w, so it vanishes there
        gb = (0.0, 0.0) if real_point else (-g_max, g_max)
        bounds = [(-30, 30)] * (nb - 1) + [gb] * len(ir)
        y0 = np.clip(y, [b[0] for b in bounds], [b[1] for b in bounds])
        y = so.minimize(f, y0, args=(M,), jac=True, method="L-BFGS-B", bounds=bounds,
                        options=dict(maxiter=300)).x
        x, dd = to_x(y)
        d[k] = dd
        gt[k] = y[nb - 1:]
        bound[k] = np.sqrt(max(sc.value_grad(x, M)[0], 0.0))
    return d, gt, bound


def fit_gscale(omega, gt, order: int, weight=None):
    """Fit g~(w) by g(w) = sum_k 2 r_k w / (w^2 + p_k^2) (= -2 Im X(jw), X = sum r_k/(s+p_k)),
    poles p_k > 0 a decade inside the grid, residues by linear least squares for the poles
    (variable projection).  Returns (p, r)."""
    om = np.asarray(omega, float)
    k = om > 0
    om, gt = om[k], np.asarray(gt, float)[k]
    w = np.ones_like(om) if weight is None else np.asarray(weight, float)[k]
    if order == 0 or not np.any(gt):
        return np.zeros(0), np.zeros(0)
    sw = np.sqrt(w)
    lo, hi = np.log(om.min() * 10), np.log(om.max() / 10)

    def resid(lp):
        A = _g_basis(om, np.exp(lp)) * sw[:, None]
        r, *_ = np.linalg.lstsq(A, sw * gt, rcond=None)
        return A @ r - sw * gt
    # start from the single best pole on a coarse grid, then spread the others around it
    cand = np.linspace(lo, hi, 25)
    best = min(cand, key=lambda c: np.sum(resid(np.array([c])) ** 2))
    x0 = np.clip(best + np.linspace(-1.0, 1.0, order) * (order > 1), lo, hi)
    res = so.least_squares(resid, x0, bounds=([lo] * order, [hi] * order), max_nfev=200 * order)
    A = _g_basis(om, np.exp(res.x)) * sw[:, None]
    r, *_ = np.linalg.lstsq(A, sw * gt, rcond=None)
    return np.exp(res.x), r


def _g_basis(om, p) -> np.ndarray:
    """2 w / (w^2 + p_k^2), one column per pole: -2 Im of 1 / (jw + p_k)."""
    return 2 * om[:, None] / (om[:, None] ** 2 + p[None, :] ** 2)


def g_values(omega, p, r) -> np.ndarray:
    """The fitted g~(w) of :func:`fit_gscale`."""
    om = np.asarray(omega, float)
    if len(p) == 0:
        return np.zeros_like(om)
    return _g_basis(om, p) @ r


def allpass_and_b(p, r):
    """a(s) = prod_k (s - p_k)/(s + p_k) and b(s) = f(s) a(s), f = X - X~, as SISO state-space
    systems: b(jw) / a(jw) = -j g~(w) with g~ the fit (:func:`g_values`)."""
    if len(p) == 0:
        one = ct.ss([], [], [], [[1.0]])
        return one, ct.ss([], [], [], [[0.0]])
    den = np.array([1.0])
    num_a = np.array([1.0])
    for pk in p:
        den = np.polymul(den, [1.0, pk])
        num_a = np.polymul(num_a, [1.0, -pk])
    a = ct.ss(ct.tf(num_a, den))
    # b = sum_k 2 r_k s prod_{m != k} (s^2 - p_m^2) / prod_m (s + p_m)^2
    num_b = np.zeros(1)
    for kk, (pk, rk) in enumerate(zip(p, r)):
        term = np.array([2.0 * rk, 0.0])
        for m, pm in enumerate(p):
            if m != kk:
                term = np.polymul(term, [1.0, 0.0, -pm ** 2])
        num_b = np.polyadd(num_b, term)
    b = ct.ss(ct.tf(num_b, np.polymul(den, den)))
    return a, b
