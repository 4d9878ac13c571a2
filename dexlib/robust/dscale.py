"""Fitting D-scales: stable, minimum-phase real-rational functions whose magnitude matches
the D-scales that the mu upper bound found on a frequency grid."""
from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np
import scipy.optimize as so


def _magnitude_data(omega, mag):
    """omega and mag as float arrays; the magnitudes checked positive and finite."""
    omega, mag = np.asarray(omega, float), np.asarray(mag, float)
    if np.any(mag <= 0) or not np.all(np.isfinite(mag)):
        raise ValueError("D-scale magnitudes must be positive and finite")
    return omega, mag


def fit_magnitude(omega, mag, order: int, weight=None, exact_jac: bool = True) -> ct.StateSpace:
    """SISO D(s) = k prod_j (s + z_j) / (s + p_j), z_j, p_j > 0 (stable and minimum phase),
    fitted to ``mag`` = |D(j omega)| in the log domain by bounded least squares.

    SLICOT's ``sb10yd`` (in slycot) fits complex frequency data; a D-scale is known only in
    magnitude, and this fit weights each frequency by how close mu is to its peak, which
    ``sb10yd`` takes no weights for.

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
        ``K_2d.npz`` and ``K_3d.npz`` were designed that way (``dksyn(verify=False)``).
    """
    omega, mag = _magnitude_data(omega, mag)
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


def fit_magnitude_lp(omega, mag, order: int, hmax: float = 0.26, htol: float = 0.1,
                     max_lp: int = 60) -> ct.StateSpace:
    """The mu toolbox's D-scale fit (``musynflp`` -> ``fitmaglp`` -> ``magfit(d, [.26, .1, n, n])``,
    the fit of Skogestad & Postlethwaite's Table 8.2): a Chebyshev fit of |D|^2 by linear
    programming, unweighted.

    |D(j omega)|^2 = p(x) / q(x), x = omega^2 / omega_av, with p and q of degree ``order`` (q
    monic) within the band 1 / (1 + h) <= p / (q mag^2) <= 1 + h on the grid.  For a fixed h
    that is linear in the coefficients; the LP maximizes the margin inside the band (each
    constraint divided by q_bar, the last accepted q, which keeps the rows of comparable size),
    and h is bisected from ``hmax`` until the bracket is narrower than ``htol``.  Where p or q
    has a positive real root (|D|^2 would cross zero between grid points) points are added
    there, held within a factor 16 of the neighbouring data (the toolbox's cutting planes).
    D(s) is the stable minimum-phase spectral factor.

    The toolbox's ``fitmaglp`` plots the sensitivity weight but does not pass it to ``magfit``,
    so the fit is unweighted; ``htol`` = 0.1 makes it coarse (the band it stops at, not the
    optimal one).

    Raises
    ------
    ValueError
        For non-positive or non-finite data, or no positive frequencies.
    RuntimeError
        When no fit of this order is found within ``max_lp`` linear programs (the best one found
        is returned when the bracket could not be closed to ``htol``), or the fit has a root at
        zero frequency or a pole or zero more than a decade outside the grid (the data do not
        pin it down, and it makes the scaled plant nearly marginal or very fast).

    Examples
    --------
    3 (s + 0.5) / (s + 5), recovered from its magnitude (a tight ``htol``; the toolbox's 0.1
    stops at a band of 3% here):

    >>> om = np.logspace(-2, 2, 50)
    >>> D = fit_magnitude_lp(om, np.abs(3 * (1j * om + 0.5) / (1j * om + 5)), 1, htol=1e-6)
    >>> [round(float(v), 3) for v in (D.D[0, 0], -D.A[0, 0])]
    [3.0, 5.0]
    """
    d = _lp_data(omega, mag, order)
    if d.n == 0:
        return ct.ss([], [], [], [[float(np.sqrt(d.m_ref * np.sqrt(d.hi_m * d.lo_m)))]])
    best = _bisect_band(d, hmax, htol, max_lp)
    if best is None:
        raise RuntimeError(f"fit_magnitude_lp: no order-{d.n} fit of the D-scale data was found")
    return _spectral_factor(d, best[0], best[1])


@dataclass(frozen=True, eq=False)
class _LpData:
    """The D-scale data in the variables of :func:`fit_magnitude_lp`'s LP.

    Attributes
    ----------
    x0 : numpy.ndarray
        x = omega^2 / w_av at the positive frequencies, ascending.
    m2 : numpy.ndarray
        |D|^2 there, relative to m_ref.
    w2 : numpy.ndarray
        omega^2 there.
    m_ref : float
        The geometric mean of |D|^2.
    w_av : float
        The geometric mean of the smallest and largest omega^2.
    n : int
        The order of p and q.
    lo_m, hi_m : float
        The smallest and largest of ``m2``.
    """

    x0: np.ndarray
    m2: np.ndarray
    w2: np.ndarray
    m_ref: float
    w_av: float
    n: int
    lo_m: float
    hi_m: float


@dataclass(eq=False)
class _BandPoints:
    """The points the band constrains: x, |D|^2 there, and tol, which scales the band per
    point (1 + h tol: 1 on the data, wider on the points added at roots; rescaled in place as
    h moves)."""

    xs: np.ndarray
    ms: np.ndarray
    tol: np.ndarray


def _lp_data(omega, mag, order) -> _LpData:
    """The positive-frequency data, sorted and normalized for the LP."""
    omega, mag = _magnitude_data(omega, mag)
    keep = omega > 0
    if not keep.any():
        raise ValueError("fit_magnitude_lp needs positive frequencies")
    w2, m2 = omega[keep] ** 2, mag[keep] ** 2
    i = np.argsort(w2)
    # |D|^2 relative to its geometric mean: the LP's tolerances are absolute, and D-scales span
    # decades (the constraints on p(0) would otherwise sit below them)
    m_ref = float(np.exp(np.mean(np.log(m2))))
    w2, m2 = w2[i], m2[i] / m_ref
    w_av = np.sqrt(w2[0] * w2[-1])                       # x = w^2 / w_av spans the grid evenly
    return _LpData(w2 / w_av, m2, w2, m_ref, w_av, int(order), m2.min(), m2.max())


def _bisect_band(d: _LpData, hmax: float, htol: float, max_lp: int):
    """h bisected from ``hmax`` until the bracket is narrower than ``htol``: the best fit
    (p, q, its band on the data), or None when no LP was feasible."""
    npts = len(d.w2)
    pts = _BandPoints(d.x0.copy(), d.m2.copy(), np.ones(npts))
    q_bar = np.ones(d.n + 1)
    h, h_hi, h_lo = hmax, hmax, 0.0
    htol = min(htol, 0.49 * hmax)
    best = None
    for _ in range(max_lp):
        if h_hi - h_lo <= htol * max(h_hi / hmax, 1.0):
            break
        z = _band_lp(d, pts, q_bar, h)
        h_old = h
        if z is None:                                    # not feasible at this band
            if best is not None:
                h_lo, h = h, 0.5 * (h + h_hi)
            else:
                h_lo, h = h, 2 * h
                h_hi = h
        else:
            pc, qc = z[:d.n + 1], np.concatenate([[1.0], z[d.n + 1:2 * d.n + 1]])
            crossing = [r.real for poly in (pc, qc) for r in np.roots(poly)
                        if abs(r.imag) == 0 and r.real > 0]
            if crossing:
                pts = _hold_roots(d, pts, crossing, h)
            else:
                g = np.polyval(pc, d.x0) / np.polyval(qc, d.x0)
                fit = float(np.max(np.maximum(g / d.m2, d.m2 / g) - 1.0))
                if best is not None and fit >= best[2]:
                    break                                # the LP's own precision: no progress left
                best, q_bar = (pc, qc, fit), qc
                h_hi, h = fit, 0.5 * (fit + h_lo)
        if h != h_old and len(pts.xs) > npts:            # the added points' band stays a factor 16
            pts.tol[npts:] *= h_old / h
    return best


def _band_lp(d: _LpData, pts: _BandPoints, q_bar, h: float):
    """The LP at band ``h``: its solution [p (n+1), q without its leading 1 (n), margin], or
    None where it has no positive margin."""
    n, xs, ms, tol = d.n, pts.xs, pts.ms, pts.tol
    lo_m, hi_m = d.lo_m, d.hi_m
    nv = 2 * n + 2
    V = xs[:, None] ** np.arange(n, -1, -1)              # x^n .. x^0
    qb = np.polyval(q_bar, xs)
    band = 1.0 + h * tol
    # p/m2 <= band q - margin tol q_bar ;  p/m2 >= q/band + margin tol q_bar / band^2
    upper = np.hstack([V / ms[:, None], -band[:, None] * V[:, 1:], (tol * qb)[:, None]])
    lower = np.hstack([-V / ms[:, None], V[:, 1:] / band[:, None], (tol * qb / band ** 2)[:, None]])
    A = np.vstack([upper / qb[:, None], lower / qb[:, None]])
    b = np.concatenate([band * V[:, 0], -V[:, 0] / band]) / np.concatenate([qb, qb])
    extra = np.zeros((6, nv))
    extra[0, -1] = 1.0                                   # margin <= h
    extra[1, 0] = -1.0                                   # p's leading coefficient >= min |D|^2 / 100
    extra[2, n] = -1.0                                   # p(0) >= 0
    extra[3, 2 * n] = -1.0                               # q(0) >= 0
    extra[4, [n, 2 * n]] = [1.0, -100 * hi_m]            # p(0) <= 100 max |D|^2 q(0)
    extra[5, [n, 2 * n]] = [-1.0, lo_m / 100]            # p(0) >= min |D|^2 / 100 q(0)
    A = np.vstack([extra, A])
    b = np.concatenate([[h, -lo_m / 100, 0, 0, 0, 0], b])
    scale = np.abs(A).max(axis=0)
    scale[scale == 0] = 1.0
    c = np.zeros(nv)
    c[-1] = -1.0
    res = so.linprog(c / scale, A_ub=A / scale, b_ub=b, bounds=[(None, None)] * nv, method="highs")
    margin = res.x[-1] / scale[-1] if res.status == 0 else -1.0
    return res.x / scale if margin > 0 else None


def _hold_roots(d: _LpData, pts: _BandPoints, crossing, h: float) -> _BandPoints:
    """``pts`` with three points added at each positive real root of p or q, where |D|^2 would
    cross zero, held near the neighbouring data (magfit: between the two smallest)."""
    xs, ms, tol = pts.xs, pts.ms, pts.tol
    npts = len(d.x0)
    for r in crossing:
        new = r * np.array([0.9, 1.0, 1.1])
        j = int(np.searchsorted(d.x0, r))
        if j == 0 or j == npts:
            mv = d.m2[0] if j == 0 else d.m2[-1]
            tv = 15.0 / h
        else:
            mv = np.sqrt(d.m2[j - 1] * d.m2[j])
            tv = (16.0 * max(d.m2[j - 1], d.m2[j]) / mv - 1.0) / h
        xs = np.concatenate([xs, new])
        ms = np.concatenate([ms, np.full(3, mv)])
        tol = np.concatenate([tol, np.full(3, tv)])
    return _BandPoints(xs, ms, tol)


def _spectral_factor(d: _LpData, pc, qc) -> ct.StateSpace:
    """The stable minimum-phase D(s) with |D(j omega)|^2 = p(x) / q(x) (times m_ref), checked."""
    n = d.n
    # a root at x = 0 in both p and q cancels (the LP's p(0) = q(0) = 0 vertex), as in magfit
    while len(pc) > 1 and abs(pc[-1]) <= 1e-13 * np.abs(pc).max() and abs(qc[-1]) <= 1e-13 * np.abs(qc).max():
        pc, qc = pc[:-1], qc[:-1]
    # |D(jw)|^2 = p(w^2 / w_av) / q(w^2 / w_av): each root r in x is a pair s = +-sqrt(-r w_av)
    zs = -np.sqrt(-np.roots(pc).astype(complex) * d.w_av)
    ps = -np.sqrt(-np.roots(qc).astype(complex) * d.w_av)
    if np.any(zs.real >= 0) or np.any(ps.real >= 0):
        raise RuntimeError("fit_magnitude_lp: the fitted |D|^2 has a root at zero frequency")
    w_lo, w_hi = np.sqrt(d.w2[0]) / 10, np.sqrt(d.w2[-1]) * 10
    corners = np.abs(np.concatenate([zs, ps]))
    if np.any(corners < w_lo) or np.any(corners > w_hi):
        # not pinned down by the data, and a nearly marginal or very fast mode of the scaled plant
        raise RuntimeError(f"fit_magnitude_lp: the order-{n} fit has a pole or zero more than a decade "
                           f"outside the grid ({corners.min():.3g} .. {corners.max():.3g} rad/s "
                           f"against {10 * w_lo:.3g} .. {w_hi / 10:.3g})")
    num = np.real(np.poly(zs)) * np.sqrt(pc[0] * d.m_ref)
    den = np.real(np.poly(ps))
    return ct.ss(ct.tf(num, den))


def scaling_system(fits, sizes) -> ct.StateSpace:
    """Block-diagonal D(s) = diag(fit_i I_{size_i})."""
    parts = []
    for f, n in zip(fits, sizes):
        parts += [f] * n
    return ct.append(*parts)
