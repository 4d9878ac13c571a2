"""A mu upper bound that holds over the whole frequency axis, 0 and infinity included.

A grid bounds mu only at its points, and real mu is discontinuous in frequency: between two
grid points it can be anything.  Here every D-G scaling found at one frequency w0 is proven
valid on a whole interval around w0 (the idea of ONERA's SMAC toolbox): for fixed scalings
D, G and level beta, the frequency-dependent matrix

    Phi(w) = M(jw)^H D_z M(jw) + j (G M(jw) - M(jw)^H G^H) - beta^2 D_w

is negative definite at w0 and stays so until det Phi(w) = 0, and the frequencies where that
happens are the imaginary-axis eigenvalues of a Hamiltonian matrix built from (A, B, C, D),
D, G and beta (a KYP / Popov-function argument).  The axis is covered left to right by such
intervals, starting with the scaling proven at w = infinity (M(j inf) = D, where the loop can
lose well-posedness).  If all of [0, inf] is covered at level beta, then mu(M(jw)) < beta for
every w, so the loop w = Delta z is stable for every Delta in the structure with
||Delta|| <= 1 / beta (M stable, small-mu theorem).

What is certified, and what is not: the bound is proven in floating point, not in interval
arithmetic.  Each Hamiltonian is built for the congruent, D-normalized problem (so that a D_i
near 0 does not make Phi(inf) nearly singular), and its computed spectrum must be roughly
symmetric about the imaginary axis, as the true one is; a spectrum that is not (a scaling
with G / D of 1e12 gives one) proves no interval, and each eigenvalue's distance to its
mirror image is its uncertainty.  An eigenvalue within 1e-8 (relative) of the axis, or within
10 times that uncertainty or the rounding split of a double eigenvalue
(sqrt(eps ||H|| |lambda|)), is a crossing; one between 1e-8 and 1e-5 of it is a crossing unless its distance exceeds 10
times its first-order error bound (condition number x eps x ||H||, see :func:`crossings`);
one farther away is not.  A false crossing only shortens an interval.  Each interval ends
that error bound (at least ``POSITION_RTOL``) before its crossing and is also sampled at
interior points.  First-order perturbation bounds and the symmetry check are estimates, not
proofs; the safety factor (``crossings(safety=10)``) is what stands between them and a
missed crossing.

Every budget is a count (intervals, scaling optimizations per interval), so the answer does
not depend on the machine's speed; a ``timeout`` only guards against a hang, and raises.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import control as ct
import numpy as np
import scipy.linalg as sla
import scipy.optimize as so

from . import blocks as bl
from .budget import Deadline, as_deadline
from .lti import as_statespace
from .mu import FrequencyResponse, _Scaling, _upper_fast, popov_matrix, scaled_lmax
from .options import resolve_options


@dataclass
class Coverage:
    """Result of :func:`certified_upper`."""

    beta: float                 #: the level proven: mu(M(jw)) < beta for all w in [0, inf]
    certified: bool             #: False when the level failed (fixed ``beta``) or a count budget ran out
    intervals: list = field(default_factory=list)   #: (w_from, w_to, bound at w_from) proven
    fail_omega: float | None = None   #: with ``certified`` False: where a scaling reached beta
    fail_bound: float = 0.0            #: the scaled bound there
    samples_violated: int = 0          #: interior samples that shortened an interval (0 expected)


@dataclass(frozen=True, eq=False)
class DGScaling:
    """One D-G scaling of a block structure, the matrices of Phi(w) (see the module).

    Attributes
    ----------
    Dz : numpy.ndarray
        D_z, diagonal and positive, on the outputs z of M (nc x nc).
    Dw : numpy.ndarray
        D_w, diagonal and positive, on the inputs w of M (nr x nr).
    G : numpy.ndarray
        G, on the real blocks (nr x nc).
    """

    Dz: np.ndarray
    Dw: np.ndarray
    G: np.ndarray


def crossings(sys: ct.StateSpace, scaling: DGScaling, beta, safety: float = 10.0, with_error: bool = False):
    """Frequencies w (any sign) where det Phi(w) may vanish, from the Hamiltonian of the Popov
    function Psi(s) = [M(s); I]^~ Pi [M(s); I], Pi = [[D_z, -j G^H], [j G, -beta^2 D_w]].

    With Psi's realization (A, B; Q, S, R), its zeros are the eigenvalues of
    H = [[A - B R^-1 S^H, -B R^-1 B^H], [-Q + S R^-1 S^H, -(A - B R^-1 S^H)^H]].
    The Hamiltonian is built for the congruent problem D_w^-1/2 Phi D_w^-1/2 (the system
    D_z^1/2 M D_w^-1/2, D = I and G' = D_w^-1/2 G D_z^-1/2: the same crossings), so that a
    scaling with a D_i near 0 does not make R nearly singular.

    The eigenvalues of H come in pairs lambda, -conj(lambda); each computed eigenvalue's
    distance to the nearest computed mirror image is its uncertainty seen a posteriori.  When
    one is farther than a tenth of its modulus (plus 100 eps ||H||) from any mirror image,
    the eigenvalues are not known even roughly (a scaling with G / D of 1e12 gives such an H:
    its norm 6e12, its small eigenvalues, the crossings among them, lost in rounding), and a
    ValueError says so: the caller then proves no interval with this scaling.  The check is a
    posteriori, not a proof; it is what catches a Hamiltonian too badly scaled for its
    eigenvalues to mean anything.

    Then an eigenvalue within 1e-8 (relative, beyond a floor of 1e-12 ||H||) of the imaginary
    axis is a crossing; so is one within ``safety`` times its seen uncertainty of it (its
    mirror gap, and the rounding split sqrt(eps ||H|| |lambda|) of a double eigenvalue on the
    axis: a thin window where Phi turns indefinite has two crossings close together, which
    rounding turns into a complex pair a little off the axis); and so is one between 1e-8 and
    1e-5 of it unless its real part exceeds ``safety`` times its first-order error bound, kappa eps ||H|| (kappa its condition number, from the
    left and right eigenvectors).  A well-conditioned eigenvalue off the axis (a lightly
    damped mode of M puts them there) is not a crossing, nor is one farther than 1e-5 from it
    (a cluster of repeated weight poles has a huge kappa, and first-order bounds there say
    nothing).

    Parameters
    ----------
    sys : control.StateSpace
        M, stable.
    scaling : DGScaling
        The scaling (D_z, D_w, G) of Phi.
    beta : float
        The level of Phi.
    safety : float
        The factor on each eigenvalue's seen uncertainty and first-order error bound within
        which its distance to the axis makes it a crossing (and on the error bound returned).
    with_error : bool
        Also return each crossing's error bound.

    Returns
    -------
    ndarray, or (ndarray, ndarray) with ``with_error``
        The crossings' frequencies, sorted, and with ``with_error`` the error bound of each
        (where it lies, to what accuracy: an interval must stop that far before it).

    Raises
    ------
    ValueError
        When R = Phi(inf) is singular (then no Hamiltonian exists), or when the computed
        spectrum of H is not symmetric about the imaginary axis.
    """
    A, B, C, D = (np.asarray(X, float) for X in (sys.A, sys.B, sys.C, sys.D))
    if A.shape[0] == 0:
        return (np.zeros(0), np.zeros(0)) if with_error else np.zeros(0)
    Dz, Dw, G = scaling.Dz, scaling.Dw, scaling.G
    dz, dw = np.real(np.diag(Dz)), np.real(np.diag(Dw))
    if not (np.allclose(Dz, np.diag(dz)) and np.allclose(Dw, np.diag(dw))):
        raise ValueError("crossings: D_z and D_w must be diagonal (scalar D scalings)")
    sz, sw = np.sqrt(dz), 1.0 / np.sqrt(dw)
    B, C, D = B * sw[None, :], C * sz[:, None], D * sz[:, None] * sw[None, :]
    G = np.asarray(G, complex) * sw[:, None] / sz[None, :]
    Gh = G.conj().T
    R = D.T @ D + 1j * (G @ D - D.T @ Gh) - beta ** 2 * np.eye(D.shape[1])
    R = 0.5 * (R + R.conj().T)
    S = C.T @ (D - 1j * Gh)
    Q = C.T @ C
    try:
        RiSh = np.linalg.solve(R, S.conj().T)
        RiBh = np.linalg.solve(R, B.T)
    except np.linalg.LinAlgError as e:
        raise ValueError("Phi(inf) is singular for this scaling") from e
    Ah = A - B @ RiSh
    H = np.block([[Ah, -B @ RiBh], [-Q + S @ RiSh, -Ah.conj().T]])
    if not np.all(np.isfinite(H)):
        raise ValueError("the Hamiltonian of this scaling is not finite")
    Hb = sla.matrix_balance(H, permute=False, separate=False)[0]
    ev, yl, xr = sla.eig(Hb, left=True, right=True)
    nH = np.linalg.norm(Hb, 1)
    # condition number of each eigenvalue: 1 / |y^H x| for unit left and right eigenvectors
    yx = np.abs(np.einsum("ij,ij->j", yl.conj(), xr))
    yx /= np.linalg.norm(yl, axis=0) * np.linalg.norm(xr, axis=0)
    kappa = 1.0 / np.maximum(yx, np.finfo(float).tiny)
    eps = np.finfo(float).eps
    err = safety * kappa * eps * nH
    # the eigenvalue's uncertainty seen a posteriori: its distance to its mirror image, and
    # the rounding split of a double eigenvalue on the axis
    seen = safety * np.maximum(_mirror_gap(ev, nH), np.sqrt(eps * nH * np.abs(ev)))
    floor = 1e-12 * nH
    dist = np.abs(ev.real) - floor
    keep = ((dist <= 1e-8 * np.abs(ev)) | (np.abs(ev.real) <= seen)
            | ((dist <= 1e-5 * np.abs(ev)) & (np.abs(ev.real) <= err)))
    # position error of a crossing: its first-order bound, at most the 1e-5 that admitted it
    # (the absolute floor, eps ||H||, is dominated by H's huge eigenvalues where Phi(inf) is
    # nearly singular and says little about the small ones), and at least its distance to
    # the axis (where on the axis it really lies is known no better than that)
    err = np.maximum(np.maximum(np.minimum(err, 1e-5 * np.abs(ev)), np.abs(ev.real)), seen)
    order = np.argsort(ev.imag[keep])
    w, e = ev.imag[keep][order], err[keep][order]
    return (w, e) if with_error else w


def _mirror_gap(ev, nH):
    """Each computed eigenvalue's distance to the nearest mirror image -conj(lambda) among the
    computed ones: an a-posteriori measure of how well the spectrum is known (the true one is
    symmetric).  A gap above a tenth of |lambda| (plus 100 eps ||H||) means the eigenvalues
    are not known even roughly, and the Hamiltonian is refused (ValueError)."""
    gap = np.abs(ev[:, None] + ev.conj()[None, :]).min(axis=1)
    if np.any(gap > 0.1 * np.abs(ev) + 100 * np.finfo(float).eps * nH):
        raise ValueError("the Hamiltonian's computed spectrum is not symmetric about the imaginary "
                         "axis: its eigenvalues are too inaccurate to locate crossings")
    return gap


@dataclass(frozen=True)
class CertifiedUpperOptions:
    """The settings of :func:`certified_upper`.

    Attributes
    ----------
    slack : float
        Relative room between the level and the bounds met: larger gives wider intervals and a
        quicker, looser certificate.
    max_intervals : int
        Bound on the intervals of one cover; past it ``certified`` is False.
    max_step_iter : int
        Bound on the scaling optimizations (level raises and cuts) of one interval; past it
        ``certified`` is False.  With these two counts the answer never depends on the
        machine's speed.
    n_samples : int
        Interior points of each interval where Phi is also evaluated.
    min_step : float
        Shortest interval accepted, relative to max(w, the slowest pole of M).
    max_cuts : int
        Joint re-optimizations per step.
    timeout : float or Deadline or None
        Hang guard in seconds (or one shared with the caller; None: none).
    """

    slack: float = 0.01
    max_intervals: int = 20000
    max_step_iter: int = 300
    n_samples: int = 4
    min_step: float = 1e-4
    max_cuts: int = 6
    timeout: Deadline | float | None = None


def certified_upper(M: ct.StateSpace, blk, beta: float | None = None, beta0: float | None = None,
                    *, options: CertifiedUpperOptions | None = None, **overrides) -> Coverage:
    """Prove mu(M(jw)) < beta for every w in [0, inf] by covering the axis with D-G scalings,
    each proven on an interval by :func:`crossings`.

    Real mu jumps where M(jw) turns real, and there the best pointwise scaling is valid only on
    a vanishing interval (its G grows without bound): a cover by pointwise scalings would creep
    towards such a point forever.  So each step asks for one scaling valid on at least
    ``[w, w (1 + min_step)]``: it is optimized jointly at w and at the crossings that the
    Hamiltonian reports inside that range (cutting planes), and if no scaling below the level
    exists, the level is what has to give.

    Parameters
    ----------
    M : control.StateSpace
        A stable system (z = M w).
    blk : array-like
        MATLAB-style block rows.
    beta : float, optional
        The level to prove.  The cover stops at the first frequency where no scaling reaches
        it (``certified`` False, ``fail_omega`` and ``fail_bound`` say where and how far).
    beta0 : float, optional
        Without ``beta``: a first guess (for example a grid's peak upper bound).  The level is
        raised to ``(1 + slack)`` times any bound met above it, and the intervals already
        proven stay valid (a larger beta only makes Phi more negative).
    options : CertifiedUpperOptions, optional
        The settings (None: the defaults).
    **overrides
        Any field of :class:`CertifiedUpperOptions`, by keyword.

    Returns
    -------
    Coverage
        The level proven (or the one that failed, and where), and the intervals of the cover.

    Raises
    ------
    TypeError
        When a keyword is not a field of :class:`CertifiedUpperOptions`.
    dexlib.robust.budget.ComputationTimeout
        When the hang guard runs out (never a weaker answer instead).

    Examples
    --------
    mu of 2 / (s + 1) for one real scalar is 2 (at w = 0): a level above it is proven over
    the whole axis, one below it is refused.

    >>> import control as ct
    >>> M = ct.tf([2.0], [1.0, 1.0])
    >>> certified_upper(M, [[-1, 0]], beta=2.05).certified, certified_upper(M, [[-1, 0]], beta=1.95).certified
    (True, False)
    """
    opts = resolve_options(CertifiedUpperOptions, options, overrides, "certified_upper")
    M = as_statespace(M, "certified_upper")
    blocks = bl.parse_blk(blk)
    sc = _Scaling(blocks)
    bl.check_shape(np.zeros((M.noutputs, M.ninputs)), blocks)
    fr = FrequencyResponse(M)
    adaptive = beta is None
    if adaptive:
        beta = max(beta0 or 0.0, 1e-12) * (1 + opts.slack)
    poles = np.abs(np.linalg.eigvals(np.asarray(M.A, float))) if M.nstates else np.ones(1)
    w_floor = max(float(poles[poles > 0].min()) if np.any(poles > 0) else 1.0, 1e-12)
    guard = as_deadline(opts.timeout, "certified_upper")
    rules = _StepRules(opts.slack, opts.max_step_iter, opts.n_samples, opts.min_step, opts.max_cuts, adaptive)
    return _Cover(M, fr, sc, rules, guard, w_floor, Coverage(beta=beta, certified=False)).run(opts.max_intervals)


@dataclass(frozen=True)
class _StepRules:
    """How :func:`certified_upper` seeks one interval (the fields of the same names of its
    :class:`CertifiedUpperOptions`); ``adaptive``: the level may rise (no fixed ``beta``)."""

    slack: float
    max_step_iter: int
    n_samples: int
    min_step: float
    max_cuts: int
    adaptive: bool


@dataclass(frozen=True)
class _Level:
    """A D-G scaling at the level beta: the Popov matrix Phi(w) it defines."""

    scaling: DGScaling
    beta: float

    def lmax(self, Mw, beta: float) -> float:
        """The largest eigenvalue of this scaling's Popov matrix at the response ``Mw`` and
        level ``beta``, D_w-scaled (:func:`scaled_lmax`)."""
        sc = self.scaling
        return scaled_lmax(popov_matrix(Mw, sc.Dz, sc.Dw, sc.G, beta), sc.Dw)


@dataclass(frozen=True)
class _Cover:
    """One cover of the frequency axis under way: the system, its frequency response and
    scalings, the step rules, the hang guard, the slowest pole (the scale of the shortest
    step) and the :class:`Coverage` so far, whose ``beta`` is the level now."""

    M: ct.StateSpace
    fr: FrequencyResponse
    sc: _Scaling
    rules: _StepRules
    guard: Deadline
    w_floor: float
    cov: Coverage

    def run(self, max_intervals: int) -> Coverage:
        """Cover [0, inf] left to right, at most ``max_intervals`` intervals."""
        cov = self.cov
        # w = infinity first: its interval (a_inf, inf] ends the cover
        out = self.step(np.inf, None)
        if out is None:
            return cov
        a_inf, x, b = out
        cov.intervals.append((a_inf, np.inf, b))
        w, x = 0.0, None
        while w <= a_inf:
            if len(cov.intervals) >= max_intervals:
                cov.fail_omega = w
                return cov
            out = self.step(w, x)
            if out is None:
                return cov
            right, x, b = out
            cov.intervals.append((w, right, b))
            w = right
        cov.certified = True
        return cov

    def step(self, w, x):
        """One proven interval from w: (right end, x, bound), or None when the level fails."""
        rules = self.rules
        h = rules.min_step * max(w, self.w_floor) if np.isfinite(w) else 0.0
        pts, cuts = [w], 0
        Mw = {}                 # M(j p) of the step's points, each computed once
        for _ in range(rules.max_step_iter):
            self.guard.check()
            for p in pts:
                if p not in Mw:
                    Mw[p] = self.fr(p)
            b, x = _common_upper(self.sc, [Mw[p] for p in pts], x, self.cov.beta / (1 + rules.slack), self.guard)
            if b >= self.cov.beta:
                if not self._raise_above(w, b):
                    return None
                cuts = 0        # the cut points stay: they are where this level failed
                continue
            level = _Level(DGScaling(*self.sc.matrices(x)), self.cov.beta)
            if not np.isfinite(w):
                return _left_end(self.M, level, w), x, b
            right = self._right_end_sampled(level, w)
            if right >= w + h and right > w:
                return right, x, b
            if cuts >= rules.max_cuts:
                # no scaling found for [w, w + h] at this level: raise the level to what the
                # present scaling gives over that range (a level where a step is possible)
                if not self._raise_over(level, b, w, h, pts):
                    return None
                cuts = 0
                continue
            cuts += 1
            pts = sorted(set(pts) | {right, 0.5 * (right + w + h), w + h})
        self.cov.fail_omega = w
        return None

    def _right_end_sampled(self, level: _Level, w) -> float:
        """:func:`_right_end`, cut short at the first interior sample where Phi is not negative."""
        right = _right_end(self.M, level, w)
        hi = right if np.isfinite(right) else max(10 * w, w + 10.0)
        for ws in np.linspace(w, hi, self.rules.n_samples + 2)[1:-1]:
            if level.lmax(self.fr(ws), level.beta) >= 0:
                self.cov.samples_violated += 1
                return ws
        return right

    def _raise_above(self, w, b: float) -> bool:
        """Raise the level above the bound b met at w; with a fixed level, record the failure
        there instead.  Whether the step goes on."""
        if not self.rules.adaptive:
            self.cov.fail_omega, self.cov.fail_bound = w, b
            return False
        self.cov.beta = max(b * (1 + self.rules.slack), self.cov.beta * (1 + 1e-3))
        return True

    def _raise_over(self, level: _Level, b: float, w, h: float, pts) -> bool:
        """Raise the level to what the scaling of ``level`` gives over [w, w + h] and the step's
        points; with a fixed level, record the failure at w instead.  Whether the step goes on."""
        if not self.rules.adaptive:
            self.cov.fail_omega, self.cov.fail_bound = w, max(b, self.cov.beta)
            return False
        wsmp = np.union1d(np.linspace(w, w + h, 41), pts)
        worst = max(np.sqrt(max(level.lmax(self.fr(v), 0.0), 0.0)) for v in wsmp)
        self.cov.beta = max(worst * (1 + self.rules.slack), self.cov.beta * (1 + self.rules.slack))
        return True


def _common_upper(sc: _Scaling, Ms, x0, target: float, guard=None):
    """One scalar D-G scaling for all the matrices Ms: minimizes the largest of their bounds,
    but not below ``target`` (no reason to drive G to extremes once that is reached)."""
    if x0 is None:
        x0 = np.zeros(sc.nx)
    t2 = target ** 2
    if len(Ms) == 1:
        b, x = _satisfice(Ms[0], sc, x0, t2, guard)
        if b >= target:
            b, x = _upper_fast(Ms[0], sc, x, guard=guard)
        if b >= target:
            return b, x
    if sc.nx == 0:
        return float(np.sqrt(max(max(sc.value_grad(x0, Mi)[0] for Mi in Ms), 0.0))), x0

    last = {}

    def vg(z):
        """(values, gradients) of every point's bound at z, computed once per iterate."""
        key = z.tobytes()
        if guard is not None:
            guard.check()
        if key not in last:
            last.clear()
            last[key] = [sc.value_grad(z[:-1], Mi) for Mi in Ms]
        return last[key]

    def cons(z):
        return np.array([z[-1] - v for v, _ in vg(z)])

    def cons_jac(z):
        return np.array([np.r_[-g, 1.0] for _, g in vg(z)])
    v0 = max(sc.value_grad(x0, Mi)[0] for Mi in Ms)
    z0 = np.r_[x0, max(v0, t2)]
    bounds = [(-30, 30)] * (sc.nb - 1) + [(-1e6, 1e6)] * len(sc.real) + [(t2, None)]
    r = so.minimize(lambda z: z[-1], z0, jac=lambda z: np.r_[np.zeros(len(z) - 1), 1.0],
                    constraints=[dict(type="ineq", fun=cons, jac=cons_jac)], bounds=bounds,
                    method="SLSQP", options=dict(maxiter=100, ftol=1e-10))
    x = r.x[:-1]
    v = max(sc.value_grad(x, Mi)[0] for Mi in Ms)    # what the scaling really gives
    if v > v0:
        x, v = x0, v0
    return float(np.sqrt(max(v, 0.0))), x


def _satisfice(M, sc: _Scaling, x0, t2: float, guard=None):
    """Scalar D-G scalings with bound below sqrt(t2), stopping as soon as there (L-BFGS on
    max(beta^2, t2)): fewer iterations, and no G driven to extremes."""
    if sc.nx == 0:
        return float(np.sqrt(max(sc.value_grad(x0, M)[0], 0.0))), x0

    def f(x):
        if guard is not None:
            guard.check()
        v, g = sc.value_grad(x, M)
        return (t2, np.zeros_like(g)) if v <= t2 else (v, g)
    v0 = sc.value_grad(x0, M)[0]
    if v0 <= t2:
        return float(np.sqrt(max(v0, 0.0))), x0
    r = so.minimize(f, x0, jac=True, method="L-BFGS-B",
                    bounds=[(-30, 30)] * (sc.nb - 1) + [(None, None)] * len(sc.real),
                    options=dict(maxiter=200, gtol=1e-10, ftol=1e-12))
    v = sc.value_grad(r.x, M)[0]
    return (float(np.sqrt(max(v, 0.0))), r.x) if v < v0 else (float(np.sqrt(max(v0, 0.0))), x0)


#: Relative error allowed in the frequency of a computed crossing (the Hamiltonian can be
#: ill-conditioned where G is large): an interval ends this much before its crossing, and a
#: crossing within it of w0 leaves no interval at all.
POSITION_RTOL = 1e-5


def _margins(cand, err):
    """How far on each side of a computed crossing it may really lie."""
    return np.maximum(np.abs(cand) * POSITION_RTOL, err) + 1e-12


def _right_end(M, level: _Level, w0) -> float:
    """Up to which frequency above w0 the scaling keeps Phi < 0 (inf: all the way)."""
    try:
        cand, err = crossings(M, level.scaling, level.beta, with_error=True)
    except ValueError:
        return w0       # no Hamiltonian: prove nothing beyond w0
    lo = cand - _margins(cand, err)
    hi = cand + _margins(cand, err)
    lo = lo[hi > w0]
    if not lo.size:
        return np.inf
    return max(float(lo.min()), w0)


def _left_end(M, level: _Level, w0) -> float:
    """Down to which frequency below w0 (w0 = inf allowed) Phi < 0 holds (-1: down to 0)."""
    try:
        cand, err = crossings(M, level.scaling, level.beta, with_error=True)
    except ValueError:
        return w0
    lo = cand - _margins(cand, err)
    hi = cand + _margins(cand, err)
    hi = hi[(lo < w0) & (hi >= 0)]
    if not hi.size:
        return -1.0
    return min(float(hi.max()), w0)
