"""D-K iteration (mu-synthesis), Eq. (17): min_K inf_D ||D F_l(P, K) D^-1||_inf.

Like MATLAB's musyn: the first inputs/outputs of P are the uncertainty channels (w, z), then
the performance channels (d, e), then the control channels (u, y).  The D-step uses complex-mu
D-scales (real blocks relaxed to complex, the classical D-K iteration of the mu-Analysis and
Synthesis Toolbox the paper cites); the robust stability of the result is then analysed with
real mu (:func:`dexlib.robust.robstab`).  With ``mixed=True`` it is D-G-K instead (Young 1996,
MATLAB's ``MixedMU``): real blocks stay real, the D-step also fits G-scalings, and the K-step
is the scaled plant of :func:`dg_step` (see :mod:`dexlib.robust.gscale`).

At the defaults nothing needs tuning (as musyn): the mu grid is chosen from the first closed
loop, dense where its mu peaks; each D-scale's fit order is the lowest (0 up to ``fit_order``)
whose fitted scaling keeps the scaled bound within ``fit_tol`` of the unfitted mu bound; the
iteration keeps the best controller and stops when the last ``window`` K-steps together
improved its peak by less than ``tol``.  Before each K-step the fitted D-scales get one common
gain, the one (searched over a fixed number of syntheses) that gives the K-step the smallest
gamma (:func:`search_gain`): the D-scales were optimal for the previous controller, and the
K-step that follows is sensitive to their level relative to the performance block.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import control as ct
import numpy as np
import pandas as pd
import scipy.optimize as so
from tqdm.auto import tqdm

from . import blocks as bl
from . import gscale as gs
from .budget import require_count
from .certify import certified_upper
from .dscale import fit_magnitude, fit_magnitude_lp, scaling_system
from .hinf import AssumptionError, hinfnorm, hinfsyn
from .lti import as_statespace, lft_lower
from .mu import default_omega, freqresp, mussv
from .options import resolve_options
from .uncertain import UncertainSystem, UncertainTF, lftdata


@dataclass
class DKResult:
    """What :func:`dksyn` returns: the best controller, its peak mu and the iteration table.

    The result unpacks as MATLAB's ``[K, CLperf, info] = musyn(...)`` does, with the peak mu:
    ``K, CL, mu, info = dksyn(...)`` (``info`` is the result itself).

    Attributes
    ----------
    K : control.StateSpace
        The controller with the smallest peak mu (inputs y, outputs u).
    mu_peak : float
        Its peak mu upper bound (robust performance with complex D-scales; with
        ``mixed=True`` the mixed-mu upper bound).
    history : pandas.DataFrame
        One row per K-step: ``iteration`` (1-based), ``gamma`` (of the H-infinity step),
        ``mu_upper``, ``mu_lower`` (NaN unless ``lower=True``), ``fit_order`` (the fit orders
        of the D-step before it, comma-separated; "0" on the first row), ``K_order``,
        ``d_gain`` (the gain of the search, 1 without it) and ``best`` (True on the row of
        ``K``).
    omega : numpy.ndarray
        The frequency grid of the last mu-step, rad/s.
    mu_upper : numpy.ndarray
        The mu upper bound of ``K`` per frequency of its own mu-step's grid (``omega``, unless
        the off-grid check of a later D-step added frequencies to the grid).
    dscales : numpy.ndarray
        The D-scales of ``K``'s mu analysis, shape (frequencies, blocks): d_i of each block
        of the robust-performance structure, the performance block's (last) 1.
    fits : list of control.StateSpace
        The fitted D_i(s) of the uncertainty blocks used to design ``K`` (empty when ``K``
        comes from the first K-step, or with ``mixed=True``).
    best_iteration : int
        Which K-step (1-based, as in ``history``) gave ``K``.
    CL : control.StateSpace
        The closed loop F_l(P, K) of ``K`` (inputs [w; d], outputs [z; e]).


    Examples
    --------
    The distillation column (S&P, Table 8.2), the first K-step only:

    >>> from dexlib.robust.examples import distillation_column
    >>> r = dksyn(distillation_column(), 2, 2, [[1, 0], [1, 0]], max_iter=0, progress=False, verbose=False)
    >>> r.best_iteration, r.K.nstates, round(r.mu_peak, 2), list(r.history.columns)[:3]
    (1, 6, 1.18, ['iteration', 'gamma', 'mu_upper'])
    >>> r      # doctest: +ELLIPSIS
    DKResult(mu_peak=1.18..., best_iteration=1 of 1, K order 6, ... frequencies, 0 D-scale fits)
    """

    K: ct.StateSpace               #: the controller with the smallest peak mu
    mu_peak: float                 #: its peak mu upper bound (robust performance, complex D-scales)
    history: pd.DataFrame          #: iteration, gamma, mu_upper, mu_lower, fit_order, K_order, d_gain, best
    omega: np.ndarray
    mu_upper: np.ndarray           #: mu upper bound of the best K per frequency
    dscales: np.ndarray            #: the D-scales of the best K's mu analysis (per frequency, per block)
    fits: list = field(default_factory=list)   #: the fitted D(s) used to design the best K
    best_iteration: int = 1        #: which K-step (1-based, as in ``history``) gave K
    CL: ct.StateSpace | None = None  #: F_l(P, K), the closed loop of the best K

    def __iter__(self):
        # MATLAB's [K, CLperf, info] = musyn(...), with the peak mu: K, CL, mu, info = dksyn(...)
        return iter((self.K, self.CL, self.mu_peak, self))

    def __repr__(self) -> str:
        # the arrays and the controller's matrices would print kilobytes
        return (f"DKResult(mu_peak={self.mu_peak:.4g}, best_iteration={self.best_iteration} of "
                f"{len(self.history)}, K order {self.K.nstates}, {len(self.omega)} frequencies, "
                f"{len(self.fits)} D-scale fits)")


def _fit_weight(r):
    """Weight of each frequency in the D-fit, from mu there relative to its peak."""
    return r ** 2 + 1e-3


def _inv(D: ct.StateSpace) -> ct.StateSpace:
    A, B, C, Dd = (np.asarray(X, float) for X in (D.A, D.B, D.C, D.D))
    Di = np.linalg.inv(Dd)
    if A.shape[0] == 0:
        return ct.ss([], [], [], Di)
    return ct.ss(A - B @ Di @ C, B @ Di, -Di @ C, Di)


def split_blk(blk, ninputs: int, noutputs: int, nmeas: int, ncon: int, perf_block: bool | None = None):
    """The uncertainty blocks of ``blk``, accepting both conventions: the uncertainty blocks
    alone (the performance block is added), or, as dkpy and the mu toolbox write it, with the
    performance block last.  ``perf_block`` says which; with None the sizes tell, and a last
    full block larger than 1 x 1 that could be either (a performance block of the wrong size
    reads as an uncertainty block and silently re-partitions P) is refused.

    Raises
    ------
    ValueError
        When the sizes fit neither reading, not the one ``perf_block`` names, or the reading
        is ambiguous.
    """
    blocks = bl.parse_blk(blk)
    nr, nc = bl.dims(blocks)
    nd, ne = ninputs - nr - ncon, noutputs - nc - nmeas
    last = blocks[-1]
    if perf_block is not False and len(blocks) > 1 and last.kind == "full":
        nr1, nc1 = bl.dims(blocks[:-1])
        if (ninputs - nr1 - ncon, noutputs - nc1 - nmeas) == (last.rows, last.cols):
            return blocks[:-1]
    if perf_block is True:
        raise ValueError(f"blk's last block {[last.rows, last.cols]} is not P's performance block: "
                         f"the other blocks leave {ninputs - bl.dims(blocks[:-1])[0] - ncon} performance "
                         f"inputs and {noutputs - bl.dims(blocks[:-1])[1] - nmeas} outputs")
    if nd > 0 and ne > 0:
        if perf_block is None and last.kind == "full" and last.rows * last.cols > 1:
            raise ValueError(f"blk is ambiguous: its last block {[last.rows, last.cols]} is read as an "
                             f"uncertainty block (leaving nd = {nd} performance inputs, ne = {ne} "
                             f"outputs), but it may be meant as the performance block; pass "
                             f"perf_block=False to confirm the first reading, or fix its size")
        return blocks
    raise ValueError(f"blk does not fit P: with nmeas = {nmeas}, ncon = {ncon} its blocks leave "
                     f"nd = {nd} performance inputs and ne = {ne} outputs; give the uncertainty "
                     f"blocks alone, or with the performance block [nd, ne] last")


def analysis_blk(unc, nd: int, ne: int, mixed: bool = False) -> np.ndarray:
    """MATLAB rows of the robust-performance structure: the uncertainty blocks (real ones
    relaxed to complex unless ``mixed``) and the full performance block [nd, ne]."""
    blocks = unc if mixed else bl.as_complex(unc)
    return np.array([[-b.rows if b.kind == "real" else b.rows, 0 if b.scalar else b.cols]
                     for b in blocks] + [[nd, ne]])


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


@dataclass(frozen=True)
class Channels:
    """The channels of a generalized plant P as the D-K steps see them: inputs [w, d, u],
    outputs [z, e, y].

    Attributes
    ----------
    unc : list of Block
        The uncertainty blocks (w, z).
    nd, ne : int
        The performance inputs and outputs.
    nmeas, ncon : int
        The measurements y and the controls u.
    """

    unc: list
    nd: int
    ne: int
    nmeas: int
    ncon: int

    @classmethod
    def of(cls, P: ct.StateSpace, blk, nmeas: int, ncon: int, perf_block: bool | None = None) -> Channels:
        """P's channels, from the uncertainty structure ``blk`` (:func:`split_blk`) and the
        sizes of y and u.

        Parameters
        ----------
        P : control.StateSpace
            The generalized plant.
        blk : array-like
            The uncertainty structure (MATLAB rows), with or without the performance block.
        nmeas, ncon : int
            The sizes of y and u.
        perf_block : bool, optional
            Whether ``blk`` ends with the performance block (None: the sizes tell).

        Returns
        -------
        Channels
            The blocks and the sizes.
        """
        unc = split_blk(blk, P.ninputs, P.noutputs, nmeas, ncon, perf_block)
        nr, nc = bl.dims(unc)                 # Delta: nr x nc, so w has nr, z has nc entries
        return cls(unc, P.ninputs - nr - ncon, P.noutputs - nc - nmeas, nmeas, ncon)


def _scaled(H, mags, unc, nd, ne):
    """D_z M D_w^-1 per frequency, with the D magnitudes ``mags`` of the uncertainty blocks
    (the performance block's is 1)."""
    m = np.stack(list(mags) + [np.ones(H.shape[0])], axis=1)        # (frequency, block)
    dz = np.repeat(m, [b.cols for b in unc] + [ne], axis=1)
    dw = np.repeat(m, [b.rows for b in unc] + [nd], axis=1)
    return dz[:, :, None] * H / dw[:, None, :]


def _sigma_max(X) -> np.ndarray:
    return np.linalg.svd(X, compute_uv=False)[:, 0]


#: How D-scales are fitted: weighted least squares in log magnitude, or the mu toolbox's
#: unweighted Chebyshev LP (:func:`dexlib.robust.dscale.fit_magnitude_lp`).
D_FITS = ("lsq", "magfit")


def _magnitude_fit(om, mag, order, weight, exact_jac=True, method="lsq"):
    """A D-scale fit (:func:`dexlib.robust.dscale.fit_magnitude`, or with ``method`` "magfit"
    :func:`~dexlib.robust.dscale.fit_magnitude_lp`) and its magnitude on om."""
    f = fit_magnitude_lp(om, mag, order) if method == "magfit" else fit_magnitude(om, mag, order, weight, exact_jac)
    return f, np.abs(freqresp(f, om)[:, 0, 0])


def _raise_orders(excess, maxima: dict, fit_tol: float) -> dict:
    """Fit orders raised from 0 one at a time, always the one that lowers ``excess(orders)``
    most, until it is at most ``fit_tol`` or every order is at its maximum."""
    orders = {c: 0 for c in maxima}
    cur = excess(orders)
    while cur > fit_tol:
        trials = []
        for c in maxima:
            if orders[c] < maxima[c]:
                o2 = dict(orders)
                o2[c] += 1
                e = excess(o2)
                if np.isfinite(e):           # an order with no fit is skipped
                    trials.append((e, o2))
        if not trials:
            break
        cur, orders = min(trials, key=lambda t: t[0])
    return orders


def fit_dscales(omega, dscales, mu_upper, H, ch: Channels, fit: DScaleFit | None = None):
    """Fit each block's D-scale by a stable minimum-phase D_i(s); with ``fit.auto_order`` the
    order of each is raised, one block at a time (the one that lowers the excess most), from 0
    until the scaled bound of the fitted scalings exceeds the unfitted mu upper bound by at
    most ``fit.tol`` times its peak at every frequency, or every order is ``fit.order``.

    Parameters
    ----------
    omega : numpy.ndarray
        The frequency grid, rad/s.
    dscales : numpy.ndarray
        The D-scales d_i of the mu analysis on ``omega``, shape (frequencies, blocks).
    mu_upper : numpy.ndarray
        The mu upper bound on ``omega``.
    H : numpy.ndarray
        The closed loop's frequency response on ``omega``, shape (frequencies, outputs, inputs).
    ch : Channels
        The channels: the uncertainty blocks ``ch.unc`` and the performance sizes ``ch.nd``,
        ``ch.ne`` (the measurement and control sizes are not used).
    fit : DScaleFit, optional
        The largest order (``order``), whether to choose it (``auto_order``), the tolerance
        (``tol``), the fit (``method``, ``exact_jac``); the defaults when None.

    Returns
    -------
    (fits, orders)
        The fitted D_i(s) and their orders, one of each per uncertainty block.
    """
    fit = DScaleFit() if fit is None else fit
    unc, nd, ne = ch.unc, ch.nd, ch.ne
    k = omega > 0
    om = omega[k]
    weight = _fit_weight(mu_upper[k] / mu_upper.max())
    cache = {}

    def block_fit(i, o):
        """The fit of block i at order o; a RuntimeError (the LP fit found none) when ``auto_order``
        may choose another order is kept and raised only if this order is the one used."""
        if (i, o) not in cache:
            try:
                cache[i, o] = _magnitude_fit(om, np.sqrt(dscales[k, i]), o, weight, fit.exact_jac, fit.method)
            except RuntimeError as e:
                cache[i, o] = e
        return cache[i, o]
    nb = len(unc)
    Hk = H[k]
    mu_k, mu_max = mu_upper[k], mu_upper.max()

    def excess(orders):
        """How far the fitted scaled bound rises above the unfitted one, relative to the peak
        (the worst frequency counts: a fit that is off below the peak misleads the K-step)."""
        fs = [block_fit(i, orders[i]) for i in range(nb)]
        if any(isinstance(f, RuntimeError) for f in fs):
            return np.inf
        sb = _sigma_max(_scaled(Hk, [f[1] for f in fs], unc, nd, ne))
        return float(np.max(sb - mu_k)) / mu_max
    orders = [fit.order] * nb
    if fit.auto_order:
        chosen = _raise_orders(excess, {i: fit.order for i in range(nb)}, fit.tol)
        orders = [chosen[i] for i in range(nb)]
    fits = [block_fit(i, o) for i, o in enumerate(orders)]
    for i, f in enumerate(fits):
        if isinstance(f, RuntimeError):
            raise RuntimeError(f"D-step: block {i + 1}'s D-scale has no order-{orders[i]} fit ({f})")
    return [f[0] for f in fits], orders


@dataclass(frozen=True)
class _DGMagnitudes:
    """D-G scalings per block on a frequency grid: |D_i|, g~_i and |c_i| (one array each;
    g~ = 0 and |c| = 1 on complex blocks)."""

    d: list
    g: list
    c: list


def _dg_fitted_bound(H, beta, mags: _DGMagnitudes, ch: Channels):
    """sigma_max((N - j G~) diag(1/|c|)) per frequency, N = D M D^-1 / beta, for the scalings
    ``mags`` of the uncertainty blocks ``ch.unc``: <= 1 where the scalings prove the level
    beta (see :mod:`dexlib.robust.gscale`)."""
    unc = ch.unc
    N = _scaled(H, mags.d, unc, ch.nd, ch.ne) / beta
    rr = bl.ranges(unc)
    for i, b in enumerate(unc):
        if b.kind == "real":
            r, c = rr[i]
            idx = np.arange(b.rows)
            N[:, c.start + idx, r.start + idx] -= 1j * mags.g[i][:, None]
            N[:, :, r] /= mags.c[i][:, None, None]
    return _sigma_max(N)


@dataclass(frozen=True)
class _DGFits:
    """The fits of one D-G step on the grid's positive frequencies ``om`` (weighted by
    ``weight``): ``d`` the D-scales there (frequency, block), ``g`` the G-scales of the real
    blocks by block index, ``nb`` the blocks.  Each fit is computed once."""

    om: np.ndarray
    weight: np.ndarray
    d: np.ndarray
    g: dict
    nb: int
    cache: dict = field(default_factory=dict)

    def dfit(self, i: int, o: int):
        """Block i's D-scale fitted at order o: (D_i(s), |D_i| on om)."""
        if ("d", i, o) not in self.cache:
            self.cache["d", i, o] = _magnitude_fit(self.om, np.sqrt(self.d[:, i]), o, self.weight)
        return self.cache["d", i, o]

    def gfit(self, i: int, o: int):
        """Block i's G-scale fitted at order o: (poles, residues, g~ on om, c(s), |c| on om)."""
        if ("g", i, o) not in self.cache:
            p, r = gs.fit_gscale(self.om, self.g[i], o, self.weight)
            gv = gs.g_values(self.om, p, r)
            c = _magnitude_fit(self.om, np.sqrt(1 + gv ** 2), 2 * len(p), self.weight) if len(p) else \
                (ct.ss([], [], [], [[1.0]]), np.ones(len(self.om)))
            self.cache["g", i, o] = (p, r, gv) + c
        return self.cache["g", i, o]

    def unfitted(self) -> _DGMagnitudes:
        """The magnitudes of the scalings themselves, which the fits approximate."""
        zero, one = np.zeros(len(self.om)), np.ones(len(self.om))
        return _DGMagnitudes([np.sqrt(self.d[:, i]) for i in range(self.nb)],
                             [self.g.get(i, zero) for i in range(self.nb)],
                             [np.sqrt(1 + self.g[i] ** 2) if i in self.g else one for i in range(self.nb)])

    def fitted(self, orders: dict) -> _DGMagnitudes:
        """The magnitudes of the fits of orders {("d", i): ..., ("g", i): ...}."""
        zero, one = np.zeros(len(self.om)), np.ones(len(self.om))
        gv = [self.gfit(i, orders["g", i])[2] if i in self.g else zero for i in range(self.nb)]
        cm = [self.gfit(i, orders["g", i])[4] if i in self.g else one for i in range(self.nb)]
        dm = [self.dfit(i, orders["d", i])[1] for i in range(self.nb)]
        return _DGMagnitudes(dm, gv, cm)


def dg_step(P, CL, omega, ch: Channels, beta, fit: DScaleFit | None = None):
    """The D-G step of mixed-mu synthesis: D and G scalings of the closed loop CL at the level
    ``beta`` (:func:`dexlib.robust.gscale.scalings_at_level`), fitted (orders raised one
    scaling at a time until the fitted bound is within ``fit_tol`` of the unfitted one), and
    the scaled plant whose H-infinity norm below 1 proves mixed mu below beta.

    Returns (Pk, orders, bound): orders of the D fits, then of the G fits of the real blocks;
    the fitted scaled bound of CL on the grid's positive frequencies (sigma_max of the scaled
    loop there, :func:`_dg_fitted_bound`).  ``fit``: the fits' orders (``order`` for D,
    ``g_order`` for G) and ``tol``.
    """
    fit = DScaleFit() if fit is None else fit
    unc, nd, ne = ch.unc, ch.nd, ch.ne
    H = freqresp(CL, omega)
    d, gt, bound = gs.scalings_at_level(H, list(unc) + [bl.Block("full", nd, ne)], beta)
    k = omega > 0
    Hk = H[k]
    real = [i for i, b in enumerate(unc) if b.kind == "real"]
    fits = _DGFits(omega[k], _fit_weight(bound[k] / bound.max()), d[k],
                   {i: gt[k, j] for j, i in enumerate(real)}, len(unc))
    target = _dg_fitted_bound(Hk, beta, fits.unfitted(), ch)

    def excess(orders):
        return float(np.max(_dg_fitted_bound(Hk, beta, fits.fitted(orders), ch) - target)) / float(target.max())
    maxima = {}
    for i in range(len(unc)):     # each block's D, then its G: the order in which ties are broken
        maxima["d", i] = fit.order
        if i in fits.g:
            maxima["g", i] = fit.g_order
    orders = _raise_orders(excess, maxima, fit.tol)
    Pk = _dg_scaled_plant(P, beta, fits, orders, ch)
    return (Pk, [orders["d", i] for i in range(len(unc))] + [orders["g", i] for i in real],
            _dg_fitted_bound(Hk, beta, fits.fitted(orders), ch))


def _dg_scaled_plant(P, beta, fits: _DGFits, orders: dict, ch: Channels) -> ct.StateSpace:
    """The plant scaled by the D-G fits of ``orders``, divided by beta: its H-infinity norm
    below 1 with a controller proves mixed mu below beta (see :mod:`dexlib.robust.gscale`)."""
    unc, nd, ne, nmeas, ncon = ch.unc, ch.nd, ch.ne, ch.nmeas, ch.ncon
    one_ss = ct.ss([], [], [], [[1.0]])
    dsys = [fits.dfit(i, orders["d", i])[0] for i in range(len(unc))]
    left, right, add = [], [], []
    for i, b in enumerate(unc):
        if i in fits.g:
            p, r, _, c, _ = fits.gfit(i, orders["g", i])
            a, bsys = gs.allpass_and_b(p, r)
            ci = _inv(c)
            left += [ct.series(dsys[i], a)] * b.cols
            right += [ct.series(ci, _inv(dsys[i]))] * b.rows
            add.append(ct.append(*[ct.series(ci, bsys)] * b.rows))
        else:
            left += [dsys[i]] * b.cols
            right += [_inv(dsys[i])] * b.rows
            add.append(ct.ss([], [], [], np.zeros((b.cols, b.rows))))
    L = ct.append(*(left + [one_ss] * ne), ct.ss([], [], [], np.eye(nmeas) * beta))
    R = ct.append(*(right + [one_ss] * nd), ct.ss([], [], [], np.eye(ncon)))
    Add = ct.append(*add, ct.ss([], [], [], np.zeros((ne + nmeas, nd + ncon))))
    # L carries beta on y so that dividing everything by beta leaves y unscaled
    return ct.ss(ct.parallel(ct.series(R, P, L) * (1.0 / beta), Add))


def _with_frequency(mu, extra):
    """mu's grid data with one more frequency (``extra``, a one-point analysis) merged in."""
    om = np.concatenate([mu.omega, extra.omega])
    i = np.argsort(om, kind="stable")
    up = np.concatenate([mu.upper, extra.upper])[i]
    return replace(mu, omega=om[i], upper=up, lower=np.concatenate([mu.lower, extra.lower])[i],
                   dscales=np.concatenate([mu.dscales, extra.dscales])[i],
                   peak_upper=max(mu.peak_upper, extra.peak_upper))


def d_step(P, CL, omega, mu, ch: Channels, fit: DScaleFit):
    """The D-step of D-K: fit sqrt(d_i) (d_i scales z^H D z) of each uncertainty block as
    ``fit`` says and scale the plant.  Returns (Pk, fits, orders)."""
    H = freqresp(CL, omega)
    fits, orders = fit_dscales(omega, mu.dscales, mu.upper, H, ch, fit)
    return scaled_plant(P, fits, ch), fits, orders


def scaled_plant(P, fits, ch: Channels) -> ct.StateSpace:
    """D P D^-1 with the fitted D-scales ``fits`` of the uncertainty blocks (the performance
    block's scaling is 1, the control channels are not scaled).

    Examples
    --------
    Constant scalings 2 and 0.5 on the distillation column's two input-uncertainty channels:
    z_i is multiplied by d_i, w_i divided by it.

    >>> import control as ct
    >>> from dexlib.robust.examples import distillation_column
    >>> P = distillation_column()
    >>> ch = Channels.of(P, [[1, 0], [1, 0]], 2, 2)
    >>> Pk = scaled_plant(P, [ct.ss([], [], [], [[2.0]]), ct.ss([], [], [], [[0.5]])], ch)
    >>> Pk.nstates == P.nstates, bool(np.allclose(Pk.C[:2], np.diag([2.0, 0.5]) @ P.C[:2]))
    (True, True)
    """
    unc, nd, ne, nmeas, ncon = ch.unc, ch.nd, ch.ne, ch.nmeas, ch.ncon
    one = ct.ss([], [], [], [[1.0]])
    Dz = scaling_system(fits + [one], [b.cols for b in unc] + [ne])
    Dw = scaling_system(fits + [one], [b.rows for b in unc] + [nd])
    L = ct.append(Dz, ct.ss([], [], [], np.eye(nmeas)))
    R = ct.append(_inv(Dw), ct.ss([], [], [], np.eye(ncon)))
    return ct.ss(ct.series(R, P, L))


def _with_gain(fits, c: float):
    return [ct.ss(f.A, f.B, c * np.asarray(f.C), c * np.asarray(f.D)) for f in fits]


def search_gain(P, fits, ch: Channels, syn_one=None, max_syn: int = 12, log_range: float = 1.0):
    """The common gain c of the fitted D-scales (c D_i(s) for every uncertainty block, the
    performance block's scaling kept at 1) that minimizes the next K-step's gamma.

    The D-step fits the scalings that were optimal for the previous controller; the K-step then
    changes the controller, and the D level that suits the new one differs.  On the distillation
    column a gain of 0.87 alone lowers K-step 2's gamma from 1.035 to 0.995.  Bounded Brent over
    log c in [-``log_range``, ``log_range``], at most ``max_syn`` H-infinity syntheses besides
    c = 1 (whose result ``syn_one`` is reused when given, and which wins ties), so the K-step's
    gamma is never above the unscaled fits' and the count, not the clock, bounds the work.
    (Its peak mu, analysed after, is not guaranteed the same way.)

    Returns
    -------
    (c, syn, Pk, fits)
        The gain, the K-step's :class:`~dexlib.robust.hinf.HinfResult` at it, the scaled plant
        and the scaled fits.

    Examples
    --------
    The distillation column's first D-step with the book's settings (4th-order fits, no gain
    search), then the gain search on its fits:

    >>> from dexlib.robust.examples import distillation_column
    >>> P = distillation_column()
    >>> r = dksyn(P, 2, 2, [[1, 0], [1, 0]], omega=np.logspace(-3, 3, 61), max_iter=1, fit_order=4,
    ...           auto_order=False, gain_search=False, progress=False, verbose=False)
    >>> c, syn, Pk, fits = search_gain(P, r.fits, Channels.of(P, [[1, 0], [1, 0]], 2, 2))
    >>> round(float(r.history["gamma"].iloc[1]), 3), round(c, 2), round(syn.gamma, 3)
    (1.035, 0.87, 0.995)
    """
    tried = {}

    def gamma(lc):
        lc = float(lc)
        if lc not in tried:
            f = _with_gain(fits, np.exp(lc))
            Pk = scaled_plant(P, f, ch)
            try:
                syn = syn_one if (lc == 0.0 and syn_one is not None) else hinfsyn(Pk, ch.nmeas, ch.ncon)
            except (RuntimeError, AssumptionError, np.linalg.LinAlgError):
                syn = None
            tried[lc] = (np.inf if syn is None else syn.gamma, syn, Pk, f)
        return tried[lc][0]
    gamma(0.0)
    so.minimize_scalar(gamma, bounds=(-log_range, log_range), method="bounded",
                       options=dict(maxiter=max_syn, xatol=0.01))
    lc = min(tried, key=lambda k: (tried[k][0], abs(k)))
    g, syn, Pk, f = tried[lc]
    if syn is None:
        raise RuntimeError("D-K gain search: no gain of the fitted D-scales gave an admissible "
                           "H-infinity controller")
    return float(np.exp(lc)), syn, Pk, f


# -- the iteration as strategies ------------------------------------------------------------
@dataclass(frozen=True)
class HinfKStep:
    """The K-step: H-infinity synthesis on the D-scaled plant (:func:`~dexlib.robust.hinf.hinfsyn`).

    Attributes
    ----------
    verify : bool
        Check SB10AD's gamma against its closed loop's norm (False: taken on trust, as the
        saved designs were made).
    """

    verify: bool = True

    def __call__(self, Pk, nmeas: int, ncon: int, gamma_known=None):
        return hinfsyn(Pk, nmeas, ncon, verify=self.verify, gamma_known=gamma_known)


@dataclass(frozen=True)
class MuStep:
    """The mu-step: :func:`~dexlib.robust.mu.mussv`'s fast upper bound on the grid (no LMI).

    Attributes
    ----------
    lower : bool
        Also lower bounds near the peak, for the table.
    """

    lower: bool = False

    def __call__(self, CL, blk, omega):
        return mussv(CL, blk, omega, refine=False, lower="peak" if self.lower else False)

    def at(self, CL, blk, w: float):
        """The upper bound at the one frequency ``w`` (the off-grid check of a fit)."""
        return mussv(CL, blk, np.array([w]), refine=False, lower=False, peak_search=False)


@dataclass(frozen=True)
class DScaleFit:
    """The D-step: fit the D-scales (and with D-G-K the G-scales) and scale the plant.

    Attributes
    ----------
    order : int
        Largest fit order (pole/zero pairs); with ``auto_order`` False, every fit's order.
    auto_order : bool
        Choose each block's order (:func:`fit_dscales`), and check the fits off the grid.
    tol : float
        How close to the unfitted mu bound the fitted scalings keep the scaled bound.
    method : {"lsq", "magfit"}
        The D-fit (see :class:`DksynOptions`'s ``d_fit``).
    exact_jac : bool
        Analytic Jacobian of the least-squares fit (False: finite differences).
    check : bool
        With ``auto_order``, check the fits off the grid and redo them where the scaled loop's
        norm exceeds the level the grid promised.
    g_order : int
        Largest order of a real block's G-scaling (D-G-K).
    """

    order: int = 5
    auto_order: bool = True
    tol: float = 0.02
    method: str = "lsq"
    exact_jac: bool = True
    check: bool = True
    g_order: int = 2


@dataclass(frozen=True)
class Plateau:
    """When to stop: after ``max_iter`` K-steps beyond the first, or when the last ``window``
    K-steps together improved the best peak mu by less than the fraction ``tol``.

    Attributes
    ----------
    max_iter : int
        At most this many K-steps after the first.
    tol : float
        The relative improvement over ``window`` K-steps below which the iteration stops.
    window : int
        How many K-steps the improvement is measured over.
    """

    max_iter: int = 10
    tol: float = 0.005
    window: int = 3

    def done(self, it: int, peaks) -> bool:
        """Whether K-step ``it`` (0-based), with ``peaks`` the peak mu of every K-step so far, ends it."""
        bests = np.minimum.accumulate(peaks)
        return bool((it >= self.window and bests[-1] > bests[-1 - self.window] * (1 - self.tol))
                    or it == self.max_iter)


@dataclass(frozen=True)
class _Problem:
    """What every step of one iteration shares: the plant P, its channels and the
    robust-performance structure ``blk_an`` (MATLAB rows) of the mu-steps."""

    P: ct.StateSpace
    ch: Channels
    blk_an: np.ndarray


@dataclass
class _State:
    """What one K-step hands the next."""

    Pk: ct.StateSpace
    omega: np.ndarray | None
    g_old: float | None = None
    gain: float = 1.0
    pending: object = None         # the next K-step, when the gain search ran it
    fits: list = field(default_factory=list)
    orders: list = field(default_factory=list)
    rows: list = field(default_factory=list)
    best: tuple | None = None      # (K, peak mu, its MuResult, its fits, its 1-based iteration)


@dataclass(frozen=True)
class DksynOptions:
    """The settings of :func:`dksyn` (in the manner of MATLAB's ``musynOptions``): the
    iteration's, which :meth:`DKIteration.from_settings` turns into strategies, and the run's
    (``perf_block``, ``progress``, ``verbose``: :attr:`run`, for
    :meth:`DKIteration.synthesize`).  Every field is also a keyword of :func:`dksyn`.

    Attributes
    ----------
    max_iter : int
        At most this many K-steps after the first.
    fit_order : int
        Largest order of a fitted D-scale (pole/zero pairs); with ``auto_order`` False, the
        order of every fit.
    tol, window : float, int
        Stop when the last ``window`` K-steps together improved the best peak mu by less than
        the fraction ``tol`` (D-K improves slowly but steadily near its end: on the
        distillation column about 0.4% a step, so a one-step 1% rule stops it early).
    auto_order : bool
        Choose each block's fit order (see :func:`fit_dscales`).
    fit_tol : float
        How close to the unfitted mu bound the fitted scalings must keep the scaled bound.
    mixed : bool
        Mixed-mu synthesis (D-G-K, MATLAB's ``MixedMU``): real blocks stay real.  The mu-step
        is the mixed (D-G) bound, the D-step also fits a G-scaling of each real block (order
        up to ``g_order``), and the K-step uses the scaled plant of :func:`dg_step`.  The
        peak mu in the table and in the result is then the mixed-mu upper bound.
    g_order : int
        Largest order of a real block's fitted G-scaling with ``mixed`` (raised from 0 as the
        D-scales' orders are); unused without ``mixed``.
    lower : bool
        Also compute mu lower bounds near the peak for the table (off by default: on the
        distillation column they took three quarters of the time).
    verify : bool
        Check each step: the K-step's gamma against its closed loop (``hinfsyn(verify=True)``),
        the D-fits with their exact Jacobian and off the grid, and the gain search.  False is
        the iteration that designed ``K_2d.npz`` and ``K_3d.npz`` (it reproduces them):
        D-fits with a finite-difference Jacobian (:func:`dexlib.robust.dscale.fit_magnitude`),
        no off-grid check, SB10AD's gamma on trust, no gain search.
    gain_search : bool
        Before each K-step after the first, give the fitted D-scales the common gain that
        minimizes that K-step's gamma (:func:`search_gain`, at most 12 more syntheses a step;
        the history's ``d_gain``).  D-K only: off with ``mixed`` and with ``verify=False``.  False
        is the classical iteration (the mu toolbox's, S&P's Table 8.2).
    d_fit : {"lsq", "magfit"}
        How the D-scales are fitted: least squares in log magnitude, weighted by mu relative to
        its peak (:func:`dexlib.robust.dscale.fit_magnitude`), or the mu toolbox's unweighted
        Chebyshev LP (:func:`dexlib.robust.dscale.fit_magnitude_lp`, what S&P's Table 8.2 was
        computed with).  D-K only (D-G-K fits by least squares).
    perf_block : bool, optional
        Whether ``blk`` ends with the performance block (None: the sizes tell, see
        :func:`split_blk`).
    progress, verbose : bool
        Show a tqdm bar; print the iteration table as musyn does.
    run : DKRunOptions
        The run's fields (``perf_block``, ``progress``, ``verbose``) as
        :meth:`DKIteration.synthesize` takes them.

    Raises
    ------
    ValueError
        For a setting out of range: ``max_iter`` < 0, ``fit_order`` < 0, ``window`` < 1,
        ``g_order`` < 0, ``tol`` < 0 or not finite, ``d_fit`` unknown.

    Examples
    --------
    >>> DksynOptions(max_iter=2).run
    DKRunOptions(perf_block=None, progress=True, verbose=True)
    >>> DksynOptions(window=0)
    Traceback (most recent call last):
    ...
    ValueError: dksyn: window must be an integer >= 1, got 0
    """

    max_iter: int = 10
    fit_order: int = 5
    tol: float = 0.005
    window: int = 3
    auto_order: bool = True
    fit_tol: float = 0.02
    mixed: bool = False
    g_order: int = 2
    lower: bool = False
    verify: bool = True
    gain_search: bool = True
    d_fit: str = "lsq"
    perf_block: bool | None = None
    progress: bool = True
    verbose: bool = True

    def __post_init__(self):
        for name, lo in (("max_iter", 0), ("fit_order", 0), ("window", 1), ("g_order", 0)):
            require_count("dksyn", name, getattr(self, name), lo)
        if not (np.isfinite(self.tol) and self.tol >= 0):
            raise ValueError(f"dksyn: tol must be a non-negative number, got {self.tol!r}")
        if self.d_fit not in D_FITS:
            raise ValueError(f"dksyn: d_fit must be one of {D_FITS}, got {self.d_fit!r}")

    @property
    def run(self) -> DKRunOptions:
        """The run's fields, for :meth:`DKIteration.synthesize`."""
        return DKRunOptions(self.perf_block, self.progress, self.verbose)


@dataclass(frozen=True)
class DKRunOptions:
    """How :meth:`DKIteration.synthesize` reads ``blk`` and reports; every field is also a
    keyword of it.

    Attributes
    ----------
    perf_block : bool, optional
        Whether ``blk`` ends with the performance block (None: the sizes tell, see
        :func:`split_blk`).
    progress, verbose : bool
        Show a tqdm bar; print the iteration table as musyn does.
    """

    perf_block: bool | None = None
    progress: bool = True
    verbose: bool = True


@dataclass(frozen=True)
class DKIteration:
    """D-K (or D-G-K) iteration as strategies, in the way of dkpy's ``DkIteration``: the
    K-step, the mu-step, the D-fit and the stopping rule are passed in.  :func:`dksyn` builds
    one from its settings (:meth:`from_settings`) and runs :meth:`synthesize`.

    Attributes
    ----------
    controller_synthesis : HinfKStep
        The K-step.
    structured_singular_value : MuStep
        The mu-step.
    d_scale_fit : DScaleFit
        The D-step and its order policy.
    stopping : Plateau
        When to stop.
    mixed : bool
        D-G-K (real blocks stay real, see :class:`DksynOptions`).
    gain_search : bool
        The common D gain before each K-step after the first (:func:`search_gain`; D-K only,
        ignored with ``mixed``).

    Examples
    --------
    >>> from dexlib.robust.examples import distillation_column
    >>> it = DKIteration(stopping=Plateau(max_iter=1), d_scale_fit=DScaleFit(order=2, auto_order=False))
    >>> r = it.synthesize(distillation_column(), 2, 2, [[1, 0], [1, 0]], omega=np.logspace(-3, 3, 41),
    ...                   progress=False, verbose=False)
    >>> r.history["mu_upper"].round(3).tolist()
    [1.179, 1.039]
    """

    controller_synthesis: HinfKStep = HinfKStep()
    structured_singular_value: MuStep = MuStep()
    d_scale_fit: DScaleFit = DScaleFit()
    stopping: Plateau = Plateau()
    mixed: bool = False
    gain_search: bool = True

    @classmethod
    def from_settings(cls, options: DksynOptions | None = None, **overrides) -> DKIteration:
        """The iteration of :func:`dksyn`'s settings.

        Parameters
        ----------
        options : DksynOptions, optional
            The settings (None: the defaults); its run fields (``perf_block``, ``progress``,
            ``verbose``) are :meth:`synthesize`'s, not the iteration's, and are not read here.
        **overrides
            Any field of :class:`DksynOptions`, by keyword (``from_settings(max_iter=4)``).

        Returns
        -------
        DKIteration
            ``verify=False`` gives the K-step and D-fit of the saved designs: SB10AD's gamma on
            trust, finite-difference fits, no off-grid check, no gain search.

        Raises
        ------
        TypeError
            For a keyword that is not a field of :class:`DksynOptions`.
        ValueError
            For a setting out of range (:class:`DksynOptions`).
        """
        s = resolve_options(DksynOptions, options, overrides, "DKIteration.from_settings")
        return cls(HinfKStep(verify=s.verify), MuStep(lower=s.lower),
                   DScaleFit(s.fit_order, s.auto_order, s.fit_tol, s.d_fit, exact_jac=s.verify, check=s.verify,
                             g_order=s.g_order),
                   Plateau(s.max_iter, s.tol, s.window), s.mixed, s.gain_search and s.verify and not s.mixed)

    def synthesize(self, P, nmeas: int, ncon: int, blk=None, omega=None, *, options: DKRunOptions | None = None,
                   **overrides) -> DKResult:
        """Run the iteration on the generalized plant P.

        Parameters
        ----------
        P : control.StateSpace, or an :class:`~dexlib.robust.uncertain.UncertainSystem`
            The generalized plant (see :func:`dksyn`).
        nmeas, ncon : int
            Sizes of y and u.
        blk : array-like, optional
            Uncertainty structure (see :func:`dksyn`).
        omega : array, optional
            Frequency grid of the mu-step, rad/s (default: chosen from the first closed loop).
        options : DKRunOptions, optional
            How ``blk`` is read and the run reports (None: the defaults), by keyword only.
        **overrides
            Any field of :class:`DKRunOptions` (``perf_block``, ``progress``, ``verbose``), by
            keyword.

        Returns
        -------
        DKResult
            The controller with the smallest peak mu over the K-steps.
        """
        run = resolve_options(DKRunOptions, options, overrides, "DKIteration.synthesize")
        P, blk = _plant_and_blk(P, blk)
        ch = Channels.of(P, blk, nmeas, ncon, run.perf_block)
        pb = _Problem(P, ch, analysis_blk(ch.unc, ch.nd, ch.ne, self.mixed))
        st = _State(P, None if omega is None else np.asarray(omega, float), orders=[0] * len(ch.unc))
        try:
            bar = tqdm(total=self.stopping.max_iter + 1, desc="D-K iteration", disable=not run.progress)
        except ImportError:  # pragma: no cover
            bar = None
        for it in range(self.stopping.max_iter + 1):
            K, CL, mu = self._k_and_mu_step(pb, st, it)
            if run.verbose:
                _print_row(st.rows, it, self.structured_singular_value.lower)
            if bar is not None:
                bar.update(1)
            if self.stopping.done(it, [r["mu_upper"] for r in st.rows]):
                break
            self._d_step(pb, K, CL, mu, st)
        if bar is not None:
            bar.close()
        K, mu_peak, mu, used, best_it = st.best
        hist = pd.DataFrame(st.rows)
        hist["best"] = hist["iteration"] == best_it
        if run.verbose:
            tqdm.write(f"best controller: iteration {best_it}, peak mu {mu_peak:.4g}")
        return DKResult(K=K, mu_peak=mu_peak, history=hist, omega=st.omega, mu_upper=mu.upper,
                        dscales=mu.dscales, fits=used, best_iteration=best_it, CL=lft_lower(P, K, nmeas, ncon))

    def _k_and_mu_step(self, pb: _Problem, st: _State, it: int):
        """K-step ``it`` (or the one the gain search ran), its mu-step, and its history row."""
        P, nmeas, ncon, blk_an = pb.P, pb.ch.nmeas, pb.ch.ncon, pb.blk_an
        syn = st.pending if st.pending is not None else self.controller_synthesis(st.Pk, nmeas, ncon, st.g_old)
        st.pending = None
        K = syn.K
        CL = lft_lower(P, K, nmeas, ncon)
        if np.linalg.eigvals(CL.A).real.max() >= 0:
            raise RuntimeError(f"D-K iteration {it}: the controller does not stabilize the unscaled plant")
        if st.omega is None:
            st.omega = loop_omega(CL, blk_an)
        mu = self.structured_singular_value(CL, blk_an, st.omega)
        if st.best is None or mu.peak_upper < st.best[1]:
            st.best = (K, mu.peak_upper, mu, list(st.fits), it + 1)
        st.rows.append(dict(iteration=it + 1, gamma=syn.gamma, mu_upper=mu.peak_upper,
                            mu_lower=mu.peak_lower if self.structured_singular_value.lower else np.nan,
                            fit_order=",".join(str(o) for o in st.orders) if it else "0",
                            K_order=K.nstates, d_gain=st.gain))
        return K, CL, mu

    def _d_step(self, pb: _Problem, K, CL, mu, st: _State) -> None:
        """The D-step after ``K`` (``CL`` its closed loop, ``mu`` its mu-step): fit, check the
        fits off the grid, then the gain search."""
        P, ch, blk_an = pb.P, pb.ch, pb.blk_an
        nmeas, ncon = ch.nmeas, ch.ncon
        f = self.d_scale_fit
        # with chosen fit orders the fits are also checked off the grid: the scaled loop of the
        # current K must keep its H-infinity norm near the level the grid promised, and where
        # it does not, that frequency joins the grid and the fit is redone
        for attempt in range(4):
            if self.mixed:
                st.Pk, st.orders, _ = dg_step(P, CL, st.omega, ch, mu.peak_upper, f)
                st.fits, level = [], 1.0
            else:
                st.Pk, st.fits, st.orders = d_step(P, CL, st.omega, mu, ch, f)
                level = mu.peak_upper
            if not (f.check and f.auto_order):
                break
            st.g_old, w_old = hinfnorm(lft_lower(st.Pk, K, nmeas, ncon), unstable="inf")
            if attempt == 3 or st.g_old <= level * (1 + f.tol):
                break
            om = st.omega
            w_new = w_old if 0 < w_old < 1e3 * om.max() else (10 * om.max() if w_old > 0 else om[1] / 10)
            mu = _with_frequency(mu, self.structured_singular_value.at(CL, blk_an, w_new))
            st.omega = mu.omega
        if self.gain_search and not self.mixed:
            one = hinfsyn(st.Pk, nmeas, ncon, gamma_known=st.g_old)   # the K-step without the search
            st.gain, st.pending, st.Pk, st.fits = search_gain(P, st.fits, ch, syn_one=one)


def _plant_and_blk(P, blk):
    """P as a StateSpace and its block structure (an uncertain P brings its own)."""
    if isinstance(P, (UncertainSystem, UncertainTF)):
        if blk is not None:
            raise ValueError("dksyn: an uncertain P carries its block structure; do not pass blk")
        P, blk, _ = lftdata(P)
    if blk is None:
        raise ValueError("dksyn: give the block structure blk (or an uncertain P, which carries it)")
    return as_statespace(P, "dksyn"), blk


def _print_row(rows, it: int, lower: bool) -> None:
    """One line of the iteration table as musyn prints it (beside tqdm's bar, not over it)."""
    r = rows[-1]
    if it == 0:
        tqdm.write(f"{'Iter':>4} {'gamma':>10} {'peak mu (upper)':>16} {'peak mu (lower)':>16} "
                   f"{'D-fit order':>11} {'K order':>7}")
    lo = f"{r['mu_lower']:16.4g}" if lower else f"{'-':>16}"
    tqdm.write(f"{r['iteration']:4d} {r['gamma']:10.4g} {r['mu_upper']:16.4g} {lo} "
               f"{r['fit_order']:>11} {r['K_order']:7d}")


def dksyn(P: ct.StateSpace, nmeas: int, ncon: int, blk=None, omega=None, *, options: DksynOptions | None = None,
          **overrides) -> DKResult:
    """D-K iteration on the generalized plant P.

    Parameters
    ----------
    P : control.StateSpace, or an :class:`~dexlib.robust.uncertain.UncertainSystem`
        Inputs [w, d, u], outputs [z, e, y]; w, z the uncertainty channels of ``blk``.  An
        uncertain P (inputs [d, u], outputs [e, y]) brings its own w, z and ``blk``
        (:func:`~dexlib.robust.uncertain.lftdata`).
    nmeas, ncon : int
        Sizes of y and u.
    blk : array-like, optional
        Uncertainty structure (MATLAB rows); the performance block is added as a full block.
        A ``blk`` that already ends with the performance block is accepted too.  Needed for a
        certain P; None (the default) for an uncertain one, which carries it.
    omega : array, optional
        Frequency grid of the mu-step, rad/s (default: chosen from the first closed loop,
        :func:`loop_omega`).
    options : DksynOptions, optional
        The iteration's settings and the run's (None: the defaults), by keyword only (``blk``
        and ``omega`` are optional, so a record in their place would be read as one of them);
        :meth:`DKIteration.from_settings` turns them into strategies, and ``perf_block``,
        ``progress`` and ``verbose`` go to :meth:`DKIteration.synthesize`.
    **overrides
        Any field of :class:`DksynOptions`, by keyword (``max_iter=2``, ``mixed=True``,
        ``progress=False``, ...).

    Returns
    -------
    DKResult
        The controller with the smallest peak mu over the K-steps, that peak, and the
        iteration table.

    Raises
    ------
    TypeError
        For a keyword that is not a field of :class:`DksynOptions`, or ``options`` of another
        type.
    ValueError
        When ``blk`` is missing (or given beside an uncertain P), does not fit P's sizes or
        is ambiguous, or a setting is out of range (``max_iter`` < 0, ``fit_order`` < 0,
        ``window`` < 1, ``g_order`` < 0, ``tol`` < 0, ``d_fit`` unknown).
    AssumptionError, RuntimeError
        From the H-infinity steps (see :func:`dexlib.robust.hinf.hinfsyn`).
    RuntimeError
        Also when a K-step's controller does not stabilize the unscaled plant, a D-scale has
        no fit of the chosen order, or no gain of the search gives an admissible controller.

    Examples
    --------
    Skogestad & Postlethwaite's distillation column (Table 8.2), one D-step with 2nd-order fits:

    >>> from dexlib.robust.examples import distillation_column
    >>> r = dksyn(distillation_column(), 2, 2, [[1, 0], [1, 0]], omega=np.logspace(-3, 3, 41), max_iter=1,
    ...           fit_order=2, auto_order=False, progress=False, verbose=False)
    >>> r.history["mu_upper"].round(3).tolist(), r.best_iteration, round(float(r.history["d_gain"].iloc[1]), 2)
    ([1.179, 1.039], 2, 0.95)

    The classical iteration (no gain search) on the same fits:

    >>> r = dksyn(distillation_column(), 2, 2, [[1, 0], [1, 0]], omega=np.logspace(-3, 3, 41), max_iter=1,
    ...           fit_order=2, auto_order=False, progress=False, verbose=False, gain_search=False)
    >>> r.history["mu_upper"].round(3).tolist()
    [1.179, 1.058]
    """
    opts = resolve_options(DksynOptions, options, overrides, "dksyn")
    return DKIteration.from_settings(opts).synthesize(P, nmeas, ncon, blk, omega, options=opts.run)


@dataclass(frozen=True)
class RpTableOptions:
    """The settings of :func:`rp_table`; every field is also a keyword of it.

    Attributes
    ----------
    omega : array, optional
        Frequency grid, rad/s (default, for each closed loop: 0 and 199 log-spaced points
        from two decades below its slowest pole to two decades above its fastest).
    certify : bool
        Add the column ``"RP mixed mu, certified <="``: the mixed-mu level proven over all
        frequencies, NaN where the certificate's count budget ended it.
    timeout : float, optional
        Hang guard in seconds for each controller's certificate (None: none); past it
        :class:`dexlib.robust.budget.ComputationTimeout` is raised.
    perf_block : bool, optional
        Whether ``blk`` ends with the performance block (None: the sizes tell).
    """

    omega: np.ndarray | None = None
    certify: bool = False
    timeout: float | None = None
    perf_block: bool | None = None


def rp_table(P: ct.StateSpace, controllers: dict, nmeas: int, ncon: int, blk,
             *, options: RpTableOptions | None = None, **overrides) -> pd.DataFrame:
    """Robust performance of several controllers of one generalized plant, side by side: peak
    mu of F_l(P, K) with the real blocks relaxed to complex (what D-K minimizes) and as they
    are (mixed mu, what D-G-K minimizes: upper and lower bound on the grid), and with
    ``certify`` the mixed-mu level proven over the whole frequency axis
    (:func:`dexlib.robust.certify.certified_upper`; NaN where its count budget ended it;
    ``timeout`` is a hang guard that raises; ``perf_block`` as in :class:`DksynOptions`).

    Parameters
    ----------
    P : control.StateSpace
        The generalized plant: inputs [w, d, u], outputs [z, e, y] (as in :func:`dksyn`).
    controllers : dict of str to control.StateSpace
        The controllers (inputs y, outputs u) by name; the table's rows in this order.
    nmeas, ncon : int
        Sizes of y and u.
    blk : array-like
        Uncertainty structure (MATLAB rows), with or without the performance block last (see
        :func:`split_blk`).
    options : RpTableOptions, optional
        The grid, the certificate and how ``blk`` is read (None: the defaults).
    **overrides
        Any field of :class:`RpTableOptions` (``omega``, ``certify``, ``timeout``,
        ``perf_block``), by keyword.

    Returns
    -------
    pandas.DataFrame
        One row per controller: ``"controller"``, ``"RP mu, complex"`` (peak upper bound),
        ``"RP mixed mu, upper"``, ``"RP mixed mu, lower"``, with ``certify``
        ``"RP mixed mu, certified <="``, and ``"K order"``.

    Raises
    ------
    TypeError
        For a keyword that is not a field of :class:`RpTableOptions`.
    ValueError
        When ``blk`` does not fit P's sizes or is ambiguous (:func:`split_blk`), or a closed
        loop is ill-posed or unstable (:func:`dexlib.robust.mu.mussv`).
    dexlib.robust.budget.ComputationTimeout
        When ``timeout`` runs out.

    Examples
    --------
    The distillation column's first H-infinity controller (S&P, Table 8.2: peak mu 1.18),
    on a coarse grid:

    >>> import numpy as np
    >>> from dexlib.robust.examples import distillation_column
    >>> P = distillation_column()
    >>> t = rp_table(P, {"H-infinity": hinfsyn(P, 2, 2).K}, 2, 2, [[1, 0], [1, 0]], omega=np.logspace(-2, 1, 13))
    >>> row = t.iloc[0]
    >>> row["controller"], round(float(row["RP mu, complex"]), 2), round(float(row["RP mixed mu, upper"]), 2), int(row["K order"])
    ('H-infinity', 1.18, 1.18, 6)
    """
    opts = resolve_options(RpTableOptions, options, overrides, "rp_table")
    ch = Channels.of(P, blk, nmeas, ncon, opts.perf_block)
    unc, nd, ne = ch.unc, ch.nd, ch.ne
    rows_c, rows_m = analysis_blk(unc, nd, ne), analysis_blk(unc, nd, ne, mixed=True)
    out = []
    for name, K in controllers.items():
        CL = lft_lower(P, K, nmeas, ncon)
        om = default_omega(CL, 200) if opts.omega is None else np.asarray(opts.omega, float)
        mc = mussv(CL, rows_c, om, refine=False, lower=False)
        mm = mussv(CL, rows_m, om, refine=False)
        row = {"controller": name, "RP mu, complex": mc.peak_upper, "RP mixed mu, upper": mm.peak_upper,
               "RP mixed mu, lower": mm.peak_lower}
        if opts.certify:
            cov = certified_upper(CL, rows_m, beta0=mm.peak_upper, timeout=opts.timeout)
            row["RP mixed mu, certified <="] = cov.beta if cov.certified else np.nan
        row["K order"] = K.nstates
        out.append(row)
    return pd.DataFrame(out)


musyn = dksyn
