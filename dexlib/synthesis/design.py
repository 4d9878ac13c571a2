"""The paper's robust controller (Sec. IV-A, VI-C): P_general for a hand's LFT model, D-K
iteration, model reduction, the robust stability margin with real mu, and a brute-force check
of robust stability over the uncertainty box.  Glue between :mod:`dexlib.synthesis.plant` and
:mod:`dexlib.robust` (which knows nothing of hands)."""
from __future__ import annotations

import os
from dataclasses import dataclass, replace
from functools import cached_property
from itertools import product
from pathlib import Path

import control as ct
import numpy as np
import pandas as pd

from dexlib.io.artifacts import DATA, must_compute
from dexlib.model.lft import Plant, close_upper
from dexlib.robust import (
    DKResult,
    Reduction,
    RobstabResult,
    balred,
    dksyn,
    freqresp,
    hinfnorm,
    hinfsyn,
    load_controller,
    resolve_options,
    robstab,
    rp_table,
    save_controller,
    spectral_abscissa,
)
from dexlib.robust.blocks import parse_blk
from dexlib.robust.io import Sizes
from dexlib.robust.lti import discretize
from dexlib.robust.mu import default_omega

from . import plant as pl
from .weights import PAPER_WEIGHTS, from_spec

#: Slow modes (the 2.5e-3 rad/s poles of W_perf) are kept whole in the reduction, with the
#: unstable ones: balancing them beside 1e4 rad/s modes is numerically meaningless.
SLOW = 1e-2


@dataclass
class RobustDesign:
    """What :func:`design` returns: P_general, the D-K iteration, the full and the reduced
    controller and their certified margins.

    Attributes
    ----------
    P : control.StateSpace
        The generalized plant designed on (its performance outputs scaled by ``perf_scale``).
    sizes : dexlib.robust.io.Sizes
        Its channel sizes.
    blk : numpy.ndarray
        The uncertainty structure (MATLAB rows).
    dk : dexlib.robust.DKResult
        The D-K iteration.
    K_full : control.StateSpace
        The full-order controller of the D-K iteration.
    K : control.StateSpace
        The reduced controller (``K_full`` when it was not reduced).
    reduction : dexlib.robust.Reduction or None
        The balanced truncation (None: not reduced).
    margin_full : dexlib.robust.RobstabResult
        The robust stability margin of ``K_full`` (only its upper bound, uncertified, when
        :func:`design` ran with ``certify_full`` False and reduced the controller).
    margin : dexlib.robust.RobstabResult
        The margin of the reduced controller.
    reduction_error : float
        Max over frequency of ||K - K_r|| / ||K|| (0 when not reduced).
    perf_scale : float
        Factor on the performance outputs of P (1 / floor when normalized).
    """

    P: ct.StateSpace
    sizes: Sizes
    blk: np.ndarray
    dk: DKResult
    K_full: ct.StateSpace
    K: ct.StateSpace               #: the reduced controller
    reduction: Reduction | None
    margin_full: RobstabResult
    margin: RobstabResult          #: of the reduced controller
    reduction_error: float         #: max over frequency of ||K - K_r|| / ||K||
    perf_scale: float = 1.0        #: factor on the performance outputs of P (1 / floor when normalized)


def uncertainty_loop(P, K, sizes) -> ct.StateSpace:
    """M = the closed loop seen by Delta (w -> z) of F_l(P, K); ``sizes`` a :class:`Sizes`
    or a mapping of them (a loaded controller file).

    Parameters
    ----------
    P : control.StateSpace
        A generalized plant: inputs [w, d, u], outputs [z, e, y].
    K : control.StateSpace
        The controller: inputs y, outputs u.
    sizes : dexlib.robust.io.Sizes or mapping
        P's channel sizes.

    Returns
    -------
    control.StateSpace
        M, nz x nw.
    """
    sizes = Sizes.of(sizes)
    CL = pl.lft_lower(P, K, sizes.ny, sizes.nu)
    return CL[: sizes.nz, : sizes.nw]


def reduce_controller(P: ct.StateSpace, K: ct.StateSpace, order: int, sizes: Sizes):
    """Balanced truncation of K to ``order`` states (slow and unstable modes kept whole),
    checked against the full K: returns (Reduction, largest relative change of K(j w) over
    1e-4..1e6 rad/s, whether the reduced K still stabilizes the nominal loop).

    Parameters
    ----------
    P : control.StateSpace
        The generalized plant K was designed on.
    K : control.StateSpace
        The controller.
    order : int
        The reduced order.
    sizes : dexlib.robust.io.Sizes
        P's channel sizes.

    Returns
    -------
    reduction : dexlib.robust.Reduction
        The reduced controller (``reduction.K``) and its Hankel singular values.
    change : float
        The largest relative change of K(j w).
    stable : bool
        Whether the reduced K stabilizes the nominal loop F_l(P, K_r).
    """
    red = balred(K, order, stab_tol=SLOW)
    om = np.logspace(-4, 6, 400)
    Hf, Hr = freqresp(K, om), freqresp(red.K, om)
    change = float((np.linalg.norm(Hf - Hr, axis=(1, 2)) / np.linalg.norm(Hf, axis=(1, 2))).max())
    CL = pl.lft_lower(P, red.K, sizes.ny, sizes.nu)
    return red, change, bool(np.linalg.eigvals(CL.A).real.max() < 0)


def nominal_floor(P: ct.StateSpace) -> float:
    """The optimal nominal H-infinity norm of P_general (Delta = 0): the best performance any
    controller reaches.  With the paper's weights it is 16.28, set by the noise path at
    infinite frequency.

    Parameters
    ----------
    P : control.StateSpace
        A P_general (:func:`dexlib.synthesis.plant.generalized_plant`), unscaled.

    Returns
    -------
    float
        The optimal gamma of the nominal H-infinity problem.
    """
    s = pl.sizes(P)
    # SB10AD's gamma, as the stored designs were normalized with (the central controller's
    # own norm is within its 1e-3 bisection tolerance of it)
    return hinfsyn(pl.nominal(P), s.ny, s.nu, verify=False).gamma


def scale_performance(P: ct.StateSpace, alpha: float) -> ct.StateSpace:
    """P_general with its performance outputs (w_perf, w_u) multiplied by ``alpha``.

    Parameters
    ----------
    P : control.StateSpace
        A P_general with its signals named.
    alpha : float
        The factor.

    Returns
    -------
    control.StateSpace
        The scaled P_general, with P's signal names.
    """
    s = pl.sizes(P)
    S = np.ones(P.noutputs)
    S[s.nz: s.nz + s.ne] = alpha
    return ct.ss(P.A, P.B, S[:, None] * np.asarray(P.C), S[:, None] * np.asarray(P.D),
                 inputs=P.input_labels, outputs=P.output_labels)


@dataclass(frozen=True)
class DesignOptions:
    """The settings of :func:`design`; each is also a keyword of it.

    Attributes
    ----------
    order : int or None
        The reduced controller's order (None: keep the full controller).
    fit_order : int
        The order of every fitted D-scale.
    max_iter : int
        Most D-K iterations.
    progress, verbose : bool
        Passed to :func:`dexlib.robust.dksyn`.
    weights : dict, optional
        As :func:`dexlib.synthesis.plant.generalized_plant` (the paper's table by default).
    normalize : bool
        Divide the performance outputs by :func:`nominal_floor` first.
    certify_full : bool
        Certify the full-order controller's margin too, when it is reduced after.
    timeout : float, optional
        The hang guard of :func:`dexlib.robust.robstab`, s.
    iteration : DKFixedOptions
        ``fit_order``, ``max_iter``, ``progress`` and ``verbose``, for :func:`dk_fixed`.
    """

    order: int | None = 29
    fit_order: int = 2
    max_iter: int = 4
    progress: bool = True
    verbose: bool = True
    weights: dict | None = None
    normalize: bool = True
    certify_full: bool = True
    timeout: float | None = None

    @property
    def iteration(self) -> DKFixedOptions:
        """The D-K iteration's settings, as :func:`dk_fixed` takes them."""
        return DKFixedOptions(self.fit_order, self.max_iter, self.progress, self.verbose)


@dataclass(frozen=True)
class DKFixedOptions:
    """The settings of :func:`dk_fixed`, quiet by default; each is also a keyword of it.

    Attributes
    ----------
    fit_order : int
        The order of every fitted D-scale.
    max_iter : int
        Most D-K iterations.
    progress, verbose : bool
        Passed to :func:`dexlib.robust.dksyn` (a bar; the iteration table).
    """

    fit_order: int = 2
    max_iter: int = 4
    progress: bool = False
    verbose: bool = False


def dk_fixed(P: ct.StateSpace, blk, *, lower: bool = False, options: DKFixedOptions | None = None,
             **overrides):
    """D-K iteration with K_2d's fixed settings on a generalized plant P (:func:`design`'s
    iteration, without the reduction and the certificates).

    The paper's design as it was tuned: a fixed fit order on the grid from P's poles (K_2d.npz,
    and every closed-loop number downstream, come from it); dksyn's own defaults choose the
    grid and the fit orders themselves (compared in notebook 03).

    Parameters
    ----------
    P : control.StateSpace
        A P_general (scaled or not).
    blk : array_like
        The uncertainty structure (MATLAB rows).
    lower : bool
        Also compute mu lower bounds near the peak, for the table.
    options : DKFixedOptions, optional
        The fit order, the iteration count and the output (quiet by default).
    **overrides
        Any field of :class:`DKFixedOptions`, by keyword.

    Returns
    -------
    dexlib.robust.DKResult
        The best controller, its peak mu and the iteration table.
    """
    opts = resolve_options(DKFixedOptions, options, overrides, "dk_fixed")
    s = pl.sizes(P)
    return dksyn(P, s.ny, s.nu, np.asarray(blk), omega=default_omega(P, 120), max_iter=opts.max_iter,
                 fit_order=opts.fit_order, auto_order=False, tol=0.005, window=1, lower=lower, verify=False,
                 progress=opts.progress, verbose=opts.verbose)


def design(plant: Plant, *, options: DesignOptions | None = None, **overrides) -> RobustDesign:
    """D-K iteration on P_general (Fig. 2) for the LFT model ``plant`` (Eq. 15), then
    balanced truncation to ``order`` states (None: keep the full controller).

    Eq. (17) asks for ||D F_l D^-1|| < 1, but with the paper's weights no controller gets the
    nominal norm below :func:`nominal_floor` (16.28): the D-K objective is then flat in the
    uncertainty channels and the iteration has no reason to make the loop robust.  With
    ``normalize`` the performance outputs are divided by that floor first, so that robust
    performance mu = 1 means "the best nominal performance, held for every Delta", and the
    iteration trades performance for robustness.  ``normalize=False`` uses the weights as
    printed.

    The margins are certified (:func:`dexlib.robust.robstab` at its count budgets;
    ``timeout`` is only its hang guard); with ``certify_full`` False the full-order controller's margin, when it is reduced
    after, gets only its upper bound (lower 0, ``certified`` False): the 3D full-order loop
    takes minutes to certify, and the reduced controller is the one used.

    Parameters
    ----------
    plant : Plant
        Eq. (15) (:func:`dexlib.model.lft.uncertain_plant` or ``load_plant``).
    options : DesignOptions, optional
        The settings (the paper's design by default).
    **overrides
        Any field of :class:`DesignOptions`, by keyword (``order=None``, ``normalize=False``,
        ...).

    Returns
    -------
    RobustDesign
        The design, its controllers and their margins.

    Raises
    ------
    RuntimeError
        When the reduced controller no longer stabilizes the nominal loop (choose a larger
        order).
    """
    o = resolve_options(DesignOptions, options, overrides, "design")
    order, timeout = o.order, o.timeout
    P = pl.generalized_plant(plant, o.weights)
    alpha = 1.0 / nominal_floor(P) if o.normalize else 1.0
    if o.normalize:
        P = scale_performance(P, alpha)
    s = pl.sizes(P)
    blk = np.asarray(plant.blk)
    res = dk_fixed(P, blk, lower=True, options=o.iteration)
    m_full = robstab(uncertainty_loop(P, res.K, s), blk, timeout=timeout,
                     certify=o.certify_full or order is None or order >= res.K.nstates)
    red, K = None, res.K
    err = 0.0
    if order is not None and order < res.K.nstates:
        red, err, stable = reduce_controller(P, res.K, order, s)
        K = red.K
        if not stable:
            raise RuntimeError(f"the controller reduced to {order} states does not stabilize the "
                               f"nominal loop: choose a larger order")
    m_red = robstab(uncertainty_loop(P, K, s), blk, timeout=timeout) if red is not None else m_full
    return RobustDesign(P, s, blk, res, res.K, K, red, m_full, m_red, err, alpha)


def nominal_performance(d: RobustDesign, K: ct.StateSpace | None = None) -> float:
    """H-infinity norm of the nominal closed loop d -> e with the paper's weights (undoing the
    normalization), for the reduced controller (or ``K``).

    Parameters
    ----------
    d : RobustDesign
        The design (its P and ``perf_scale``).
    K : control.StateSpace, optional
        The controller (the design's reduced ``K`` by default).

    Returns
    -------
    float
        The norm (inf when the loop is unstable).
    """
    s = d.sizes
    CL = pl.lft_lower(d.P, d.K if K is None else K, s.ny, s.nu)
    return hinfnorm(CL[s.nz:, s.nw:], unstable="inf")[0] / d.perf_scale


def synthesis_table(d: RobustDesign, controllers: dict, timeout: float | None = None) -> pd.DataFrame:
    """Controllers of the design's P_general side by side: robust performance (complex and
    mixed mu, :func:`dexlib.robust.rp_table`), the certified real-mu stability margin, the
    nominal performance with the paper's weights, and the order.

    Parameters
    ----------
    d : RobustDesign
        The design whose P_general the controllers are compared on.
    controllers : dict
        Name -> controller (control.StateSpace, inputs e, outputs u).
    timeout : float, optional
        The hang guard of :func:`dexlib.robust.robstab`, s.

    Returns
    -------
    pandas.DataFrame
        One row per controller: the columns of :func:`dexlib.robust.rp_table`, with
        ``"certified margin"``, ``"nominal perf."``, ``"margin lower"`` (NaN when not
        certified) and ``"margin upper"``.
    """
    s = d.sizes
    tab = rp_table(d.P, controllers, s.ny, s.nu, d.blk)
    margins = [robstab(uncertainty_loop(d.P, K, s), d.blk, timeout=timeout)
               for K in controllers.values()]
    tab.insert(len(tab.columns) - 1, "certified margin",
               [f"{m.lower:.3f} .. {m.upper:.3f}" if m.certified else f"? .. {m.upper:.3f}" for m in margins])
    tab.insert(len(tab.columns) - 1, "nominal perf.", [nominal_performance(d, K) for K in controllers.values()])
    tab["margin lower"] = [m.lower if m.certified else np.nan for m in margins]
    tab["margin upper"] = [m.upper for m in margins]
    return tab


def expand_delta(blk, deltas) -> np.ndarray:
    """Delta = diag(delta_i I_{k_i}) for the real repeated-scalar structure ``blk``.

    Parameters
    ----------
    blk : array_like
        The structure (MATLAB rows), real repeated scalars only.
    deltas : array_like
        One delta_i per block.

    Returns
    -------
    numpy.ndarray
        Delta, square, diagonal.

    Raises
    ------
    ValueError
        When ``blk`` has a block that is not a real repeated scalar.
    """
    blocks = parse_blk(blk)
    if any(b.kind != "real" for b in blocks):
        raise ValueError("expand_delta is for real repeated-scalar structures")
    return np.diag(np.concatenate([np.full(b.rows, d) for b, d in zip(blocks, deltas)]))


def brute_force(M: ct.StateSpace, blk, scale: float, n_random: int = 1000, seed: int = 0) -> dict:
    """Closed-loop stability at every vertex of the box scale * [-1, 1]^n and at ``n_random``
    uniform random points inside it (``seed`` for reproducibility).

    Parameters
    ----------
    M : control.StateSpace
        The loop Delta sees, z = M w (:func:`uncertainty_loop`).
    blk : array_like
        The uncertainty structure (MATLAB rows), real repeated scalars.
    scale : float
        The box's half-width, in units of the normalized Delta.
    n_random : int
        How many random points.
    seed : int
        Seed of the random points.

    Returns
    -------
    dict
        ``vertices`` and ``random``: how many of each were stable, their totals, and
        ``worst``: the largest closed-loop spectral abscissa met (1/s).
    """
    return _box_check(blk, scale, n_random, seed,
                      lambda Delta: spectral_abscissa(M, Delta), stable_below=0.0)


def _box_check(blk, scale: float, n_random: int, seed: int, measure, stable_below: float) -> dict:
    """``measure(Delta)`` at every vertex of the box scale * [-1, 1]^n and at ``n_random``
    uniform random points inside it; stable where it is below ``stable_below``."""
    nb = len(parse_blk(blk))
    rng = np.random.default_rng(seed)
    verts = [np.array(v) for v in product((-1.0, 1.0), repeat=nb)]
    pts = rng.uniform(-1.0, 1.0, size=(n_random, nb))
    a_v = [measure(expand_delta(blk, scale * v)) for v in verts]
    a_r = [measure(expand_delta(blk, scale * p)) for p in pts]
    return dict(vertices=int(np.sum(np.array(a_v) < stable_below)), n_vertices=len(verts),
                random=int(np.sum(np.array(a_r) < stable_below)), n_random=n_random,
                worst=float(max(max(a_v), max(a_r))))


def save(d: RobustDesign, path: str | Path) -> None:
    """models/controllers/K_*.npz (+ .mat): the reduced K, the P it was designed on (its
    performance outputs scaled by ``perf_scale``), sizes, blk, margins.

    Parameters
    ----------
    d : RobustDesign
        The design.
    path : str or Path
        The .npz file; its .mat twin goes beside it.
    """
    save_controller(path, d.K, d.P, d.sizes, d.blk, (d.margin.lower, d.margin.upper),
                    margin_full_lower=d.margin_full.lower, margin_full_upper=d.margin_full.upper,
                    K_full_order=d.K_full.nstates, mu_peak=d.dk.mu_peak, perf_scale=d.perf_scale)


#: ``make redesign`` sets it: only then do the notebooks overwrite the saved controllers.
REDESIGN_ENV = "DEXROBUST_REDESIGN"


def redesign_requested() -> bool:
    """Whether the saved controllers may be overwritten (``DEXROBUST_REDESIGN=1``)."""
    return os.environ.get(REDESIGN_ENV) == "1"


def save_or_keep(path: str | Path, save_fn, K_new: ct.StateSpace) -> str:
    """Write a freshly designed controller with ``save_fn(path)`` only when a redesign is asked
    for (:func:`redesign_requested`) or no file exists; otherwise keep the saved one (the
    reference every later notebook uses) and say how the fresh design differs from it.

    Why: the D-K iterates on this plant depend on floating-point rounding (BLAS kernels, thread
    count), so the same code gives a different controller on another machine; the saved file is
    the design every number downstream is measured on.

    Parameters
    ----------
    path : str or Path
        The controller file.
    save_fn : callable
        Writes the fresh design to the path it is given (``lambda p: save(d, p)``, say).
    K_new : control.StateSpace
        The freshly designed controller, compared with the saved one.

    Returns
    -------
    str
        What was done, for the notebook to print.
    """
    path = Path(path)
    if redesign_requested() or not path.exists():
        save_fn(path)
        return f"saved {path.name} (order {K_new.nstates})"
    K_old = load_controller(path)["K"]
    same = (K_old.nstates == K_new.nstates and np.allclose(K_old.A, K_new.A, rtol=1e-9, atol=1e-12)
            and np.allclose(K_old.C @ K_old.B, K_new.C @ K_new.B, rtol=1e-9, atol=1e-12))
    return (f"kept the saved {path.name} (order {K_old.nstates}); the design just computed "
            f"{'is the same' if same else f'differs from it (order {K_new.nstates})'}; "
            f"`make redesign` would replace it")


def save_synthesized(d: RobustDesign, K: ct.StateSpace, path: str | Path, **extra):
    """Save a controller synthesized on the design's P_general (``dksyn`` at its defaults,
    say) like :func:`save`: its certified margin from :func:`dexlib.robust.robstab` first.
    Returns the margin (RobstabResult).

    Parameters
    ----------
    d : RobustDesign
        The design whose P_general, sizes, blk and ``perf_scale`` are saved with K.
    K : control.StateSpace
        The controller: inputs y, outputs u.
    path : str or Path
        The .npz file.
    **extra : float or array_like
        More values to store, under their names (:func:`dexlib.robust.save_controller`).

    Returns
    -------
    dexlib.robust.RobstabResult
        The certified margin of K on the design's uncertainty.
    """
    m = robstab(uncertainty_loop(d.P, K, d.sizes), d.blk)
    save_controller(path, K, d.P, d.sizes, d.blk, (m.lower, m.upper), perf_scale=d.perf_scale, **extra)
    return m


def designs_table(raw: RobustDesign, syn: pd.DataFrame, fresh: RobustDesign | None = None) -> pd.DataFrame:
    """``figures/data/designs_2d.csv``: D-K on the weights as printed (``raw``: its peak mu and
    the margin of its full controller), ``fresh`` (this machine's run of the fixed settings that
    designed ``K_2d.npz``), and the rows of a :func:`synthesis_table` (robust-performance mu
    with the real blocks as complex, Eq. (17); certified margin; order).

    Parameters
    ----------
    raw : RobustDesign
        D-K on the weights as printed (``normalize=False``).
    syn : pandas.DataFrame
        A :func:`synthesis_table`.
    fresh : RobustDesign, optional
        This machine's run of the fixed settings.

    Returns
    -------
    pandas.DataFrame
        Columns ``design``, ``rp_mu``, ``margin_lower``, ``margin_upper``, ``nominal_perf``,
        ``order``.
    """
    def row(name, d):
        return dict(design=name, rp_mu=float(d.dk.mu_peak), margin_lower=float(d.margin_full.lower),
                    margin_upper=float(d.margin_full.upper), nominal_perf=nominal_performance(d, d.K_full),
                    order=d.K_full.nstates)
    rows = [row(PRINTED_ROW, raw)] + ([row(FRESH_ROW, fresh)] if fresh is not None else [])
    for _, r in syn.iterrows():
        rows.append(dict(design=r["controller"], rp_mu=float(r["RP mu, complex"]), margin_lower=float(r["margin lower"]),
                         margin_upper=float(r["margin upper"]), nominal_perf=float(r["nominal perf."]),
                         order=int(r["K order"])))
    return pd.DataFrame(rows)


#: The rows of ``designs_2d.csv`` that hold D-K on the weights as printed, and this machine's
#: run of the fixed settings that designed ``K_2d.npz``.
PRINTED_ROW, FRESH_ROW = "weights as printed", "fixed settings, this run"


@dataclass(frozen=True)
class PrintedWeights:
    """D-K on the weights as printed (``normalize=False``), as :func:`printed_weights` gives it.

    Attributes
    ----------
    rp_mu : float
        The peak robust-performance mu.
    margin_lower : float
        The certified lower bound of its full controller's robust stability margin.
    design : RobustDesign or None
        The design, when it was computed here; None when the numbers were read.
    note : str
        What became of its controller file ("" when read).
    """

    rp_mu: float
    margin_lower: float
    design: RobustDesign | None
    note: str = ""


def printed_weights(plant: Plant, controller: str | Path, table: str = "designs_2d") -> PrintedWeights:
    """D-K on the weights as printed, computed when a recompute is requested (``make figures``)
    or the designs table was never saved, else read from that table's ``PRINTED_ROW``; a
    computed design's controller goes to ``controller`` through :func:`save_or_keep`.

    Parameters
    ----------
    plant : Plant
        The uncertain plant (Eq. (15)).
    controller : str or Path
        The printed-weights controller's file (``K_2d_printed.npz``).
    table : str
        The designs table's stem in ``figures/data/`` (:func:`designs_table`).

    Returns
    -------
    PrintedWeights
        Its peak mu and margin, and the design when computed.
    """
    if must_compute(table):
        raw = design(plant, order=None, normalize=False, progress=False, verbose=False)
        note = save_or_keep(controller, lambda p: save(raw, p), raw.K)
        return PrintedWeights(float(raw.dk.mu_peak), float(raw.margin_full.lower), raw, note)
    row = pd.read_csv(DATA / f"{table}.csv").set_index("design").loc[PRINTED_ROW]
    return PrintedWeights(float(row["rp_mu"]), float(row["margin_lower"]), None)


def order_table(path: str | Path, orders=(29, 21, 17, 13)) -> pd.DataFrame:
    """The saved controller reduced further: per order, the largest relative change of K(j w)
    and the certified margin (:func:`dexlib.robust.robstab`) of the reduced controller
    (``figures/data/orders_2d.csv``).

    Parameters
    ----------
    path : str or Path
        The saved controller file (``K_2d.npz``, say).
    orders : sequence of int
        The orders to reduce to (one at or above the saved order keeps the controller).

    Returns
    -------
    pandas.DataFrame
        Columns ``order``, ``max_rel_change``, ``margin_lower``, ``margin_upper`` (NaN where
        the reduced controller does not stabilize the nominal loop).
    """
    f = load_controller(path)
    s = Sizes.of(f)
    rows = []
    for order in orders:
        if order >= f["K"].nstates:
            K, err = f["K"], 0.0
            stable = bool(np.linalg.eigvals(pl.lft_lower(f["P"], K, s.ny, s.nu).A).real.max() < 0)
        else:
            red, err, stable = reduce_controller(f["P"], f["K"], order, s)
            K = red.K
        if not stable:
            rows.append(dict(order=order, max_rel_change=err, margin_lower=np.nan, margin_upper=np.nan))
            continue
        m = robstab(uncertainty_loop(f["P"], K, s), f["blk"])
        rows.append(dict(order=order, max_rel_change=err, margin_lower=m.lower, margin_upper=m.upper))
    return pd.DataFrame(rows)


def plant_without_fl(plant: Plant) -> Plant:
    """Eq. (12) at the equilibrium: the LFT model of :func:`dexlib.model.lft.uncertain_plant`
    without feedback linearization.  The input is then the force F - u_0 (N, N m) instead of
    the acceleration u: B_2 = M_aug^-1 B_F = [0; M_bar^-1] and D_12 = R_1 M_aug^-1 B_F.  At
    rest C_bar = 0, so A and C_1 = R_1 A are those of Eq. (15)."""
    Minv = np.linalg.inv(np.asarray(plant.M_nom, float))
    return replace(plant, B2=np.asarray(plant.B2, float) @ Minv, D12=np.asarray(plant.D12, float) @ Minv)


def weights_without_fl(plant: Plant, weights: dict | None = None) -> dict:
    """The weights of Fig. 2 carried over to the plant without feedback linearization: the
    disturbance and the control signal are forces there, so W_dis -> M_bar W_dis and
    W_u -> W_u M_bar^-1 (W_perf and W_n act on poses and are unchanged).  With these, the
    design problem is the FL one in force units (K_noFL = M_bar(x_eq) K is an equivalent
    controller); what differs in closed loop is only that M_bar and N_bar stay those of the
    equilibrium."""
    nx = plant.nx
    W = {k: (v if isinstance(v, ct.StateSpace) else from_spec(v, nx))
         for k, v in {**PAPER_WEIGHTS, **(weights or {})}.items()}
    M = np.asarray(plant.M_nom, float)
    W["W_dis"] = ct.ss(W["W_dis"].A, W["W_dis"].B, M @ W["W_dis"].C, M @ W["W_dis"].D)
    Minv = np.linalg.inv(M)
    W["W_u"] = ct.ss(W["W_u"].A, W["W_u"].B @ Minv, W["W_u"].C, W["W_u"].D @ Minv)
    return W


@dataclass(frozen=True, eq=False)      # no ==: it holds systems
class SampledLoop:
    """The sampled loop of Fig. 1: the plant of Eq. (15) held by a zero-order hold and sampled
    at ``dt``, under K discretized by ``method``, with ``delay`` steps of computational delay.

    Attributes
    ----------
    plant : Plant
        Eq. (15).
    K : control.StateSpace
        The continuous-time controller: inputs e, outputs u.
    dt : float
        The sampling period, s.
    method : str
        How K is discretized (:func:`dexlib.robust.lti.discretize`).
    delay : int
        Steps of computational delay.
    """

    plant: Plant
    K: ct.StateSpace
    dt: float
    method: str = "tustin"
    delay: int = 0

    @cached_property
    def Kd(self) -> ct.StateSpace:
        """K discretized (the same for every Delta of a box check)."""
        return discretize(self.K, self.dt, self.method)


def sampled_loop_radius(loop: SampledLoop, Delta=None) -> float:
    """Spectral radius of the sampled loop with w = Delta z closed (Delta = 0: nominal); < 1
    is stable.

    Parameters
    ----------
    loop : SampledLoop
        The plant, the controller, the sampling period, K's discretization and the delay.
    Delta : numpy.ndarray, optional
        The normalized perturbation, n_w x n_w (:func:`expand_delta`); zero by default.

    Returns
    -------
    float
        The spectral radius of the sampled closed loop.
    """
    plant, dt = loop.plant, loop.dt
    nx = plant.nx
    nd = np.asarray(plant.B1).shape[1]
    A, B = close_upper(plant, np.zeros((nd, nd)) if Delta is None else np.asarray(Delta, float))
    C = np.asarray(plant.C2, float)
    Gd = ct.sample_system(ct.ss(A, B, C, np.zeros((nx, nx))), dt, "zoh")
    L = ct.series(loop.Kd, Gd)
    for _ in range(loop.delay):
        L = ct.series(ct.ss(np.zeros((nx, nx)), np.eye(nx), np.eye(nx), np.zeros((nx, nx)), dt), L)
    CL = ct.feedback(L, np.eye(nx))
    return float(np.abs(np.linalg.eigvals(CL.A)).max())


def sampled_brute_force(loop: SampledLoop, scale: float, n_random: int = 200, seed: int = 0) -> dict:
    """:func:`brute_force` for the sampled loop: how many vertices and random points of the
    box ``scale`` * [-1, 1]^n leave :func:`sampled_loop_radius` below 1.

    Parameters
    ----------
    loop : SampledLoop
        The plant, the controller, the sampling period, K's discretization and the delay.
    scale : float
        The box's half-width, in units of the normalized Delta.
    n_random : int
        How many random points.
    seed : int
        Seed of the random points.

    Returns
    -------
    dict
        As :func:`brute_force`'s, with ``worst`` the largest spectral radius met.
    """
    return _box_check(np.asarray(loop.plant.blk), scale, n_random, seed,
                      lambda Delta: sampled_loop_radius(loop, Delta), stable_below=1.0)


def sampled_margin(loop: SampledLoop, n_random: int = 50, seed: int = 0, hi: float = 2.125,
                   tol: float = 1e-3) -> float:
    """The largest box scale (bisection to ``tol``, at most ``hi``) at which the sampled loop
    is stable at every vertex and at ``n_random`` random points: a brute-force estimate of the
    robust stability margin of the 2 ms loop (an upper estimate: points between the samples
    are not checked), beside the continuous-time real-mu margin.

    Parameters
    ----------
    loop : SampledLoop
        The plant, the controller, the sampling period, K's discretization and the delay.
    n_random : int
        Random points per box checked.
    seed : int
        Seed of the random points.
    hi : float
        The largest scale tried (returned when it is stable).
    tol : float
        The bisection's tolerance.

    Returns
    -------
    float
        The largest stable scale found.
    """
    def stable(s):
        b = sampled_brute_force(loop, s, n_random, seed)
        return b["vertices"] == b["n_vertices"] and b["random"] == b["n_random"]
    lo = 0.0
    if stable(hi):
        return hi
    for _ in range(60):
        if hi - lo < tol:
            break
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return lo


def design_without_fl(plant: Plant, *, options: DesignOptions | None = None, **overrides) -> RobustDesign:
    """The robust controller of Fig. 7: :func:`design` on :func:`plant_without_fl` with
    :func:`weights_without_fl` (settings as :func:`design`'s).

    Parameters
    ----------
    plant : Plant
        Eq. (15), with feedback linearization (converted by :func:`plant_without_fl`).
    options : DesignOptions, optional
        As :func:`design`'s; its ``weights`` are carried over by :func:`weights_without_fl`.
    **overrides
        Any field of :class:`DesignOptions`, by keyword.

    Returns
    -------
    RobustDesign
        The design on the plant without feedback linearization.
    """
    o = resolve_options(DesignOptions, options, overrides, "design_without_fl")
    return design(plant_without_fl(plant), options=replace(o, weights=weights_without_fl(plant, o.weights)))


@dataclass
class HinfDesign:
    """What :func:`design_hinf` returns: the plain H-infinity controller, its gamma, its
    certified margin (None when not certified), and the P_general, sizes and uncertainty
    structure it was designed on."""

    K: ct.StateSpace
    gamma: float
    margin: RobstabResult | None
    P: ct.StateSpace
    sizes: Sizes
    blk: np.ndarray


def design_hinf(plant: Plant, weights: dict | None = None, certify: bool = True) -> HinfDesign:
    """The plain H-infinity controller on the same weights (beyond the paper): gamma-optimal
    for P_general with Delta = 0 (no D-scales, no mu), and its real-mu margin over the design
    box (:func:`dexlib.robust.robstab` at its count budgets; skipped with ``certify`` False)."""
    P = pl.generalized_plant(plant, weights)
    s = pl.sizes(P)
    res = hinfsyn(pl.nominal(P), s.ny, s.nu)
    blk = np.asarray(plant.blk)
    m = robstab(uncertainty_loop(P, res.K, s), blk) if certify else None
    return HinfDesign(res.K, res.gamma, m, P, s, blk)


def save_hinf(path: str | Path, d: HinfDesign) -> None:
    """Save :func:`design_hinf`'s controller like the D-K designs (``K_2d_hinf.npz``); its
    margin must be certified."""
    save_controller(path, d.K, d.P, d.sizes, d.blk, (d.margin.lower, d.margin.upper), gamma=float(d.gamma))
