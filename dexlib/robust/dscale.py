"""Fitting D-scales: stable, minimum-phase real-rational functions whose magnitude matches
the D-scales that the mu upper bound found on a frequency grid."""
from __future__ import annotations

import control as ct
import numpy as np
import scipy.optimize as so


def fit_magnitude(omega, mag, order: int, weight=None, exact_jac: bool = True) -> ct.StateSpace:
    """SISO D(s) = k prod_j (s + z_j) / (s + p_j), z_j, p_j > 0 (stable and minimum phase),
    fitted to ``mag`` = |D(j omega)| in the log domain by bounded least squares.

    Parameters
    ----------
    omega : array
        Frequencies, rad/s (0 allowed).
    mag : array
        Positive magnitudes.
    order : int
        Number of pole/zero pairs (0: a constant).
    weight : array, optional
        Relative importance of each frequency (e.g. the mu bound there).
    exact_jac : bool
        Give the least-squares its exact Jacobian.  False: finite differences within the same
        evaluation limit, which often stop before convergence; the stored controllers
        ``K_2d.npz`` and ``K_3d.npz`` were designed that way (``dksyn(legacy=True)``).
    """
    omega = np.asarray(omega, float)
    mag = np.asarray(mag, float)
    if np.any(mag <= 0) or not np.all(np.isfinite(mag)):
        raise ValueError("D-scale magnitudes must be positive and finite")
    w = np.ones_like(mag) if weight is None else np.asarray(weight, float)
    lm = np.log(mag)
    if order == 0:
        k = np.exp(np.sum(w * lm) / np.sum(w))
        return ct.ss([], [], [], [[k]])
    pos = omega[omega > 0]
    # poles and zeros a decade inside the grid: a fitted pole at the grid's edge is a nearly
    # marginal mode of the scaled plant that the data cannot pin down
    lo, hi = np.log(pos.min() * 10), np.log(pos.max() / 10)
    init = np.linspace(lo, hi, order + 2)[1:-1]
    x0 = np.concatenate([[np.sum(w * lm) / np.sum(w)], init, init])

    def model(x, om):
        lk, lz, lp = x[0], x[1:order + 1], x[order + 1:]
        s = 1j * om[:, None]
        return lk + np.sum(np.log(np.abs(s + np.exp(lz))) - np.log(np.abs(s + np.exp(lp))), axis=1)

    def jac(x):
        z2, p2 = np.exp(2 * x[1:order + 1]), np.exp(2 * x[order + 1:])
        o2 = omega[:, None] ** 2
        # d log|jw + e^l| / dl = e^2l / (w^2 + e^2l)
        J = np.hstack([np.ones((len(omega), 1)), z2 / (o2 + z2), -p2 / (o2 + p2)])
        return sw[:, None] * J

    sw = np.sqrt(w)
    res = so.least_squares(lambda x: sw * (model(x, omega) - lm), x0, jac=jac if exact_jac else "2-point", method="trf",
                           bounds=([-np.inf] + [lo] * 2 * order, [np.inf] + [hi] * 2 * order),
                           max_nfev=400 * (2 * order + 1),
                           **(dict(ftol=1e-6, xtol=1e-6) if exact_jac else {}))
    k, z, p = np.exp(res.x[0]), np.exp(res.x[1:order + 1]), np.exp(res.x[order + 1:])
    D = ct.ss([], [], [], [[k]])
    for zj, pj in zip(z, p):
        D = ct.series(D, ct.ss([[-pj]], [[1.0]], [[zj - pj]], [[1.0]]))
    return D


def scaling_system(fits, sizes) -> ct.StateSpace:
    """Block-diagonal D(s) = diag(fit_i I_{size_i})."""
    parts = []
    for f, n in zip(fits, sizes):
        parts += [f] * n
    return ct.append(*parts)
