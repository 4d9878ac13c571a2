"""Robust stability margin of an M-Delta loop, with MATLAB's robstab meaning:
the largest factor k such that the loop is stable for every Delta in the structure with
||Delta|| < k (the uncertainty box scaled by k), given as bounds lower <= k <= upper.

The lower bound is a certificate (:mod:`dexlib.robust.certify`: D-G scalings proven on
intervals that cover the whole frequency axis), the upper bound an actual destabilizing
perturbation; for real structures a branch and bound on the parameter box closes the gap.
"""
from __future__ import annotations

import heapq
import time
from dataclasses import dataclass, replace
from itertools import product

import control as ct
import numpy as np
import scipy.optimize as so
from tqdm.auto import tqdm

from . import blocks as bl
from . import hurwitz
from .budget import as_deadline, require_count
from .certify import certified_upper
from .lti import as_statespace, close_upper, spectral_abscissa
from .mu import FrequencyResponse, MuResult, _lower, _Perturbation, _UpperAt, mussv
from .options import resolve_options
from .uncertain import Atom, _reduce, as_m_delta


@dataclass
class RobstabResult:
    """What :func:`robstab` returns: the certified bracket of the margin and its witness.

    Attributes
    ----------
    lower : float
        Certified margin lower bound: the loop is stable for every Delta of the structure
        with ||Delta|| < lower (0 when no certificate was reached, or none was sought).
    upper : float
        Margin upper bound: a Delta of that size destabilizes (inf when none was found).
    critical_frequency : float
        Frequency, rad/s, where ``delta`` destabilizes (inf: loss of well-posedness; NaN
        without a ``delta``).
    delta : numpy.ndarray or None
        The destabilizing perturbation (||delta|| = upper).
    mu : MuResult or None
        The grid mu bounds the search started from (None: no grid was needed).
    certified : bool
        ``lower`` is proven over all frequencies (and every sub-box).
    boxes : int
        Parameter boxes the branch and bound (or the guardians) certified or split.
    intervals : int
        Frequency intervals of the whole-box certificate (0 without one).
    seconds : float
        Wall time, s (informational: no result depends on it).
    gap : float
        upper / lower (1 only when both bounds meet; inf without a certificate).

    Examples
    --------
    >>> import control as ct
    >>> r = robstab(ct.tf([2.0], [1.0, 1.0]), [[-1, 0]])
    >>> r.certified, bool(r.gap < 1.01), float(abs(r.delta).max().round(4))
    (True, True, 0.5)
    """

    lower: float                  #: certified margin lower bound (0 when no certificate was reached)
    upper: float                  #: margin upper bound: a Delta of that size destabilizes
    critical_frequency: float     #: rad/s where ``delta`` destabilizes (inf: loss of well-posedness)
    delta: np.ndarray | None      #: the destabilizing perturbation (||delta|| = upper)
    mu: MuResult | None           #: the grid mu bounds the search started from (None: no grid was needed)
    certified: bool = False       #: ``lower`` is proven over all frequencies (and every sub-box)
    boxes: int = 1                #: parameter boxes the branch and bound certified or split
    intervals: int = 0            #: frequency intervals of the whole-box certificate
    seconds: float = 0.0          #: wall time (informational: no result depends on it)

    @property
    def gap(self) -> float:
        """upper / lower (1 only when both bounds meet; inf without a certificate)."""
        return self.upper / self.lower if self.lower > 0 else np.inf

    def __str__(self):
        how = "certified" if self.certified else "NOT certified"
        return (f"robust stability margin: {self.lower:.4g} <= k <= {self.upper:.4g} "
                f"(gap {self.gap:.4g}, lower bound {how}), destabilizing at "
                f"{self.critical_frequency:.4g} rad/s")


@dataclass(frozen=True)
class RobstabOptions:
    """The settings of :func:`robstab`.

    Attributes
    ----------
    omega : numpy.ndarray or None
        Frequency grid of the first mu analysis (it only seeds the search; None: mussv's).
    directions : int
        Random search directions for real structures.
    seed : int
        The seed of those directions and of the branch and bound's lower-bound searches.
    tol : float
        Branch and bound stops when upper / lower <= 1 + tol.
    slack : float
        Relative room the frequency cover leaves between its level and the bounds it meets.
    certify : bool
        False: only the upper bound (``lower`` 0, ``certified`` False), for a quick look.
    max_boxes : int
        Parameter boxes the branch and bound may certify or split, all targets together.
    max_intervals : int
        Frequency intervals of the whole-box certificate.  These two counts bound the work,
        so the answer does not depend on the machine's speed.
    timeout : float or None
        Hang guard in seconds for the whole call: past it
        :class:`dexlib.robust.budget.ComputationTimeout` is raised (never a weaker answer).
    progress : bool
        Show a tqdm bar: the phase that runs (guardians, mu on the grid with its own bar,
        destabilizing search, frequency cover, branch and bound), the boxes examined and the
        bracket so far.  It changes nothing in the result.
    refine, peak_search, pointwise : bool
        :func:`~dexlib.robust.mussv`'s settings of the same names, for the grid analysis that
        seeds the upper bound (its ``timeout`` and ``progress`` are robstab's; its ``seed``
        stays mussv's default, 0).
    lower : bool, str or None
        mussv's ``lower`` there; None: ``"peak"`` for real structures (the direction search
        finds their destabilizing Delta, so lower bounds are needed only near the peaks),
        True otherwise.
    """

    omega: np.ndarray | None = None
    directions: int = 60
    seed: int = 0
    tol: float = 0.01
    slack: float = 0.008
    certify: bool = True
    max_boxes: int = 200
    max_intervals: int = 20000
    timeout: float | None = None
    progress: bool = False
    refine: bool = True
    peak_search: bool = True
    pointwise: bool = False
    lower: bool | str | None = None


@dataclass(frozen=True)
class _Call:
    """One call's hang guard, its start (``time.perf_counter``) and its progress bar."""

    guard: object
    t0: float
    bar: object

    def phase(self, name: str, lower: float | None = None, upper: float | None = None) -> None:
        """Show which phase runs, and the bracket so far."""
        self.bar.set_description(f"robstab: {name}")
        if lower is not None:
            self.bracket(lower, upper)

    def bracket(self, lower: float, upper: float) -> None:
        """Show the bracket so far."""
        self.bar.set_postfix_str(f"{lower:.4g} <= k <= {upper:.4g}")


@dataclass
class _Found:
    """A destabilizing Delta: its norm (the structure's max), itself, and where a pole crosses
    (rad/s; inf where the loop loses well-posedness)."""

    norm: float
    delta: np.ndarray
    omega: float


def robstab(M: ct.StateSpace, blk=None, *, options: RobstabOptions | None = None, **overrides) -> RobstabResult:
    """Robust stability margin of the loop w = Delta z around the stable system M (z = M w).

    What is proven, and what is found:

    - ``lower`` is proven: mu(M(jw)) < 1 / lower at every frequency in [0, inf], by D-G
      scalings each shown valid on a frequency interval by a Hamiltonian eigenvalue test
      (:func:`dexlib.robust.certify.certified_upper`; floating point, no interval
      arithmetic), so the loop is stable for every Delta of the structure with ||Delta|| <
      lower.  For real structures a branch and bound raises it: the box lower * [-1, 1]^n is
      split until each sub-box, recentred, is proven stable the same way.  Without a
      certificate within ``max_intervals``, ``lower`` is 0 and ``certified`` False.
    - For a few real parameters and states (:func:`dexlib.robust.hurwitz.applicable`), the
      guardians of the characteristic polynomial (:mod:`dexlib.robust.hurwitz`) come first,
      without a frequency grid: they prove boxes stable, and a box they refuse at a corner
      where a guardian has the wrong sign is a destabilizing point, which lowers ``upper``.
      Their bracket is returned as it is, closed to ``tol`` or not (``mu`` is then None).
    - A repeated real block whose channels the rest of the loop sees (or drives) through
      fewer directions than it has (1 / m written three times, say) is analysed with fewer
      channels first: the same dynamics for every Delta, and an algebraic loop that nothing
      sees, dropped, whose ill-posedness (delta = 1 / lambda) both bounds then respect.
      ``delta`` is given in the structure ``blk``; ``mu``, if computed, is the reduced loop's.
    - ``upper`` is found: an actual Delta (``delta``) with ||Delta|| = upper that puts a
      closed-loop pole on the imaginary axis (or makes the loop ill-posed), from the mu lower
      bound on the grid and, for real structures, a search along directions of the box (every
      vertex, ``directions`` random ones, a local refinement) and at the centres of the
      branch and bound's boxes.  A search can miss a window of instability; that only leaves
      ``upper`` too large, and the gap then shows it.

    When to use ``robstab`` rather than :func:`~dexlib.robust.mussv`, for real parameters:
    ``mussv`` bounds mu at the points of a frequency grid, and real mu is discontinuous in
    frequency (it jumps where M(jw) turns real, at w = 0 for a real root through the origin,
    or sits in a resonance narrower than any grid step), so the grid's peak upper bound holds
    at its points only and its lower bound can miss the worst case; neither answers whether
    the loop is robustly stable.  ``robstab`` answers that: ``lower`` is proven over the
    whole frequency axis (or, with the guardians, with no frequency at all) and ``upper`` is
    an actual destabilizing Delta, so the margin of real parameters is ``robstab``'s.  Use
    ``mussv`` for mu as a function of frequency: where robustness is worst, the D-scales of
    a D-K iteration, complex and mixed structures of robust performance.  For a handful of
    parameters and states ``robstab`` is also the faster of the two (the guardians need no
    grid).

    Parameters
    ----------
    M : control.StateSpace or control.TransferFunction
        Continuous-time and stable; Delta closes its outputs to its inputs.  Or an
        :class:`~dexlib.robust.uncertain.UncertainSystem` (``blk`` then comes from it: the
        margin of the uncertain system's own stability, in units of its normalized ranges).
    blk : array-like
        MATLAB-style block rows.
    options : RobstabOptions, optional
        The settings (None: the defaults).
    **overrides
        Any field of :class:`RobstabOptions`, by keyword.

    Returns
    -------
    RobstabResult
        The bracket ``lower <= k <= upper``, the destabilizing ``delta`` and how much work
        was done.

    Raises
    ------
    ValueError
        When M itself is unstable (the margin is then zero by definition and not what
        one wants to compute), discrete-time, or a budget is not a positive count.
    TypeError
        When a keyword is not a field of :class:`RobstabOptions`.
    dexlib.robust.budget.ComputationTimeout
        When ``timeout`` runs out.

    Examples
    --------
    1 - d 2 / (s + 1) = 0 puts the pole at -1 + 2 d: stable for |d| < 0.5, a textbook margin.

    >>> import control as ct
    >>> r = robstab(ct.tf([2.0], [1.0, 1.0]), [[-1, 0]])
    >>> r.certified, r.lower <= 0.5 <= r.upper, round(r.upper, 4)
    (True, True, 0.5)
    """
    t0 = time.perf_counter()
    s = resolve_options(RobstabOptions, options, overrides, "robstab")
    guard = as_deadline(s.timeout, "robstab")
    M, blk = as_m_delta(M, blk, "robstab")
    if blk is None:
        raise ValueError("robstab: give the block structure blk (or an UncertainSystem, which carries it)")
    M = as_statespace(M, "robstab")
    for name, v, lo in (("max_boxes", s.max_boxes, 1), ("max_intervals", s.max_intervals, 1),
                        ("directions", s.directions, 0)):
        require_count("robstab", name, v, lo)
    if M.nstates and np.linalg.eigvals(np.asarray(M.A, float)).real.max() >= 0:
        raise ValueError("M is unstable: the nominal loop must be stable before its margin means anything")
    blocks = bl.parse_blk(blk)
    # a repeated real parameter whose channels act through fewer directions than it has is
    # analysed with fewer: its guardians then lose the spurious factors that, near the
    # margin, are too small for their tolerance (see _reduce_loop)
    red = _reduce_loop(M, blocks) if _Loop(M, blk, blocks).real else None
    with tqdm(total=None, desc="robstab", unit="box", disable=not s.progress) as bar:
        call = _Call(guard, t0, bar)
        if red is None:
            return _robstab(_Loop(M, blk, blocks), s, call)
        Mr, blk_r, blocks_r, k_hidden, witness = red
        r = _robstab(_Loop(Mr, blk_r, blocks_r), s, call)
    return _unreduce(r, blocks, blocks_r, k_hidden, witness)


def _reduce_loop(M, blocks):
    """The loop with each repeated real block cut to the channels the rest of the loop sees
    and drives (the Kalman reduction of :func:`dexlib.robust.uncertain._reduce`, with the
    states and the other blocks as the rest), or None when nothing is cut.

    The reduced loop has the same closed-loop dynamics for every Delta at which both are
    well-posed; what the cut drops is an algebraic loop that nothing sees, ill-posed at
    delta_k = 1 / lambda for each real eigenvalue lambda of its part of D_kk.  So the margin
    of the loop given is the smaller of the reduced loop's and the smallest such |1 / lambda|,
    which is returned beside it, with its block.  Blocks that would be cut to nothing are
    left whole (then nothing is reduced).

    Parameters
    ----------
    M : control.StateSpace
        The loop seen by Delta.
    blocks : list of dexlib.robust.blocks.Block
        Real blocks only.

    Returns
    -------
    tuple or None
        (reduced M, its blk, its blocks, k_hidden, (block index, delta value) of the hidden
        ill-posedness or None); k_hidden is inf without one.
    """
    if not any(b.rows > 1 for b in blocks):
        return None
    atoms = [Atom(f"delta{i}", "real") for i in range(len(blocks))]
    hidden = []
    rows = [b.rows for b in blocks]
    Mr, widths = _reduce(M, atoms, rows, rows, hidden=hidden)
    if widths == rows or min(widths) == 0:
        return None
    k_hidden, witness = np.inf, None
    for i, lams in hidden:
        for lam in lams:
            if abs(lam) > 0 and abs(lam.imag) <= 1e-12 * abs(lam) and 1.0 / abs(lam.real) < k_hidden:
                k_hidden, witness = 1.0 / abs(lam.real), (i, 1.0 / lam.real)
    blk_r = [[-w, 0] for w in widths]
    return Mr, blk_r, bl.parse_blk(blk_r), k_hidden, witness


def _unreduce(r: RobstabResult, blocks, blocks_r, k_hidden, witness) -> RobstabResult:
    """The result on the reduced loop, said of the loop given (see :func:`_reduce_loop`):
    ``delta`` in the given structure, and both bounds at most the hidden ill-posedness.

    Parameters
    ----------
    r : RobstabResult
        The reduced loop's result (its ``mu``, if any, stays the reduced loop's).
    blocks, blocks_r : list of dexlib.robust.blocks.Block
        The structures given and reduced.
    k_hidden : float
        Where the dropped channels make the given loop ill-posed (inf: nowhere).
    witness : tuple or None
        (block index, delta value) there.

    Returns
    -------
    RobstabResult
    """
    delta = r.delta
    if delta is not None:
        vals = [float(np.real(delta[rr.start, cc.start])) for rr, cc in bl.ranges(blocks_r)]
        delta = bl.assemble(blocks, vals).real
    upper, w = r.upper, r.critical_frequency
    if k_hidden < upper:
        vals = np.zeros(len(blocks))
        vals[witness[0]] = witness[1]
        upper, w, delta = k_hidden, np.inf, bl.assemble(blocks, vals).real
    return replace(r, lower=min(r.lower, upper), upper=upper, critical_frequency=w, delta=delta)


@dataclass(frozen=True)
class _Loop:
    """The loop that :func:`_robstab` analyses: M, its structure as blk rows and parsed."""

    M: ct.StateSpace
    blk: object
    blocks: list

    @property
    def real(self) -> bool:
        """Whether every block is a real parameter."""
        return all(b.kind == "real" for b in self.blocks)


@dataclass(frozen=True)
class _UpperBound:
    """The smallest destabilizing Delta found before the cover: its norm ``upper`` (inf: none),
    itself, its crossing frequency (NaN: none), ``level`` the mu it proves (the cover's first
    level) and ``mu`` the grid analysis."""

    upper: float
    delta: np.ndarray | None
    omega: float
    level: float
    mu: MuResult


def _robstab(loop: _Loop, s: RobstabOptions, call: _Call) -> RobstabResult:
    """The work of :func:`robstab` once its input is checked; ``call.bar`` (a tqdm bar,
    disabled without ``progress``) says which phase runs and counts the boxes.

    Parameters
    ----------
    loop : _Loop
        M (a stable StateSpace) and its structure.
    s : RobstabOptions
        The call's settings.
    call : _Call
        Its hang guard, start and bar.

    Returns
    -------
    RobstabResult
    """
    g = None
    if loop.real and s.certify and hurwitz.applicable(loop.M, loop.blocks):
        g = _guardian_phase(loop, s, call)
        # a bracket the guardians could not close within their box budget is returned as it
        # is: the frequency cover is slower on such systems and, where real mu jumps in
        # frequency, weaker, so it is tried only where the guardians proved nothing
        if g.lower > 0 and np.isfinite(g.upper):
            return RobstabResult(g.lower, g.upper, g.omega, g.delta, None, certified=True, boxes=g.boxes,
                                 seconds=time.perf_counter() - call.t0)
    ub = _upper_bound(loop, s, call, g)
    if not s.certify:
        return RobstabResult(0.0, ub.upper, ub.omega, ub.delta, ub.mu, seconds=time.perf_counter() - call.t0)
    return _certified_bracket(loop, s, call, ub, g.lower if g is not None else 0.0)


def _guardian_phase(loop: _Loop, s: RobstabOptions, call: _Call) -> _GuardianBounds:
    """The guardians' bracket, from the destabilizing scale of a direction search."""
    M, blocks = loop.M, loop.blocks
    call.phase("guardians")
    # few parameters and states: the guardians of the characteristic polynomial certify
    # without a frequency axis (a jump of real mu in frequency does not weaken them), and
    # their failed boxes point at destabilizing Deltas, so no grid is needed first
    k, theta, w_c = _parametric_margin(M, blocks, 100.0, s, call.guard, refine=False)
    found = np.isfinite(k)
    g = _guardian_bounds(M, blocks, k if found else 100.0, s, call.guard,
                         _Found(k, bl.assemble(blocks, k * theta).real, w_c) if found else None)
    call.bar.update(g.boxes)
    call.phase("guardians", g.lower, g.upper)
    return g


def _upper_bound(loop: _Loop, s: RobstabOptions, call: _Call, g: _GuardianBounds | None) -> _UpperBound:
    """The smallest destabilizing Delta of the grid's mu lower bound, the direction search
    (real structures) and the guardians (``g``, when they ran)."""
    M, blk, blocks = loop.M, loop.blk, loop.blocks
    real = loop.real
    # for real structures the direct search below finds the destabilizing Delta; the grid's
    # lower bounds are then needed only near its peaks
    kw = dict(refine=s.refine, peak_search=s.peak_search, pointwise=s.pointwise,
              lower=("peak" if real else True) if s.lower is None else s.lower)
    call.phase("mu on the grid")
    res = mussv(M, blk, s.omega, timeout=call.guard, progress=s.progress, **kw)
    peak_lo = res.peak_lower
    delta, w_crit = res.delta, res.delta_omega
    if real:
        call.phase("destabilizing search")
        k_max = 1.0 / peak_lo if peak_lo > 0 else 100.0
        k, theta, w_c = _parametric_margin(M, blocks, k_max, s, call.guard)
        if k < (1.0 / peak_lo if peak_lo > 0 else np.inf):
            delta = bl.assemble(blocks, k * theta).real
            w_crit = w_c
            peak_lo = 1.0 / k
    upper = 1.0 / peak_lo if peak_lo > 0 else np.inf
    if g is not None and g.upper < upper:
        upper, delta, w_crit = g.upper, g.delta, g.omega
        peak_lo = 1.0 / upper
    if w_crit is None:
        w_crit = np.nan
    return _UpperBound(upper, delta, w_crit, peak_lo, res)


def _certified_bracket(loop: _Loop, s: RobstabOptions, call: _Call, ub: _UpperBound, k_h: float) -> RobstabResult:
    """The frequency cover's lower bound below ``ub``, raised by the branch and bound for real
    structures, and at least the guardians' ``k_h``."""
    upper, delta, w_crit = ub.upper, ub.delta, ub.omega
    # start the cover at the level the destabilizing Delta proves: mu's peak is at least that
    call.phase("frequency cover", k_h, upper)
    cov = certified_upper(loop.M, loop.blk, beta0=max(ub.level, 1e-12), slack=s.slack,
                          max_intervals=s.max_intervals, timeout=call.guard)
    lower = 1.0 / cov.beta if cov.certified else 0.0
    boxes = 1
    if loop.real and cov.certified and np.isfinite(upper) and upper / lower > 1 + s.tol:
        call.phase("branch and bound", lower, upper)
        bb = _branch_and_bound(loop.M, loop.blocks, _Bracket(lower, upper), s, call)
        lower, boxes = bb.lower, bb.boxes
        if bb.found is not None and bb.found.norm < upper:
            upper, delta, w_crit = bb.found.norm, bb.found.delta, bb.found.omega
    lower = min(max(lower, k_h), upper)
    return RobstabResult(lower, upper, w_crit, delta, ub.mu,
                         certified=cov.certified or k_h > 0, boxes=boxes, intervals=len(cov.intervals),
                         seconds=time.perf_counter() - call.t0)


@dataclass
class _GuardianBounds:
    lower: float                  #: proven by the guardians (0: nothing proven)
    upper: float                  #: an actual destabilizing Delta's norm (inf: none found)
    delta: np.ndarray | None
    omega: float
    boxes: int


def _guardian_bounds(M, blocks, k_hi, s: RobstabOptions, guard, found: _Found | None) -> _GuardianBounds:
    """The guardians' lower bound on the box k_hi [-1, 1]^n, and the upper bound: ``found``
    (norm at most k_hi, or None) or the first crossing on the ray of the unstable point the
    guardians met, whichever is smaller."""
    hm = hurwitz.margin_lower(M, blocks, (0.0, k_hi), tol=s.tol, max_boxes=20 * s.max_boxes, guard=guard)
    delta, omega = (found.delta, found.omega) if found is not None else (None, None)
    upper = float(np.abs(delta).max()) if delta is not None else np.inf
    if hm.witness is not None:
        theta = hm.witness / hm.witness_norm
        k, w = _first_crossing(M, blocks, theta, hm.witness_norm)
        if k < upper:
            upper, delta, omega = k, bl.assemble(blocks, k * theta).real, w
    return _GuardianBounds(min(hm.lower, upper), upper, delta, omega, hm.boxes)


def recentre(M: ct.StateSpace, Cc, R) -> ct.StateSpace:
    """The system that delta sees when Delta = Cc + R delta (Cc, R real, in the structure):
    M_c = (I - M Cc)^-1 M R, so that ||delta|| <= 1 is the box Cc +- R.

    Raises
    ------
    ValueError
        When the loop is ill-posed at Delta = Cc.
    """
    A, B, C, D = (np.asarray(X, float) for X in (M.A, M.B, M.C, M.D))
    X = np.eye(D.shape[0]) - D @ Cc
    if np.linalg.cond(X) > 1e12:
        raise ValueError("I - D Delta is singular at the box centre: the loop is ill-posed there")
    XiC, XiD = np.linalg.solve(X, C), np.linalg.solve(X, D)
    return ct.ss(A + B @ Cc @ XiC, B @ (Cc @ XiD + np.eye(B.shape[1])) @ R, XiC, XiD @ R)


@dataclass
class _Bracket:
    """The branch and bound's state: the proven ``lower``, the smallest destabilizing Delta
    found (None: only the ``upper`` it started from), and the boxes used."""

    lower: float
    upper: float
    found: _Found | None = None
    boxes: int = 1


def _branch_and_bound(M, blocks, start: _Bracket, s: RobstabOptions, call: _Call) -> _Bracket:
    """Raise ``start.lower`` towards its ``upper`` by proving boxes k [-1, 1]^n stable piece by piece.

    A target k is tried (first upper / sqrt(1 + tol)); its box is split (widest side first,
    the boxes whose bound failed worst first) until every piece is proven, a piece's centre
    or its mu lower bound turns out to destabilize (then ``upper`` drops), or the pieces get
    too small or a target's share of ``max_boxes`` runs out (then a smaller target is
    tried), until the gap is ``s.tol`` or ``s.max_boxes`` are used."""
    box = _Box(blocks, [[-b.rows, 0] for b in blocks], _Perturbation(blocks), np.random.default_rng(s.seed))
    out = replace(start)
    hi = out.upper
    while out.upper / out.lower > 1 + s.tol and out.boxes < s.max_boxes:
        k_t = hi / np.sqrt(1 + s.tol) if hi >= out.upper else np.sqrt(out.lower * hi)
        if k_t <= out.lower * (1 + 1e-4):
            break
        verdict, found, n = _certify_box(M, box, k_t, call.guard, s.slack, min(400, s.max_boxes - out.boxes))
        out.boxes += n
        call.bar.update(n)
        call.bracket(out.lower, out.upper)
        if verdict == "stable":
            out.lower = k_t
        elif verdict == "unstable":
            if found.norm < out.upper:
                out.upper, out.found = found.norm, found
            hi = min(hi, out.upper)
        else:
            hi = k_t
    return out


@dataclass(frozen=True)
class _Box:
    """What every piece of a branch and bound shares: the structure (parsed and as blk rows),
    its perturbation parameters, and the random source of the lower-bound searches."""

    blocks: list
    blk: list
    pert: _Perturbation
    rng: np.random.Generator


def _certify_box(M, box: _Box, k, guard, slack, max_boxes: int = 400):
    """Prove the box k [-1, 1]^n stable piece by piece: ("stable" | "unstable" | "undecided",
    the destabilizing :class:`_Found` or None, boxes used).  A piece narrower than
    :data:`MIN_WIDTH` k is not split; each piece's frequency cover has :data:`BOX_INTERVALS`."""
    blocks, blk, pert, rng = box.blocks, box.blk, box.pert, box.rng
    nb = len(blocks)
    heap = [(0.0, 0, np.zeros(nb), np.full(nb, k))]
    count = 0
    while heap:
        guard.check()
        if count >= max_boxes:
            return "undecided", None, count
        _, _, c, r = heapq.heappop(heap)
        count += 1
        Delta_c = bl.assemble(blocks, c).real
        if spectral_abscissa(M, Delta_c) >= 0:
            # the centre is unstable: the first crossing on the way there is a smaller one
            kc = np.abs(c).max()
            kk, w = _first_crossing(M, blocks, c / kc, kc)
            kk = min(kk, kc)
            return "unstable", _Found(kk, bl.assemble(blocks, kk * c / kc).real, w), count
        Mc = recentre(M, Delta_c, bl.assemble(blocks, r).real)
        cov = certified_upper(Mc, blk, beta=1.0, slack=slack, max_intervals=BOX_INTERVALS,
                              timeout=guard)
        if cov.certified:
            continue
        if cov.fail_omega is not None and cov.fail_bound >= 1.0:
            # is there a destabilizing Delta in this piece where its bound failed?
            H = FrequencyResponse(Mc)(cov.fail_omega)
            mu_lo, x = _lower(H, pert, rng, None, _UpperAt(cov.fail_bound), starts=4)
            if mu_lo >= 1.0:
                d = np.array([np.real(v) for v in pert.values(x)])
                p = c + r * d
                return "unstable", _Found(float(np.abs(p).max()), bl.assemble(blocks, p).real,
                                          float(cov.fail_omega)), count
        if r.max() < MIN_WIDTH * k:
            return "undecided", None, count
        i = int(np.argmax(r))
        for sgn in (-1.0, 1.0):
            c2, r2 = c.copy(), r.copy()
            r2[i] *= 0.5
            c2[i] += sgn * r2[i]
            heapq.heappush(heap, (-cov.fail_bound, count * 2 + (sgn > 0), c2, r2))
    return "stable", None, count


#: A branch-and-bound piece narrower than this share of its box is not split further.
MIN_WIDTH = 1e-3
#: Frequency intervals of one piece's certificate.
BOX_INTERVALS = 2000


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


def _parametric_margin(M, blocks, k_max, s: RobstabOptions, guard, refine: bool = True):
    """Smallest destabilizing scale over directions of the box boundary: (k, theta, w); the
    directions are every vertex and ``s.directions`` random ones (seed ``s.seed``); with
    ``refine``, the best direction is refined locally (Nelder-Mead)."""
    nb = len(blocks)
    rng = np.random.default_rng(s.seed)
    cands = [np.array(v, float) for v in product((-1.0, 1.0), repeat=nb)]
    cands += list(rng.uniform(-1, 1, size=(s.directions, nb)))
    best = (np.inf, None, np.nan)
    for v in cands:
        guard.check()
        th = v / np.abs(v).max()
        k, w = _first_crossing(M, blocks, th, min(k_max, best[0]) if np.isfinite(best[0]) else k_max)
        if k < best[0]:
            best = (k, th, w)
    if best[1] is None or not refine:
        return best
    # local refinement of the direction (Nelder-Mead on the boundary parameterization)
    k_hi = best[0] * 1.5

    def f(v):
        guard.check()
        th = v / max(np.abs(v).max(), 1e-12)
        return _first_crossing(M, blocks, th, k_hi, n_scan=12, iters=30)[0]
    r = so.minimize(f, best[1], method="Nelder-Mead", options=dict(maxiter=60 * nb, xatol=1e-4, fatol=1e-6))
    if r.fun < best[0]:
        th = r.x / np.abs(r.x).max()
        k, w = _first_crossing(M, blocks, th, k_hi)
        if k < best[0]:
            best = (k, th, w)
    return best
