"""A second certificate of robust stability for a few real parameters: the guardians of the
characteristic polynomial, bounded over boxes in the Bernstein basis.

For Delta = diag(delta_i I_ri) real, q(s, delta) = det(I - D Delta) det(sI - A(delta)) is a
polynomial in delta of degree at most r_i in delta_i.  A box of parameters that contains one
stable point is stable when three guardians keep their sign on it: the leading coefficient
a_n (well-posedness), the constant coefficient a_0 (a real root through 0) and the Hurwitz
determinant H_{n-1} (a complex pair through the imaginary axis).  Each is a polynomial in delta
of known degree ((n - 1) r_i for H_{n-1}), so it is fitted exactly from its values on a
Chebyshev grid; on a box, a polynomial lies between its smallest and largest Bernstein
coefficient, and subdividing the box (de Casteljau) tightens them.  Unlike the D-G scalings of
:mod:`dexlib.robust.certify`, this does not weaken where real mu jumps in frequency (no
frequency appears at all); it needs the degrees small (few parameters, few states), and it is
floating point, like the other certificate: a box is accepted only when every Bernstein
coefficient clears zero by ``rel_tol`` times the polynomial's scale, and the fit itself is
checked at points off its grid.
"""
from __future__ import annotations

import heapq
from dataclasses import dataclass
from itertools import product
from math import comb

import numpy as np

from . import blocks as bl
from .budget import Deadline
from .lti import spectral_abscissa
from .options import resolve_options


def hurwitz_determinant(a: np.ndarray) -> float:
    """H_{n-1} of a_n s^n + ... + a_0 (``a`` from a_n down to a_0): the leading principal minor of
    order n - 1 of the Hurwitz matrix (1 for n <= 1).

    Examples
    --------
    s^2 + 3 s + 2: H_1 = a_1 = 3; s^3 + 2 s^2 + 3 s + 4: H_2 = a_2 a_1 - a_3 a_0 = 2.

    >>> round(hurwitz_determinant(np.array([1.0, 3.0, 2.0])), 12), round(hurwitz_determinant(np.array([1.0, 2.0, 3.0, 4.0])), 12)
    (3.0, 2.0)
    """
    n = len(a) - 1
    if n <= 1:
        return 1.0
    m = n - 1
    H = np.zeros((m, m))
    for i in range(m):
        for j in range(m):
            k = 2 * (j + 1) - (i + 1)         # coefficient a_{n-k} at (i, j) of the Hurwitz matrix
            if 0 <= k <= n:
                H[i, j] = a[k]
    return float(np.linalg.det(H))


def guardians(M, blocks, delta) -> np.ndarray:
    """(a_n, a_0, H_{n-1}) of q(s, delta) at one real delta (one value per block)."""
    A, B, C, D = (np.asarray(X, float) for X in (M.A, M.B, M.C, M.D))
    Dl = bl.assemble(blocks, delta).real
    X = np.eye(D.shape[0]) - D @ Dl
    det = float(np.linalg.det(X))
    n = A.shape[0]
    if n == 0:
        return np.array([det, det, 1.0])
    # det(I - D Delta) det(sI - A(delta)) = det of the pencil; with X invertible:
    if abs(det) < 1e-300:
        return np.array([0.0, 0.0, 0.0])
    monic = np.poly(A + B @ Dl @ np.linalg.solve(X, C))
    return np.array([det, det * monic[-1], det ** (n - 1) * hurwitz_determinant(monic)])


def degrees(M, blocks) -> list:
    """Degree bounds per block of (a_n, a_0, H_{n-1}) in delta."""
    n = np.asarray(M.A).shape[0]
    r = [b.rows for b in blocks]
    return [r, r, [max(n - 1, 0) * ri for ri in r]]


def _cheb(d: int) -> np.ndarray:
    """d + 1 Chebyshev points of [0, 1]."""
    if d == 0:
        return np.array([0.5])
    return 0.5 - 0.5 * np.cos(np.pi * np.arange(d + 1) / d)


def _mono_to_bern(c: np.ndarray, axis: int) -> np.ndarray:
    d = c.shape[axis] - 1
    T = np.array([[comb(j, i) / comb(d, i) if i <= j else 0.0 for i in range(d + 1)] for j in range(d + 1)])
    return np.moveaxis(np.tensordot(T, np.moveaxis(c, axis, 0), axes=(1, 0)), 0, axis)


def _split(b: np.ndarray, axis: int, t: float = 0.5):
    """de Casteljau: the Bernstein coefficients on [0, t] and [t, 1] of one axis."""
    b = np.moveaxis(b, axis, 0)
    d = b.shape[0] - 1
    left, right = [b[0]], [b[d]]
    cur = b.copy()
    for k in range(1, d + 1):
        cur = (1 - t) * cur[:-1] + t * cur[1:]
        left.append(cur[0])
        right.append(cur[-1])
    return np.moveaxis(np.array(left), 0, axis), np.moveaxis(np.array(right[::-1]), 0, axis)


@dataclass
class Fit:
    """Bernstein coefficients of the three guardians on the box lo..hi (one tensor each)."""

    lo: np.ndarray
    hi: np.ndarray
    coeffs: list
    scale: np.ndarray       #: largest |value| of each guardian on the fit grid
    residual: float         #: largest relative misfit at the check points


def fit(M, blocks, lo, hi, n_check: int = 12, seed: int = 0) -> Fit:
    """Fit the guardians exactly (their degrees, :func:`degrees`) on the box lo..hi."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    degs = degrees(M, blocks)
    nb = len(blocks)
    coeffs, scales = [], []
    for g, deg in enumerate(degs):
        nodes = [_cheb(d) for d in deg]
        vals = np.empty([d + 1 for d in deg])
        for idx in product(*[range(d + 1) for d in deg]):
            t = np.array([nodes[i][idx[i]] for i in range(nb)])
            vals[idx] = guardians(M, blocks, lo + t * (hi - lo))[g]
        c = vals
        for ax, d in enumerate(deg):        # values on the grid -> monomial coefficients in t
            V = np.vander(nodes[ax], d + 1, increasing=True)
            c = np.moveaxis(np.linalg.solve(V, np.moveaxis(c, ax, 0).reshape(d + 1, -1)).reshape(
                np.moveaxis(c, ax, 0).shape), 0, ax)
        b = c
        for ax in range(nb):
            b = _mono_to_bern(b, ax)
        coeffs.append(b)
        scales.append(max(np.abs(vals).max(), 1e-300))
    # the fit is exact only if the degree bounds hold and the solve was well conditioned: check
    rng = np.random.default_rng(seed)
    worst = 0.0
    for t in rng.uniform(0, 1, (n_check, nb)):
        g_true = guardians(M, blocks, lo + t * (hi - lo))
        for g in range(3):
            worst = max(worst, abs(_eval_bern(coeffs[g], t) - g_true[g]) / scales[g])
    return Fit(lo, hi, coeffs, np.array(scales), worst)


def _eval_bern(b: np.ndarray, t) -> float:
    for ax in range(b.ndim):
        d = b.shape[0] - 1
        w = np.array([comb(d, k) * t[ax] ** k * (1 - t[ax]) ** (d - k) for k in range(d + 1)])
        b = np.tensordot(w, b, axes=(0, 0))
    return float(b)


def _restrict(b: np.ndarray, t0, t1) -> np.ndarray:
    """The Bernstein coefficients of the sub-box t0..t1 (in the fit's unit coordinates)."""
    for ax in range(b.ndim):
        a, c = t0[ax], t1[ax]
        if c < 1.0:
            b, _ = _split(b, ax, c)
        if a > 0.0:
            _, b = _split(b, ax, a / c if c > 0 else 0.0)
    return b


@dataclass
class BoxVerdict:
    """What :func:`certify_box` returns."""

    proved: bool                  #: every guardian keeps its sign on the whole box
    boxes: int                    #: sub-boxes examined
    corner: np.ndarray | None = None   #: a point of the box where a guardian has the wrong sign


def _halves(lo: np.ndarray, hi: np.ndarray, ax: int):
    """The two halves of the box [lo, hi], cut across axis ``ax`` at its middle (copies)."""
    mid = 0.5 * (lo[ax] + hi[ax])
    left_hi, right_lo = hi.copy(), lo.copy()
    left_hi[ax] = right_lo[ax] = mid
    return (lo.copy(), left_hi), (right_lo, hi.copy())


def certify_box(f: Fit, lo, hi, signs, max_boxes: int = 2000, rel_tol: float = 1e-9) -> BoxVerdict:
    """Prove that every guardian keeps the sign ``signs`` (its sign at a stable point) on the
    box lo..hi inside the fit's box, subdividing at most ``max_boxes`` times.

    A corner coefficient of a sub-box is the guardian's value at that corner: when one has the
    wrong sign, no proof is possible, and that corner (in delta coordinates) is returned, a
    candidate destabilizing point for the caller to confirm by eigenvalues."""
    span = f.hi - f.lo
    t0, t1 = (np.asarray(lo) - f.lo) / span, (np.asarray(hi) - f.lo) / span
    if np.any(t0 < -1e-12) or np.any(t1 > 1 + 1e-12):
        raise ValueError("certify_box: the box is not inside the fitted box")
    t0, t1 = np.clip(t0, 0, 1), np.clip(t1, 0, 1)
    margin = rel_tol * f.scale + 10 * f.residual * f.scale
    heap = [(0.0, 0, [_restrict(b, t0, t1) for b in f.coeffs], t0, t1)]
    used = 0
    while heap:
        if used >= max_boxes:
            return BoxVerdict(False, used)
        _, _, cs, u0, u1 = heapq.heappop(heap)
        used += 1
        worst, worst_g = np.inf, None
        for g, b in enumerate(cs):
            m = float((signs[g] * b).min()) - margin[g]
            if m < worst:
                worst, worst_g = m, g
        if worst > 0:
            continue
        b = cs[worst_g]
        for c in product(*[(0, -1)] * b.ndim):
            if signs[worst_g] * b[tuple(c)] <= 0:
                t = np.where(np.array(c) == 0, u0, u1)
                return BoxVerdict(False, used, f.lo + t * span)
        # split the axis along which the failing guardian's coefficients vary most
        ax = int(np.argmax([np.ptp(signs[worst_g] * b, axis=i).max() for i in range(b.ndim)])) if b.ndim > 1 else 0
        halves = [_split(c, ax) for c in cs]
        for side, (v0, v1) in enumerate(_halves(u0, u1, ax)):
            heapq.heappush(heap, (worst, used * 2 + side, [h[side] for h in halves], v0, v1))
    return BoxVerdict(True, used)


def applicable(M, blocks, max_points: int = 4000) -> bool:
    """Whether the guardian certificate is cheap here: real blocks only, and the grid of the
    Hurwitz determinant's fit at most ``max_points`` points with degree at most 24 per block."""
    if not all(b.kind == "real" for b in blocks):
        return False
    deg = degrees(M, blocks)[2]
    return max(deg) <= 24 and int(np.prod([d + 1 for d in deg])) <= max_points


@dataclass
class HurwitzMargin:
    """What :func:`margin_lower` returns."""

    lower: float                  #: the box lower [-1, 1]^n is proven stable
    boxes: int                    #: sub-boxes examined, all levels together
    residual: float               #: the guardians' fit residual (relative)
    witness: np.ndarray | None = None   #: an unstable point (eigenvalues confirm it), or None

    @property
    def witness_norm(self) -> float:
        """||witness||_inf (inf without one): an upper bound on the margin."""
        return float(np.abs(self.witness).max()) if self.witness is not None else np.inf


@dataclass(frozen=True)
class MarginLowerOptions:
    """The settings of :func:`margin_lower`.

    Attributes
    ----------
    tol : float
        The search stops when the proven and the refused k are within a factor 1 + tol.
    max_boxes : int
        Sub-boxes of the whole box's fit, all levels together.
    guard : dexlib.robust.budget.Deadline or None
        Hang guard (None: none).
    max_fits : int
        Pieces fitted per level by :func:`certify_local` (0: never; their sub-boxes count
        apart from ``max_boxes``).
    """

    tol: float = 0.01
    max_boxes: int = 4000
    guard: Deadline | None = None
    max_fits: int = 64


def margin_lower(M, blocks, bracket: tuple[float, float], *, options: MarginLowerOptions | None = None,
                 **overrides) -> HurwitzMargin:
    """The largest k in the bracket [k_lo, k_hi] (to a factor 1 + tol) with the box
    k [-1, 1]^n proven stable by the guardians; k_lo itself is returned when nothing above it
    is proven.

    A box that fails at a corner where a guardian has the wrong sign gives a candidate
    destabilizing point; one that eigenvalues confirm unstable (or ill-posed) is kept as
    ``witness``, and the search continues below its norm, which bounds the margin above.
    A box that the fit on the whole box leaves undecided (its share of the sub-box budget,
    a quarter, spent with no sign change met) is tried again with fits of its own pieces
    (:func:`certify_local`), and once that has worked the levels that follow go to the
    pieces directly.

    Parameters
    ----------
    M : control.StateSpace
        The system that Delta sees.
    blocks : list of dexlib.robust.blocks.Block
        Real blocks only.
    bracket : (float, float)
        (k_lo, k_hi), the range of k searched (bisection in log k).
    options : MarginLowerOptions, optional
        The settings (None: the defaults).
    **overrides
        Any field of :class:`MarginLowerOptions`, by keyword.

    Returns
    -------
    HurwitzMargin
        The proven ``lower``, every sub-box examined, the fit's residual and the best
        witness.

    Raises
    ------
    TypeError
        When a keyword is not a field of :class:`MarginLowerOptions`.
    """
    opts = resolve_options(MarginLowerOptions, options, overrides, "margin_lower")
    k_lo, k_hi = bracket
    tol, max_boxes, guard, max_fits = opts.tol, opts.max_boxes, opts.guard, opts.max_fits
    local = CertifyLocalOptions(max_fits=max_fits, guard=guard)
    nb = len(blocks)
    f = fit(M, blocks, -np.full(nb, k_hi), np.full(nb, k_hi))
    if f.residual > 1e-7:
        return HurwitzMargin(k_lo, 0, f.residual)
    g0 = guardians(M, blocks, np.zeros(nb))
    signs = np.sign(g0)
    if np.any(signs == 0):
        return HurwitzMargin(k_lo, 0, f.residual)
    lo, hi, used, best = k_lo, k_hi, 0, HurwitzMargin(k_lo, 0, f.residual)
    local_first, local_boxes = False, 0
    while (lo <= 0 or hi / lo > 1 + tol) and used < max_boxes:
        if guard is not None:
            guard.check()
        k = np.sqrt(lo * hi) if lo > 0 else hi / 2
        box = (-np.full(nb, k), np.full(nb, k))
        if local_first:
            v = certify_local(M, blocks, box, signs, options=local)
            local_boxes += v.boxes
        else:
            # a quarter of the budget at most per level when the pieces can take over: a level
            # that the whole box's fit cannot decide in that many would otherwise spend it all
            cap = max_boxes - used if max_fits <= 0 else min(max_boxes - used, max(max_boxes // 4, 1))
            v = certify_box(f, *box, signs, max_boxes=cap)
            used += v.boxes
            if not v.proved and v.corner is None and max_fits > 0:
                # the budget ran out without a sign change in sight: where a guardian is small
                # beside its value elsewhere in the box (a factor m^j near m = 0, say), the
                # whole box's fit is too coarse there to decide, and fits of its pieces decide
                # it; once they have, the larger boxes that follow go to them directly (their
                # sub-boxes count apart, so the global fit's budget is what it always was)
                v = certify_local(M, blocks, box, signs, options=local)
                local_boxes += v.boxes
                local_first = v.proved
        if v.proved:
            lo = k
            continue
        hi = k
        if v.corner is not None and spectral_abscissa(M, bl.assemble(blocks, v.corner).real) >= 0:
            found = HurwitzMargin(lo, 0, f.residual, v.corner)
            if found.witness_norm < best.witness_norm:
                best = found
            hi = max(min(hi, found.witness_norm), lo)
    return HurwitzMargin(lo, used + local_boxes, f.residual, best.witness)


@dataclass(frozen=True)
class CertifyLocalOptions:
    """The settings of :func:`certify_local`.

    Attributes
    ----------
    max_fits : int
        Pieces fitted, at most.
    max_boxes : int
        Sub-boxes of each piece's :func:`certify_box`.
    guard : dexlib.robust.budget.Deadline or None
        Hang guard (None: none).
    """

    max_fits: int = 64
    max_boxes: int = 200
    guard: Deadline | None = None


def certify_local(M, blocks, box: tuple, signs, *, options: CertifyLocalOptions | None = None,
                  **overrides) -> BoxVerdict:
    """Prove the guardians keep the signs ``signs`` on the box lo..hi by fits of its pieces.

    Each piece gets its own fit (:func:`fit`: its own Chebyshev grid, residual check and
    scale) and :func:`certify_box` with at most ``max_boxes`` sub-boxes; a piece left
    undecided is halved along its widest side.  The tolerance of a fit is relative to the
    guardian's largest value on the fit's own box, so where a guardian is small beside its
    value elsewhere (a repeated factor m^j of the leading coefficient near m = 0), a piece
    there is decided on its own scale, which the fit on the whole box cannot do.  The rules
    of acceptance are those of :func:`certify_box`; only the boxes they are applied to change.

    Parameters
    ----------
    M : control.StateSpace
        The system that Delta sees.
    blocks : list of dexlib.robust.blocks.Block
        Real blocks only.
    box : (array-like, array-like)
        (lo, hi), the box's bounds, one per block.
    signs : array-like
        The guardians' signs at a stable point of the box.
    options : CertifyLocalOptions, optional
        The settings (None: the defaults).
    **overrides
        Any field of :class:`CertifyLocalOptions`, by keyword.

    Returns
    -------
    BoxVerdict
        ``proved`` when every piece is; else ``corner`` (a point where a guardian has the wrong
        sign, for the caller to confirm by eigenvalues) or neither (the count ran out).
        ``boxes`` counts the sub-boxes of all pieces.

    Raises
    ------
    TypeError
        When a keyword is not a field of :class:`CertifyLocalOptions`.
    """
    opts = resolve_options(CertifyLocalOptions, options, overrides, "certify_local")
    max_fits, max_boxes, guard = opts.max_fits, opts.max_boxes, opts.guard
    lo, hi = (np.asarray(b, float) for b in box)
    heap = [(-float(np.max(hi - lo)), 0, lo, hi)]
    fits = used = 0
    while heap:
        if guard is not None:
            guard.check()
        if fits >= max_fits:
            return BoxVerdict(False, used)
        _, _, a, b = heapq.heappop(heap)
        fits += 1
        f = fit(M, blocks, a, b)
        if f.residual <= 1e-7:
            v = certify_box(f, a, b, signs, max_boxes=max_boxes)
            used += v.boxes
            if v.proved:
                continue
            if v.corner is not None:
                return BoxVerdict(False, used, v.corner)
        ax = int(np.argmax(b - a))
        for side, (a2, b2) in enumerate(_halves(a, b, ax)):
            heapq.heappush(heap, (-float(np.max(b2 - a2)), fits * 2 + side, a2, b2))
    return BoxVerdict(True, used)
