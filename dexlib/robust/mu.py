"""Bounds of the structured singular value mu for mixed real / complex block structures.

Upper bound: the D-G scaling bound of Fan, Tits and Doyle (1991): mu(M) <= beta if there are
D > 0 commuting with Delta and Hermitian G (nonzero on the real blocks only) with

    M^H D_z M + j (G M - M^H G^H) - beta^2 D_w <= 0.

For every D, G the smallest such beta is an upper bound, so a fast local minimization over
scalar D_i, G_i (L-BFGS-B with the analytic gradient of the largest eigenvalue) gives a valid
bound at every frequency; at the peak it is refined with full Hermitian D_i, G_i by an LMI
(cvxpy + Clarabel, bisection on beta).  Real blocks get real-mu bounds: with G = 0 the bound
would be the complex one.

Lower bound: a perturbation Delta in the structure with det(I - M Delta) = 0 proves
mu >= 1 / ||Delta||.  We look for the smallest one by SLSQP (real parameters stay real),
warm-started along the frequency axis, so the bound is what an actual destabilizing Delta
attains, never an estimate.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import control as ct
import numpy as np
import scipy.linalg as sla
import scipy.optimize as so
from tqdm.auto import tqdm

from . import blocks as bl
from .budget import Deadline, as_deadline
from .lti import as_statespace
from .options import resolve_options
from .uncertain import as_m_delta


# --------------------------------------------------------------------------------------
# frequency responses
class FrequencyResponse:
    """M(j w) of a state-space system, one frequency at a time (w = inf gives D), from a
    Hessenberg form computed once, so that each evaluation costs O(n^2)."""

    def __init__(self, sys: ct.StateSpace):
        A, B, C, D = (np.asarray(M, float) for M in (sys.A, sys.B, sys.C, sys.D))
        self.D = D.astype(complex)
        self.n = A.shape[0]
        if self.n:
            self.H, Q = sla.hessenberg(A, calc_q=True)
            self.B, self.C = Q.T @ B, C @ Q
            self.I = np.eye(self.n)

    def __call__(self, w: float) -> np.ndarray:
        if self.n == 0 or np.isinf(w):
            return self.D.copy()
        # numpy's solve, not scipy's: the same LAPACK LU (bit-identical results here), but
        # scipy 1.17's batched path was seen to take 16 ms per 2 x 2 solve on a loaded machine
        # (its BLAS threads contending with the load), 140 times numpy's.  Slow weight poles
        # beside fast ones make (j w I - A) ill-conditioned; the solve is still accurate to
        # the system's own conditioning.
        return self.C @ np.linalg.solve(1j * w * self.I - self.H, self.B) + self.D


def freqresp(sys: ct.StateSpace, omega) -> np.ndarray:
    """Frequency response (len(omega), p, m) of a state-space system at s = j omega.

    Parameters
    ----------
    sys : control.StateSpace
        The system, p outputs and m inputs.
    omega : array-like of float
        Frequencies, rad/s (``inf`` gives the feedthrough D).

    Returns
    -------
    numpy.ndarray
        Complex, shape (len(omega), p, m): M(j omega_k) for each k.

    Examples
    --------
    >>> import control as ct, numpy as np
    >>> H = freqresp(ct.ss(ct.tf([1.0], [1.0, 1.0])), [0.0, 1.0])
    >>> H.shape, np.round(H[:, 0, 0], 3).tolist()
    ((2, 1, 1), [(1+0j), (0.5-0.5j)])
    """
    fr = FrequencyResponse(sys)
    out = np.empty((len(omega), sys.noutputs, sys.ninputs), complex)
    for k, w in enumerate(omega):
        out[k] = fr(w)
    return out


def default_omega(sys: ct.StateSpace, n: int = 200) -> np.ndarray:
    """0 followed by a log grid two decades beyond the system's poles and zeros."""
    p = np.abs(np.linalg.eigvals(np.asarray(sys.A, float))) if sys.nstates else np.array([1.0])
    p = p[p > 1e-12]
    lo = np.log10(p.min()) - 2 if p.size else -2
    hi = np.log10(p.max()) + 2 if p.size else 2
    return np.concatenate([[0.0], np.logspace(lo, hi, n - 1)])


# --------------------------------------------------------------------------------------
# upper bound
class _Scaling:
    """Index bookkeeping for scalar D_i, G_i scalings of one block structure."""

    def __init__(self, blocks):
        self.blocks = blocks
        self.nb = len(blocks)
        self.real = [i for i, b in enumerate(blocks) if b.kind == "real"]
        rr = bl.ranges(blocks)
        nr, nc = bl.dims(blocks)
        self.Pw = np.zeros((self.nb, nr))    # block indicator on Delta's output (M's input)
        self.Pz = np.zeros((self.nb, nc))    # on Delta's input (M's output)
        for i, (r, c) in enumerate(rr):
            self.Pw[i, r] = 1.0
            self.Pz[i, c] = 1.0
        self.E = []                          # Sigma_p x Sigma_q indicator of each real block
        for i in self.real:
            E = np.zeros((nr, nc))
            E[rr[i][0], rr[i][1]] = np.eye(blocks[i].rows)
            self.E.append(E)
        self.nx = (self.nb - 1) + len(self.real)

    def unpack(self, x):
        logd = np.concatenate([x[: self.nb - 1], [0.0]])
        return np.exp(logd), x[self.nb - 1:]

    def matrices(self, x):
        """D_z (nc x nc), D_w (nr x nr) and G (nr x nc) of the scalar scalings x."""
        d, g = self.unpack(x)
        Dz, Dw = np.diag(d @ self.Pz), np.diag(d @ self.Pw)
        G = np.zeros(Dw.shape[:1] + Dz.shape[1:], complex)
        for gi, E in zip(g, self.E):
            G = G + gi * E
        return Dz, Dw, G

    def value_grad(self, x, M):
        d, g = self.unpack(x)
        dz, dw = d @ self.Pz, d @ self.Pw
        s = 1.0 / np.sqrt(dw)
        X = (M.conj().T * dz) @ M
        GM = np.zeros_like(X)
        for gi, E in zip(g, self.E):
            GM += gi * (E @ M)
        X = X + 1j * (GM - GM.conj().T)
        H = (s[:, None] * X) * s[None, :]
        H = 0.5 * (H + H.conj().T)
        lam, U = np.linalg.eigh(H)
        u = U[:, -1]
        lmax = lam[-1]
        v = s * u
        Mv = M @ v
        grad = np.empty(self.nx)
        for i in range(self.nb - 1):
            grad[i] = -lmax * np.sum(self.Pw[i] * np.abs(u) ** 2) + d[i] * np.sum(self.Pz[i] * np.abs(Mv) ** 2)
        for k, E in enumerate(self.E):
            a = v.conj() @ (E @ Mv)
            grad[self.nb - 1 + k] = -2.0 * a.imag
        return lmax, grad


def _upper_fast(M, sc: _Scaling, x0=None, maxiter: int = 200, guard=None):
    def f(x):
        if guard is not None:   # one optimization can take seconds on a loaded machine
            guard.check()
        v, g = sc.value_grad(x, M)
        # beta^2 <= 0 already proves mu = 0 (it is unbounded below where G can grow): stop there
        return (0.0, np.zeros_like(g)) if v <= 0 else (v, g)
    zero = np.zeros(sc.nx)
    f0 = f(zero)[0]
    if x0 is not None:  # a warm start from the previous frequency, unless D = I, G = 0 is better
        fw = f(x0)[0]
        if fw < f0:
            f0 = fw
        else:
            x0 = zero
    else:
        x0 = zero
    if sc.nx == 0:  # one full block: mu is the largest singular value
        return float(np.sqrt(max(f0, 0.0))), x0
    starts = [x0] if not (sc.real and np.any(x0)) else [x0, zero]
    x, val = x0, f0
    for xs in starts:
        # with real blocks a warm start with a large G can stall L-BFGS on a kink of lambda_max
        # far above the optimum (seen: 0.845 against 0.813): the cold start is tried as well
        res = so.minimize(f, xs, jac=True, method="L-BFGS-B",
                          bounds=[(-30, 30)] * (sc.nb - 1) + [(None, None)] * len(sc.real),
                          options=dict(maxiter=maxiter, gtol=1e-10, ftol=1e-12))
        if res.fun <= val:
            x, val = res.x, res.fun
    return float(np.sqrt(max(val, 0.0))), x


class _FullScaling:
    """Full Hermitian D_i (and G_i on real blocks) on repeated scalar blocks, for the fast
    upper bound: with D_i = d_i I on delta I_r the D-G bound can sit far above real mu (a
    parameter that occurs r times is a repeated block whose best scalings are full).

    The parameter vector holds, block by block, the Cholesky factor L_i of D_i = L_i L_i^H
    (the logs of its diagonal, then the real and imaginary parts of its strict lower
    triangle; one log d_i for a full block, D_i = d_i I) and, on real blocks, the Hermitian
    G_i (its diagonal, then the real and imaginary parts of its strict lower triangle).  The
    first log of the last block is fixed at 0: the bound does not change when D and G are
    scaled together.

    Parameters
    ----------
    blocks : list of dexlib.robust.blocks.Block
        The structure.
    """

    def __init__(self, blocks):
        self.blocks = blocks
        self.nb = len(blocks)
        self.rr = bl.ranges(blocks)
        self.nr, self.nc = bl.dims(blocks)
        self.layout = []          # per block: (D slice, G slice or None, fixed first log)
        k = 0
        bounds = []
        for i, b in enumerate(blocks):
            r = b.rows
            fixed = i == self.nb - 1
            nlog = (r if b.scalar else 1) - (1 if fixed else 0)
            noff = r * (r - 1) if b.scalar else 0
            bounds += [(-15.0, 15.0)] * nlog + [(None, None)] * noff
            dsl = slice(k, k + nlog + noff)
            k += nlog + noff
            gsl = None
            if b.kind == "real":
                gsl = slice(k, k + r * r)
                bounds += [(None, None)] * (r * r)
                k += r * r
            self.layout.append((dsl, gsl, fixed, np.tril_indices(r, -1)))
        self.nx = k
        self.bounds = bounds

    def _parts(self, x):
        """Per block: (L_i, G_i or None) of the parameter vector x; L_i is the 1 x 1
        sqrt(d_i) for a full block."""
        out = []
        for b, (dsl, gsl, fixed, il) in zip(self.blocks, self.layout):
            p = x[dsl]
            r = b.rows
            m = len(il[0])
            nlog = (r if b.scalar else 1) - (1 if fixed else 0)
            logs = np.concatenate([[0.0], p[:nlog]]) if fixed else p[:nlog]
            if b.scalar:
                L = np.diag(np.exp(logs)).astype(complex)
                L[il] = p[nlog: nlog + m] + 1j * p[nlog + m:]
            else:
                L = np.exp(0.5 * logs[0]) * np.ones((1, 1), complex)
            G = None
            if gsl is not None:
                q = x[gsl]
                G = np.diag(q[:r]).astype(complex)
                low = q[r: r + m] + 1j * q[r + m:]
                G[il] = low
                G[il[1], il[0]] = low.conj()
            out.append((L, G))
        return out

    def _factors(self, parts):
        """L_w (nr x nr) and L_z (nc x nc), block diagonal, with D_w = L_w L_w^H, D_z = L_z L_z^H,
        and G (nr x nc)."""
        Lw = np.zeros((self.nr, self.nr), complex)
        Lz = np.zeros((self.nc, self.nc), complex)
        G = np.zeros((self.nr, self.nc), complex)
        for b, (r, c), (L, Gi) in zip(self.blocks, self.rr, parts):
            if b.scalar:
                Lw[r, r] = L
                Lz[c, c] = L
            else:
                Lw[r, r] = L[0, 0] * np.eye(b.rows)
                Lz[c, c] = L[0, 0] * np.eye(b.cols)
            if Gi is not None:
                G[r, c] = Gi
        return Lw, Lz, G

    def matrices(self, x):
        """The scalings of the parameter vector x.

        Returns
        -------
        (ndarray, ndarray, ndarray)
            D_z (nc x nc), D_w (nr x nr) and G (nr x nc).
        """
        Lw, Lz, G = self._factors(self._parts(x))
        return Lz @ Lz.conj().T, Lw @ Lw.conj().T, G

    def from_scalar(self, xs, sc: "_Scaling"):
        """The scalar scalings of :class:`_Scaling` (d_i I, g_i I; the last d is 1) in this
        layout: the same D and G, so the same bound.

        Parameters
        ----------
        xs : ndarray
            A parameter vector of ``sc``.
        sc : _Scaling
            The scalar scalings of the same structure.

        Returns
        -------
        ndarray
            The parameter vector here.
        """
        d, g = sc.unpack(xs)
        x = np.zeros(self.nx)
        gi = iter(g)
        for i, (b, (dsl, gsl, fixed, _)) in enumerate(zip(self.blocks, self.layout)):
            nlog = (b.rows if b.scalar else 1) - (1 if fixed else 0)
            x[dsl.start: dsl.start + nlog] = (0.5 if b.scalar else 1.0) * np.log(d[i])
            if gsl is not None:
                x[gsl.start: gsl.start + b.rows] = next(gi)
        return x

    def checked(self, x, M, max_cond: float = 1e10) -> float:
        """beta^2 of the scalings x at M, evaluated as the scalar scalings' bounds are
        (:func:`scaled_lmax`), or inf where D_w is too ill-conditioned for that to be trusted.

        Parameters
        ----------
        x : ndarray
            The scalings.
        M : ndarray
            One frequency response.
        max_cond : float
            Largest condition number of D_w accepted.

        Returns
        -------
        float
            The square of the upper bound these scalings prove (inf: none).
        """
        Dz, Dw, G = self.matrices(x)
        ev = np.linalg.eigvalsh(0.5 * (Dw + Dw.conj().T))
        if not np.all(np.isfinite(ev)) or ev.min() <= ev.max() / max_cond:
            return np.inf
        try:
            return scaled_lmax(popov_matrix(M, Dz, Dw, G, 0.0), Dw)
        except (np.linalg.LinAlgError, ValueError):
            return np.inf

    def value_grad(self, x, M, t: float = 0.0):
        """(lambda_max, gradient): beta^2 of the scalings x at M and its derivative; with
        ``t`` > 0 the smooth upper approximation t log sum exp(lambda_i / t) instead (at most
        t log n above lambda_max), whose gradient is the softmax-weighted sum of the
        eigenvalues' gradients.

        Parameters
        ----------
        x : ndarray
            The scalings.
        M : ndarray
            One frequency response.
        t : float
            Smoothing (0: lambda_max itself).

        Returns
        -------
        (float, ndarray)
            The value and its gradient with respect to x.
        """
        parts = self._parts(x)
        Lw, Lz, G = self._factors(parts)
        # D_w = L_w L_w^H is known in factored form: L_w^-1 X L_w^-H, no Cholesky of D_w
        # (which fails where rounding leaves it indefinite)
        Li = np.linalg.inv(Lw)
        N = Lz.conj().T @ M @ Li.conj().T
        K = Li @ G @ M @ Li.conj().T
        Hs = N.conj().T @ N + 1j * (K - K.conj().T)
        lam, U = np.linalg.eigh(0.5 * (Hs + Hs.conj().T))
        lmax = float(lam[-1])
        if t > 0:
            e = np.exp((lam - lmax) / t)
            wts = e / e.sum()
            val = lmax + t * float(np.log(e.sum()))
        else:
            wts = np.zeros(len(lam))
            wts[-1] = 1.0
            val = lmax
        keep = wts > 1e-14
        wts, lam, V = wts[keep], lam[keep], Li.conj().T @ U[:, keep]
        MV = M @ V
        grad = np.zeros(self.nx)
        for b, (r, c), (dsl, gsl, fixed, il), (L, Gi) in zip(self.blocks, self.rr, self.layout, parts):
            VR, MC = V[r], MV[c]
            n = b.rows
            nlog = (n if b.scalar else 1) - (1 if fixed else 0)
            if b.scalar:
                # d lambda = Re tr(Gamma dD), dD = dL L^H + L dL^H, Gamma = (Mv)(Mv)^H - lambda v v^H
                Gam = (MC * wts) @ MC.conj().T - (VR * (wts * lam)) @ VR.conj().T
                Y = Gam @ L
                gd = 2.0 * np.real(np.diag(Y)) * np.real(np.diag(L))
                grad[dsl] = np.concatenate([gd[1:] if fixed else gd, 2.0 * np.real(Y[il]), 2.0 * np.imag(Y[il])])
            elif nlog:
                grad[dsl] = np.real(L[0, 0]) ** 2 * float(np.sum(wts * (np.sum(np.abs(MC) ** 2, axis=0)
                                                                        - lam * np.sum(np.abs(VR) ** 2, axis=0))))
            if gsl is not None:
                # d lambda = -2 Im tr(dG P), P = (Mv) v^H
                P = (MC * wts) @ VR.conj().T
                Pt = P[il[1], il[0]]
                grad[gsl] = np.concatenate([-2.0 * np.imag(np.diag(P)), -2.0 * np.imag(Pt + P[il]),
                                            -2.0 * np.real(Pt - P[il])])
        return val, grad


def _repeated(blocks) -> bool:
    """Whether a real scalar block is repeated (there full scalings beat d_i I, g_i I).

    A repeated complex scalar keeps d_i I: D-K's mu-step analyses its real blocks as complex,
    and its D-step fits exactly those scalar scalings, so the mu it reports is the bound of
    the scalings it fits.

    Parameters
    ----------
    blocks : list of dexlib.robust.blocks.Block

    Returns
    -------
    bool
    """
    return any(b.scalar and b.kind == "real" and b.rows > 1 for b in blocks)


def _refine_repeated(H, up, x_scalar, sc: _Scaling, fsc: _FullScaling, guard) -> None:
    """Full scalings on the repeated real blocks, in place in ``up``, from the largest scalar
    bound down, at every frequency whose scalar bound is above the largest bound refined so
    far; below that a frequency cannot set the peak, and its scalar bound stays a valid
    (looser) upper bound.

    Parameters
    ----------
    H : numpy.ndarray
        M(j w) per frequency, shape (frequencies, p, m).
    up : numpy.ndarray
        The scalar scalings' bound per frequency; lowered in place.
    x_scalar : list of numpy.ndarray
        The scalar scalings per frequency (each refinement starts from them).
    sc, fsc : _Scaling, _FullScaling
        The scalings' bookkeeping.
    guard : dexlib.robust.budget.Deadline
        The call's hang guard.
    """
    full, peak = {}, 0.0
    for k in np.argsort(up)[::-1]:
        if up[k] <= peak:      # sorted: every frequency after this one is lower still
            break
        starts = [fsc.from_scalar(x_scalar[k], sc)]
        near = min(full, key=lambda j: abs(j - k), default=None)     # the nearest refined neighbour
        if near is not None:
            starts.append(full[near])
        bound, full[k] = _upper_full(H[k], fsc, starts, guard=guard)
        # the grid neighbours' scalar scalings: across a jump of the scalar bound (real mu
        # is discontinuous in frequency) the side below the jump holds the better start
        nb = [fsc.from_scalar(x_scalar[j], sc) for j in (k - 1, k + 1) if 0 <= j < len(up)]
        if nb:
            b2, x2 = _upper_full(H[k], fsc, nb, guard=guard)
            if b2 < bound:
                bound, full[k] = b2, x2
        up[k] = min(up[k], bound)
        peak = max(peak, up[k])
    # the frequencies that set the peak start again from their refined neighbours' scalings
    # too (a refinement's start decides how far its non-smooth descent gets)
    for k in sorted(full, key=lambda j: -up[j])[:3]:
        starts = [full[k]] + [full[j] for j in sorted(full, key=lambda j: abs(j - k))[1:3]]
        bound, xk = _upper_full(H[k], fsc, starts, guard=guard)
        if bound < up[k]:
            up[k], full[k] = bound, xk


# The smoothing schedule of :func:`_upper_full`: L-BFGS-B iterations per stage, the number of
# stages, and the first smoothing relative to the start's |lambda_max|.
SMOOTH_MAXITER, SMOOTH_STAGES, SMOOTH_T0 = 60, 2, 0.03


def _upper_full(M, fsc: _FullScaling, starts, guard=None):
    """The D-G bound with full D_i, G_i on repeated scalar blocks: (bound, x).

    lambda_max is not smooth where eigenvalues meet, and the optimum of a mu bound is usually
    such a point, where L-BFGS stalls; so the smooth t log sum exp(lambda_i / t) is minimized
    instead, with t shrinking by 10 over ``SMOOTH_STAGES`` stages (from ``SMOOTH_T0`` times
    the start's |lambda_max|), each warm-started from the last and at most ``SMOOTH_MAXITER``
    iterations.  The bound returned is what the final scalings give
    (:meth:`_FullScaling.checked`), and never more than the best start's.

    Parameters
    ----------
    M : ndarray
        One frequency response.
    fsc : _FullScaling
        The structure's full scalings.
    starts : list of ndarray
        Starting scalings; the optimization starts from the one with the smallest bound.
    guard : dexlib.robust.budget.Deadline, optional
        Hang guard.

    Returns
    -------
    (float, ndarray)
        The upper bound (inf when no start could be checked) and its scalings.

    Raises
    ------
    dexlib.robust.budget.ComputationTimeout
        When ``guard`` runs out.
    """
    vals = [fsc.checked(xs, M) for xs in starts]
    i0 = int(np.argmin(vals))
    best_x, best_v = starts[i0], vals[i0]
    if not np.isfinite(best_v):
        return np.inf, best_x
    x = best_x
    t = SMOOTH_T0 * max(abs(best_v), 1e-12)
    for _ in range(SMOOTH_STAGES):
        def f(z, t=t):
            if guard is not None:
                guard.check()
            return fsc.value_grad(z, M, t)
        res = so.minimize(f, x, jac=True, method="L-BFGS-B", bounds=fsc.bounds,
                          options=dict(maxiter=SMOOTH_MAXITER, gtol=1e-12, ftol=1e-10))
        v = fsc.checked(res.x, M)     # what the scaling really gives
        if v < best_v:
            best_x, best_v = res.x, v
        x = best_x                    # never on from scalings that could not be checked
        t *= 0.1
    return float(np.sqrt(max(best_v, 0.0))), best_x


#: The LMI bisection's relative tolerance on a frequency grid, where it runs at many points.
LMI_RTOL = 1e-3
#: The same for one constant matrix, where one bisection is the whole call: dkpy's
#: ``SsvLmiBisection`` default, so that the two bounds compare at equal accuracy.
CONSTANT_RTOL = 1e-4


def upper_lmi(M, blocks, bracket: tuple[float, float | None] = (0.0, None), rtol: float = LMI_RTOL,
              max_iter: int = 40, guard=None):
    """The D-G upper bound with full Hermitian D_i, G_i on repeated scalar blocks, by
    bisection on beta of an LMI feasibility problem (cvxpy + Clarabel).

    A solver's "feasible" is not taken on trust: the bound returned is the one that the
    scalings it returned give, evaluated here (largest generalized eigenvalue).  The
    bisection starts from ``bracket``; a lower bound of mu is a valid lower end, since no
    scaling certifies a level below mu.

    Parameters
    ----------
    M : numpy.ndarray
        The constant matrix.
    blocks : list of dexlib.robust.blocks.Block
        Its block structure.
    bracket : tuple of (float, float or None)
        ``(beta_lo, beta_hi)``, where the bisection starts: ``beta_lo`` a lower bound of mu
        (0 when none is known), ``beta_hi`` an upper bound (None: the norm of M).
    rtol : float
        The bisection stops when the bracket is narrower than ``rtol`` times its upper end.
    max_iter : int
        At most this many bisection steps.
    guard : dexlib.robust.budget.Deadline, optional
        Hang guard, checked before each LMI.

    Returns
    -------
    float
        An upper bound of mu (at most ``beta_hi``).

    Raises
    ------
    TypeError
        When ``bracket`` is not a pair.
    """
    if not (isinstance(bracket, (tuple, list)) and len(bracket) == 2):
        raise TypeError(f"upper_lmi: bracket must be a pair (beta_lo, beta_hi), got {bracket!r}")
    beta_lo, beta_hi = bracket
    import cvxpy as cp  # here, not at the top: only the LMI upper bound needs cvxpy
    M = np.asarray(M, complex)
    scale = np.linalg.norm(M, 2)
    if scale == 0:
        return 0.0
    Ms = M / scale                      # mu is homogeneous: work at unit norm
    certified = _lmi_certifier(cp, Ms, blocks)
    hi = (beta_hi / scale) if beta_hi is not None else 1.0 + 1e-9
    if hi > 2.0:
        # mu(Ms) <= sigma_max(Ms) = 1; for a tiny M, beta_hi's absolute slack over its norm
        # would overflow beta^2
        hi = 1.0 + 1e-9
    lo = min(max(beta_lo / scale, 0.0), hi)
    for _ in range(max_iter):
        if hi - lo <= rtol * hi:
            break
        if guard is not None:
            guard.check()
        mid = 0.5 * (lo + hi)
        b = certified(mid)
        if b <= mid * (1 + 1e-6):
            hi = min(hi, max(b, lo))
        else:
            lo = mid
    return float(hi * scale)


def _lmi_scalings(cp, blocks):
    """The LMI's variables: full Hermitian D_i (and G_i on real blocks) on scalar blocks, d_i I
    on full blocks, each D at least I (the bound does not change when D and G are scaled
    together).

    Parameters
    ----------
    cp : module
        cvxpy, imported by :func:`upper_lmi`.
    blocks : list of dexlib.robust.blocks.Block
        The structure.

    Returns
    -------
    tuple
        D_z, D_w and G as cvxpy expressions, the constraints on D, and per block ``(kind, D_i)``
        and ``G_i`` (None off the real blocks) for :func:`_gevp_bound`.
    """
    Dz_parts, Dw_parts, G_parts, cons, Ds, Gs = [], [], [], [], [], []
    for b in blocks:
        if b.scalar:
            Di = cp.Variable((b.rows, b.rows), hermitian=True)
            Dz_parts.append(Di)
            Dw_parts.append(Di)
            cons.append(Di >> np.eye(b.rows))
            Gi = cp.Variable((b.rows, b.rows), hermitian=True) if b.kind == "real" else None
            G_parts.append(Gi if Gi is not None else np.zeros((b.rows, b.rows)))
            Ds.append(("s", Di))
            Gs.append(Gi)
        else:
            di = cp.Variable(nonneg=True)
            cons.append(di >= 1)
            Dz_parts.append(di * np.eye(b.cols))
            Dw_parts.append(di * np.eye(b.rows))
            G_parts.append(np.zeros((b.rows, b.cols)))
            Ds.append(("f", di))
            Gs.append(None)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # cvxpy warns about numpy zeros inside bmat
        Dz, Dw, G = (cp.bmat(_blockdiag(p)) for p in (Dz_parts, Dw_parts, G_parts))
    return Dz, Dw, G, cons, Ds, Gs


def _lmi_certifier(cp, Ms, blocks):
    """The LMI feasibility problem at a level beta of Ms, as a function of beta that returns the
    bound the solver's scalings really give there (inf where it finds none).

    Parameters
    ----------
    cp : module
        cvxpy, imported by :func:`upper_lmi`.
    Ms : ndarray
        The matrix, at unit norm.
    blocks : list of dexlib.robust.blocks.Block
        The structure.

    Returns
    -------
    callable
        beta -> the certified bound (float, inf: none).
    """
    nr, _ = bl.dims(blocks)
    Dz, Dw, G, cons, Ds, Gs = _lmi_scalings(cp, blocks)
    beta2 = cp.Parameter(nonneg=True)
    L = Ms.conj().T @ Dz @ Ms + 1j * (G @ Ms - Ms.conj().T @ G.H) - beta2 * Dw
    prob = cp.Problem(cp.Minimize(0), cons + [0.5 * (L + L.H) << -1e-9 * np.eye(nr)])

    def certified(beta):
        """The bound that the solver's scalings at ``beta`` really give, or inf."""
        beta2.value = beta ** 2
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                prob.solve(solver=cp.CLARABEL)
            except (cp.SolverError, ValueError):   # ValueError: cvxpy's "data contains NaN or Inf"
                return np.inf
        if prob.status not in ("optimal", "optimal_inaccurate"):
            return np.inf
        return _gevp_bound(Ms, blocks, Ds, Gs)
    return certified


def _gevp_bound(M, blocks, Ds, Gs) -> float:
    """beta = sqrt(lambda_max(D_w^-1/2 (M^H D_z M + j(G M - M^H G^H)) D_w^-1/2)) for given
    scalings; inf if D is not positive definite."""
    nr, nc = bl.dims(blocks)
    Dz = np.zeros((nc, nc), complex)
    Dw = np.zeros((nr, nr), complex)
    G = np.zeros((nr, nc), complex)
    for (r, c), b, (kind, D), Gi in zip(bl.ranges(blocks), blocks, Ds, Gs):
        if D.value is None:
            return np.inf
        if kind == "s":
            Dz[c, c] = D.value
            Dw[r, r] = D.value
        else:
            Dz[c, c] = float(D.value) * np.eye(b.cols)
            Dw[r, r] = float(D.value) * np.eye(b.rows)
        if Gi is not None:
            G[r, c] = Gi.value
    Dw = 0.5 * (Dw + Dw.conj().T)
    if np.linalg.eigvalsh(Dw).min() <= 0:
        return np.inf
    return float(np.sqrt(max(scaled_lmax(popov_matrix(M, Dz, Dw, G, 0.0), Dw), 0.0)))


def popov_matrix(Mw, Dz, Dw, G, beta) -> np.ndarray:
    """Phi = M^H D_z M + j (G M - M^H G^H) - beta^2 D_w at one frequency (Hermitian): the
    D-G bound holds at level beta when Phi <= 0."""
    X = Mw.conj().T @ Dz @ Mw + 1j * (G @ Mw - Mw.conj().T @ G.conj().T) - beta ** 2 * Dw
    return 0.5 * (X + X.conj().T)


def scaled_lmax(Phi, Dw) -> float:
    """Largest eigenvalue of D_w^-1/2 Phi D_w^-1/2 (its sign is the sign of Phi's largest);
    with beta = 0 in Phi, the square of the bound the scalings give."""
    return float(sla.eigh(Phi, Dw, eigvals_only=True)[-1])


def _blockdiag(parts):
    rows = [p.shape[0] for p in parts]
    cols = [p.shape[1] for p in parts]
    out = []
    for i, p in enumerate(parts):
        row = []
        for j in range(len(parts)):
            row.append(p if i == j else np.zeros((rows[i], cols[j])))
        out.append(row)
    return out


# --------------------------------------------------------------------------------------
# lower bound
class _Perturbation:
    """Real parameter vector <-> Delta for the lower-bound search."""

    def __init__(self, blocks):
        self.blocks = blocks
        self.sl = []
        k = 0
        for b in blocks:
            n = 1 if b.kind == "real" else 2 if b.kind == "complex" else 2 * (b.rows + b.cols)
            self.sl.append(slice(k, k + n))
            k += n
        self.n = k
        self.complex_only = all(b.kind != "real" for b in blocks)

    def values(self, x):
        vals = []
        for b, s in zip(self.blocks, self.sl):
            p = x[s]
            if b.kind == "real":
                vals.append(p[0])
            elif b.kind == "complex":
                vals.append(p[0] + 1j * p[1])
            else:
                a = p[: 2 * b.rows].reshape(2, -1)
                c = p[2 * b.rows:].reshape(2, -1)
                vals.append(np.outer(a[0] + 1j * a[1], (c[0] + 1j * c[1]).conj()))
        return vals

    def block_norms_sq(self, x):
        out = []
        for b, s in zip(self.blocks, self.sl):
            p = x[s]
            if b.scalar:
                out.append(p @ p)
            else:
                out.append(p[: 2 * b.rows] @ p[: 2 * b.rows])   # ||a||^2, with ||b|| = 1
        return np.array(out)

    def full_unit(self, x):
        out = []
        for b, s in zip(self.blocks, self.sl):
            if not b.scalar:
                p = x[s]
                out.append(p[2 * b.rows:] @ p[2 * b.rows:] - 1.0)
        return np.array(out)

    def random(self, rng, scale):
        x = rng.normal(size=self.n)
        for b, s in zip(self.blocks, self.sl):
            if b.kind == "real":
                x[s] = scale * rng.choice([-1.0, 1.0]) * rng.uniform(0.5, 1.0)
            elif b.kind == "complex":
                x[s] *= scale / np.linalg.norm(x[s])
            else:
                x[s][: 2 * b.rows] *= scale / np.linalg.norm(x[s][: 2 * b.rows])
                x[s][2 * b.rows:] /= np.linalg.norm(x[s][2 * b.rows:])
        return x


def _det_adj(A):
    """det(A) and adj(A) (the adjugate, well defined for singular A) through the SVD."""
    U, sv, Vh = np.linalg.svd(A)
    ph = np.linalg.det(U) * np.linalg.det(Vh)
    # product of all singular values but the i-th, without dividing by a zero one
    left = np.concatenate([[1.0], np.cumprod(sv[:-1])])
    right = np.concatenate([np.cumprod(sv[::-1][:-1])[::-1], [1.0]])
    return ph * np.prod(sv), ph * (Vh.conj().T * (left * right)) @ U.conj().T


class _DetGrad:
    """det(I - M Delta(x)) and its gradient in the real parameters x of ``pert``; the last
    point's pair is kept, since SLSQP asks for a constraint and its Jacobian at the same point.

    Parameters
    ----------
    M : ndarray
        One frequency response (or constant matrix).
    pert : _Perturbation
        The block structure's parameterization.
    """

    def __init__(self, M, pert: _Perturbation):
        self.M, self.pert = M, pert
        self.rr = bl.ranges(pert.blocks)
        self.I = np.eye(M.shape[0])
        self._key, self._val = None, None

    def __call__(self, x):
        """(det, gradient) at x; the gradient is complex, d det / d x."""
        key = x.tobytes()
        if key == self._key:
            return self._val
        pert = self.pert
        Delta = bl.assemble(pert.blocks, pert.values(x))
        dA, adj = _det_adj(self.I - self.M @ Delta)
        W = adj @ self.M                              # d det = -tr(W dDelta)
        g = np.zeros(pert.n, complex)
        for b, (r, c), sl in zip(pert.blocks, self.rr, pert.sl):
            Wb = W[c, r]
            if b.kind == "real":
                g[sl] = -np.trace(Wb)
            elif b.kind == "complex":
                t = -np.trace(Wb)
                g[sl] = [t, 1j * t]
            else:
                p = x[sl]
                a = p[: b.rows] + 1j * p[b.rows: 2 * b.rows]
                bb = p[2 * b.rows: 2 * b.rows + b.cols] + 1j * p[2 * b.rows + b.cols:]
                ga = -(bb.conj() @ Wb)                # d/da_re
                gb = -(Wb @ a)                        # d/db_re
                g[sl] = np.concatenate([ga, 1j * ga, gb, -1j * gb])
        self._key, self._val = key, (dA, g)
        return dA, g


def _singular_constraint(det_grad: _DetGrad, real_problem: bool) -> dict:
    """SLSQP's equality det(I - M Delta) = 0 on z = [t, x]: its real part alone for a real
    problem (real M, real blocks), where the determinant is real."""
    def eq(z):
        dA = det_grad(z[1:])[0]
        return np.array([dA.real]) if real_problem else np.array([dA.real, dA.imag])

    def eq_jac(z):
        g = det_grad(z[1:])[1]
        rows = [np.r_[0.0, g.real]] if real_problem else [np.r_[0.0, g.real], np.r_[0.0, g.imag]]
        return np.array(rows)
    return dict(type="eq", fun=eq, jac=eq_jac)


def _norm_constraints(pert: _Perturbation) -> list:
    """SLSQP's constraints on z = [t, x]: every block's norm at most t, and (for full blocks
    Delta_i = a b^H) ||b|| = 1."""
    blocks = pert.blocks

    def nrm(z):
        return z[0] ** 2 - pert.block_norms_sq(z[1:])

    def nrm_jac(z):
        J = np.zeros((len(blocks), len(z)))
        J[:, 0] = 2 * z[0]
        for i, (b, sl) in enumerate(zip(blocks, pert.sl)):
            idx = np.arange(sl.start, sl.stop) + 1
            if not b.scalar:
                idx = idx[: 2 * b.rows]
            J[i, idx] = -2 * z[idx]
        return J
    cons = [dict(type="ineq", fun=nrm, jac=nrm_jac)]
    if any(not b.scalar for b in blocks):
        def unit_jac(z):
            rows = []
            for b, sl in zip(blocks, pert.sl):
                if not b.scalar:
                    r = np.zeros(len(z))
                    idx = np.arange(sl.start + 2 * b.rows, sl.stop) + 1
                    r[idx] = 2 * z[idx]
                    rows.append(r)
            return np.array(rows)
        cons.append(dict(type="eq", fun=lambda z: pert.full_unit(z[1:]), jac=unit_jac))
    return cons


def _lower_local(M, pert: _Perturbation, x0, maxiter: int = 100):
    """Smallest-norm Delta with det(I - M Delta) = 0 near x0 (SLSQP with analytic
    gradients); returns (mu_lower, x), mu_lower = 0 when no such Delta was found."""
    real_problem = all(b.kind == "real" for b in pert.blocks) and \
        np.abs(M.imag).max() <= 1e-14 * max(np.abs(M).max(), 1e-300)
    det_grad = _DetGrad(M, pert)
    t0 = np.sqrt(max(pert.block_norms_sq(x0).max(), 1e-30))
    z0 = np.concatenate([[t0], x0])
    cons = [_singular_constraint(det_grad, real_problem)] + _norm_constraints(pert)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = so.minimize(lambda z: z[0], z0, jac=lambda z: np.r_[1.0, np.zeros(len(z) - 1)],
                              constraints=cons, method="SLSQP", options=dict(maxiter=maxiter, ftol=1e-12))
        x = res.x[1:]
    except (ValueError, np.linalg.LinAlgError):
        return 0.0, x0
    nrm_x = np.sqrt(pert.block_norms_sq(x).max())
    dA = det_grad(x)[0]
    ok = abs(dA) < 1e-8 * max(1.0, np.abs(M).max()) and nrm_x > 0 and \
        (pert.full_unit(x).size == 0 or np.abs(pert.full_unit(x)).max() < 1e-8)
    return (1.0 / nrm_x, x) if ok else (0.0, x)


def _single_block(M, pert: _Perturbation):
    """The smallest destabilizing Delta with one block alone nonzero, for every block: exact
    and cheap (an eigenvalue or singular value of M's diagonal block), and a function of M
    alone, so that it gives every frequency the same floor whatever the grid around it.

    A real scalar block delta I_r singularizes I - M Delta at delta = 1 / lambda for a real
    eigenvalue lambda of its diagonal block M_ii (none when M_ii has no real eigenvalue, as at
    most frequencies where M is complex); a complex scalar at 1 / lambda for any eigenvalue;
    a full block at norm 1 / sigma_max(M_ii) (Delta = v u^H / sigma).  Each candidate is
    kept only when det(I - M Delta) vanishes to the tolerance of :func:`_lower_local`.

    Parameters
    ----------
    M : ndarray
        One frequency response (or constant matrix).
    pert : _Perturbation
        The block structure's parameterization.

    Returns
    -------
    (float, ndarray or None)
        The lower bound 1 / ||Delta|| (0 without a candidate) and its parameter vector.
    """
    blocks = pert.blocks
    I = np.eye(M.shape[0])
    tol = 1e-8 * max(1.0, np.abs(M).max())
    best, xb = 0.0, None
    for b, (r, c), sl in zip(blocks, bl.ranges(blocks), pert.sl):
        Mi = M[c, r]
        cands = []
        if b.scalar:
            for lam in np.linalg.eigvals(Mi):
                if abs(lam) <= 1e-300:
                    continue
                if b.kind == "real":
                    if abs(lam.imag) <= 1e-12 * abs(lam):
                        cands.append((abs(lam.real), [1.0 / lam.real]))
                else:
                    d = 1.0 / lam
                    cands.append((abs(lam), [d.real, d.imag]))
        else:
            U, S, Vh = np.linalg.svd(Mi)
            if S[0] > 1e-300:
                a, u = Vh[0].conj() / S[0], U[:, 0]
                cands.append((S[0], list(a.real) + list(a.imag) + list(u.real) + list(u.imag)))
        for mu, p in cands:
            if mu <= best:
                continue
            x = np.zeros(pert.n)
            x[sl] = p
            if abs(_det_adj(I - M @ bl.assemble(blocks, pert.values(x)))[0]) < tol:
                best, xb = float(mu), x
    return best, xb


def _block_alignment(b, ai, wi):
    """Block ``b``'s part of the unit-norm Q that maximizes Re(w_i^H Q_i a_i): the unit
    vectors (w_i / ||w_i||, a_i / ||a_i||) of Q_i = w_i a_i^H / (||w_i|| ||a_i||) for a full
    block, the phase conj(w_i^H a_i) / |w_i^H a_i| for a complex scalar."""
    if b.kind == "full":
        return wi / max(np.linalg.norm(wi), 1e-300), ai / max(np.linalg.norm(ai), 1e-300)
    t = np.vdot(wi, ai)
    return np.conj(t) / abs(t) if abs(t) > 1e-300 else 1.0


def _align(pert: _Perturbation, rr, a, w, lam: complex = 1.0):
    """The parameter vector of Q / lam, Q aligned to (a, w) block by block (:func:`_block_alignment`)."""
    x = np.zeros(pert.n)
    for b, (r, c), sl in zip(pert.blocks, rr, pert.sl):
        al = _block_alignment(b, a[c], w[r])
        if b.kind == "full":
            u, v = al[0] / lam, al[1]
            x[sl] = np.concatenate([u.real, u.imag, v.real, v.imag])
        else:
            q = al / lam
            x[sl] = [q.real, q.imag]
    return x


def _aligned(blocks, rr, a, w, Q):
    """:func:`_align`'s Q itself, written into ``Q`` (the power iteration's inner step)."""
    for b, (r, c) in zip(blocks, rr):
        al = _block_alignment(b, a[c], w[r])
        Q[r, c] = np.outer(al[0], al[1].conj()) if b.kind == "full" else al * np.eye(b.rows)
    return Q


def _lower_power(M, pert: _Perturbation, rng, starts: int = 2, maxiter: int = 100, d=None):
    """The power iteration of Packard and Doyle (Automatica 1993, Sec. 7) for a structure of
    complex blocks: alternate M b = beta a, b = Q a, M^H Q^H w = beta w with Q aligned to
    (a, w), whose fixed points are the local maxima of rho(Q M) over unit-norm structured Q.

    Each start ends with Q from its last iterate; Delta = Q / lambda, lambda the eigenvalue
    of Q M of largest modulus, makes I - M Delta singular whether or not the iteration has
    converged, so 1 / ||Delta|| = |lambda| is a lower bound after the same check of
    det(I - M Delta) as :func:`_lower_local`'s.  Starts: M's top right singular vector, then
    ``starts`` random pairs (b, w).

    Returns
    -------
    (float, ndarray or None)
        The lower bound (0 without one) and its parameter vector.
    """
    rr = bl.ranges(pert.blocks)
    n = M.shape[1]
    Mh = M.conj().T
    I = np.eye(M.shape[0])
    tol = 1e-8 * max(1.0, np.abs(M).max())
    inits = []
    if d is not None:   # the upper bound's scalings: top singular pair of Dz^1/2 M Dw^-1/2
        sz, sw = np.ones(M.shape[0]), np.ones(n)
        for di, (r, c) in zip(d, rr):
            sz[c], sw[r] = np.sqrt(di), np.sqrt(di)
        _, _, Vh = np.linalg.svd(sz[:, None] * M / sw[None, :])
        inits.append((Vh[0].conj() / sw, Vh[0].conj() * sw))
    v0 = np.linalg.svd(M)[2][0].conj()
    inits += [(v0, v0)] + [tuple(rng.normal(size=(2, n)) + 1j * rng.normal(size=(2, n))) for _ in range(starts)]
    best, xb = 0.0, None
    Q = np.zeros((n, M.shape[0]), complex)
    for b, w in inits:
        b, w = b / np.linalg.norm(b), w / np.linalg.norm(w)
        beta_old = 0.0
        for _ in range(maxiter):
            a = M @ b
            aq, wq = a, w                 # Q's own pair, for Delta = Q / lambda below
            Q = _aligned(pert.blocks, rr, a, w, Q)
            b, w = Q @ a, Mh @ (Q.conj().T @ w)
            beta, nw = np.linalg.norm(b), np.linalg.norm(w)
            if beta <= 1e-300 or nw <= 1e-300:
                break
            b, w = b / beta, w / nw
            if abs(beta - beta_old) <= 1e-9 * beta:
                break
            beta_old = beta
        ev = np.linalg.eigvals(Q @ M)
        lam = ev[np.argmax(np.abs(ev))]
        if abs(lam) <= max(best, 1e-300):
            continue
        x = _align(pert, rr, aq, wq, lam)
        if abs(_det_adj(I - M @ bl.assemble(pert.blocks, pert.values(x)))[0]) < tol:
            best, xb = float(abs(lam)), x
    return best, xb


#: With complex blocks only, a lower bound within this fraction of the upper bound ends the
#: search after the power iteration (polished by one local search from its Delta); a wider
#: gap falls back to the local searches from random starts.
POWER_GAP = 0.01


@dataclass(frozen=True, eq=False)
class _UpperAt:
    """The upper bound at one frequency, as the lower-bound search (:func:`_lower`) uses it.

    Attributes
    ----------
    mu : float or None
        The bound (None: not known); it ends the search early and scales its random starts.
    d : numpy.ndarray or None
        Its scalar D-scales per block (None: none), which start the power iteration.
    """

    mu: float | None = None
    d: np.ndarray | None = None


def _lower(M, pert, rng, x_warm=None, upper: _UpperAt = _UpperAt(), starts: int = 2):
    """The largest lower bound found near ``x_warm`` and from ``starts`` random starts (the power
    iteration first for complex blocks): (mu_lower, x), mu_lower = 0 without one."""
    mu_up, d = upper.mu, upper.d
    best, xb = 0.0, None
    if pert.complex_only:
        best, xb = _lower_power(M, pert, rng, starts=2 if starts > 1 else 0, d=d)
        if mu_up is not None and xb is not None and best < (1 - LMI_RTOL) * mu_up:
            # the power iteration stops at a local maximum of rho(Q M); the local search
            # from its Delta often leaves it (seen: 5.379 -> 5.823, upper bound 5.862)
            mu, x = _lower_local(M, pert, xb)
            if mu > best:
                best, xb = mu, x
        if mu_up is not None and best >= (1 - POWER_GAP) * mu_up:
            return best, xb
    # Along the frequency axis (starts <= 1) a short search suffices: where a real solution
    # exists the neighbour's is close; where none exists, more iterations do not find one.
    maxiter = 30 if starts <= 1 else 100
    if x_warm is not None and starts <= 1:
        mu, x = _lower_local(M, pert, x_warm, maxiter)
        if mu > 0:
            return (mu, x) if mu >= best else (best, xb)
    cands = [x for x in (x_warm, xb) if x is not None]
    scale = 1.0 / mu_up if mu_up and mu_up > 0 else 1.0
    # The D-G bound can sit far above real mu, so start at norms from 1/3 to 30 times 1/mu_up.
    cands += [pert.random(rng, scale * 10 ** rng.uniform(-0.5, 1.5)) for _ in range(starts)]
    if starts > 1:  # one block at a time: the worst case often needs only one parameter
        for i in range(len(pert.blocks)):
            for sgn in (1.0, -1.0):
                x0 = 1e-3 * pert.random(rng, scale)
                x0[pert.sl[i]] = sgn * pert.random(rng, scale * 2.0)[pert.sl[i]]
                cands.append(x0)
    for x0 in cands:
        mu, x = _lower_local(M, pert, x0, maxiter)
        if mu > best:
            best, xb = mu, x
    return best, xb


# --------------------------------------------------------------------------------------
@dataclass
class MuResult:
    """Bounds of mu on a frequency grid (or for one matrix, then ``omega`` is None).

    Attributes
    ----------
    omega : numpy.ndarray or None
        The frequencies, rad/s; None for a constant matrix.
    upper, lower : numpy.ndarray
        Upper and lower bound of mu at each frequency (one entry for a constant matrix).
        ``lower`` is 0 where no destabilizing Delta was found or none was sought; ``upper``
        is raised to at least ``lower``.
    peak_upper : float
        The largest upper bound: over the grid, at w = inf (M(j inf) = D), and never below
        ``peak_lower``.
    peak_lower : float
        The largest lower bound found (on the grid, between grid points near the peak, or at
        w = inf); 0 when none was found.
    peak_omega : float or None
        Frequency of ``peak_upper``, rad/s (inf: at M(j inf) = D); None for a constant matrix.
    delta : numpy.ndarray or None
        Delta in the structure with det(I - M(j w) Delta) = 0 and ||Delta|| = 1 / peak_lower;
        None when ``peak_lower`` is 0.
    delta_omega : float or None
        The frequency at which ``delta`` does that, rad/s; None without ``delta`` or for a
        constant matrix.
    dscales : numpy.ndarray
        Shape (frequencies, blocks): at each frequency the scalar D-scale d_i of each block
        of the fast upper bound (the last block's d is 1).

    Examples
    --------
    >>> import control as ct
    >>> r = mussv(ct.tf([2.0], [1.0, 1.0]), [[-1, 0]], [0.0, 1.0, 10.0])
    >>> r.upper.round(3).tolist(), r.peak_omega, r.delta_omega
    ([2.0, 0.0, 0.0], 0.0, 0.0)
    """

    omega: np.ndarray | None
    upper: np.ndarray
    lower: np.ndarray
    peak_upper: float
    peak_lower: float
    peak_omega: float | None            #: frequency of peak_upper, rad/s (inf: at M(j inf) = D)
    delta: np.ndarray | None            #: Delta with det(I - M(j w) Delta) = 0, ||Delta|| = 1/peak_lower
    delta_omega: float | None           #: the frequency at which ``delta`` does that
    dscales: np.ndarray = field(default=None, repr=False)  #: per frequency, d_i of each block (last = 1)

    def __str__(self):
        def at(w):
            if w is None:
                return ""
            return " at w = inf (M(j inf) = D: the loop loses well-posedness)" if np.isinf(w) else f" at {w:.4g} rad/s"
        s = f"mu <= {self.peak_upper:.4g}{at(self.peak_omega)}"
        if self.peak_lower > 0:
            s += (f"; mu >= {self.peak_lower:.4g}: a Delta of norm {1 / self.peak_lower:.4g} makes "
                  f"I - M Delta singular{at(self.delta_omega)}")
        return s


@dataclass(frozen=True)
class MussvOptions:
    """The settings of :func:`mussv`; each field is also a keyword of ``mussv``.

    Attributes
    ----------
    refine : bool
        Tighten the upper bound at the peak with full D, G scalings (LMI).
    lower : bool or "peak"
        Compute lower bounds (and the perturbation achieving them) at every frequency, or
        only near the peak of the upper bound (``"peak"``, faster).
    seed : int
        Seed of the random starts of the lower-bound search.
    peak_search : bool
        Search the frequency axis near the largest bounds (real mu is discontinuous in
        frequency: a grid alone can miss its peak).
    timeout : float or dexlib.robust.budget.Deadline, optional
        Hang guard (the work itself is bounded by the grid and iteration counts).
    pointwise : bool
        Accept an unstable system: the bounds are then of M(jw) at each frequency, which
        says nothing about robust stability (the loop is unstable at Delta = 0).
    progress : bool
        Show a tqdm bar over the grid's passes (upper bounds, then lower bounds).  It changes
        nothing in the result.

    Examples
    --------
    >>> MussvOptions(lower="peak", seed=3)
    MussvOptions(refine=True, lower='peak', seed=3, peak_search=True, timeout=None, pointwise=False, progress=False)
    """

    refine: bool = True
    lower: bool | str = True
    seed: int = 0
    peak_search: bool = True
    timeout: float | Deadline | None = None
    pointwise: bool = False
    progress: bool = False


def mussv(M, blk=None, omega=None, *, options: MussvOptions | None = None, **overrides) -> MuResult:
    """Bounds of the structured singular value of M with respect to the structure ``blk``.

    At each frequency the upper bound is the D-G scaling bound: scalar D_i, G_i by L-BFGS-B
    and, where a scalar block is repeated (a parameter that occurs several times), full
    Hermitian D_i, G_i as well (the scalar ones alone can leave the real-mu bound near the
    complex one), then the LMI at the largest bounds (``refine``).  The lower bound at each
    frequency is an actual Delta that makes I - M Delta singular; every frequency gets at
    least the smallest one-block destabilizer (exact, and independent of the grid around
    it), and the searches from neighbouring frequencies can only raise it.  With complex
    blocks only, the search is the power iteration of Packard and Doyle (1993), polished by
    one local search from its Delta; random local searches run only where the bracket stays
    wider than 1%.  For a constant M with complex blocks the lower bound comes first, and the
    LMI runs only where the bracket is wider than the LMI's own tolerance.

    For real parameters, use :func:`~dexlib.robust.robstab` for the robust stability margin,
    not the peak of this grid: real mu is discontinuous in frequency (it jumps where M(jw)
    turns real, or sits in a peak narrower than any grid step), so the bounds here hold at the
    grid's points only.  ``robstab`` proves its lower bound over the whole frequency axis
    and gives an actual destabilizing Delta as its upper bound; this function is for mu as a
    function of frequency (where robustness is worst, D-scales for D-K iteration, complex
    and mixed structures of robust performance).

    Parameters
    ----------
    M : array (constant matrix), control.StateSpace or TransferFunction, or an
        :class:`~dexlib.robust.uncertain.UncertainSystem` (its loop seen by Delta and its block
        structure, :func:`~dexlib.robust.uncertain.lftdata`; then no ``blk``)
        The system that Delta sees (Delta closes M's outputs to its inputs).
    blk : array-like
        MATLAB-style block rows (see :mod:`dexlib.robust.blocks`).
    omega : array, optional
        Frequencies, rad/s, for a system (default: 0 and a 200-point log grid).
    options : MussvOptions, optional
        The settings (default ``MussvOptions()``).
    **overrides
        Any field of :class:`MussvOptions`, by keyword (``mussv(M, blk, omega, lower="peak")``).

    Returns
    -------
    MuResult
        The bounds on the grid, their peaks and the destabilizing Delta of the peak lower
        bound.

    Raises
    ------
    ValueError
        For a non-finite M, an empty or non-finite ``omega``, a discrete-time system, or an
        unstable system without ``pointwise``.
    TypeError
        For a keyword that is not a field of :class:`MussvOptions`.
    dexlib.robust.budget.ComputationTimeout
        When ``timeout`` runs out.

    Examples
    --------
    A constant diagonal matrix and two complex scalars: mu is the largest entry.

    >>> import numpy as np
    >>> r = mussv(np.array([[0.5, 0.0], [0.0, 0.25]]), [[1, 0], [1, 0]])
    >>> round(r.peak_upper, 6), round(r.peak_lower, 6)
    (0.5, 0.5)

    The settings as one record, or any of its fields by keyword: the same call.

    >>> opts = MussvOptions(lower=False)
    >>> mussv(np.diag([0.5, 0.25]), [[1, 0], [1, 0]], options=opts).peak_lower
    0.0
    >>> mussv(np.diag([0.5, 0.25]), [[1, 0], [1, 0]], lower=False).peak_lower
    0.0
    >>> import control as ct
    >>> print(mussv(ct.tf([2.0], [1.0, 1.0]), [[-1, 0]], [0.0, 1.0]))
    mu <= 2 at 0 rad/s; mu >= 2: a Delta of norm 0.5 makes I - M Delta singular at 0 rad/s
    """
    opts = resolve_options(MussvOptions, options, overrides, "mussv")
    refine, lower = opts.refine, opts.lower
    guard = as_deadline(opts.timeout, "mussv")
    M, blk, blocks = _mu_input(M, blk, opts.pointwise)
    st = _Structure.of(blocks)
    rng = np.random.default_rng(opts.seed)
    if not isinstance(M, ct.StateSpace):
        return _mussv_constant(M, st, refine, lower, rng, guard)
    g = _grid_of(M, omega, st)
    _grid_passes(g, st, lower, rng, guard, opts.progress)
    if lower is True and opts.peak_search:
        lo_extra, w_extra, x_extra = _peak_lower(M, g, st.pert, rng, guard)
    else:
        lo_extra, w_extra, x_extra = 0.0, None, None
    if refine:
        _refine_grid_lmi(g, blocks, guard)
    peak_w = g.omega[int(np.argmax(g.up))]
    peak_up = float(g.up.max())
    # A lower bound's perturbation zeroes det(I - M Delta) only to a tolerance, and real mu
    # jumps where M(j w) is nearly real: an upper bound below it is raised (still valid).
    up = np.maximum(g.up, g.lo)
    peak_up = max(peak_up, float(g.lo.max()))
    kl = int(np.argmax(g.lo))
    peak_lo, d_w, d_x = float(g.lo[kl]), g.omega[kl], g.xs[kl]
    if lo_extra > peak_lo:
        peak_lo, d_w, d_x = lo_extra, w_extra, x_extra
    # omega = infinity: M(j inf) = D, where the loop can lose well-posedness.
    Dm = np.asarray(M.D, complex)
    if np.any(Dm):
        inf = mussv(Dm, blk, refine=refine, lower=lower, seed=opts.seed, timeout=guard)
        if inf.peak_upper > peak_up:
            peak_up, peak_w = inf.peak_upper, np.inf
        if inf.peak_lower > peak_lo:
            peak_lo, d_w, delta_inf = inf.peak_lower, np.inf, inf.delta
    # a lower bound found between grid points (or at infinity) can exceed every grid upper
    # bound: the peak upper bound is no bound below it
    peak_up = max(peak_up, peak_lo)
    delta = (delta_inf if d_w == np.inf else bl.assemble(blocks, st.pert.values(d_x))) if peak_lo > 0 else None
    return MuResult(g.omega, up, g.lo, peak_up, peak_lo, float(peak_w), delta,
                    None if delta is None else float(d_w), g.ds)


@dataclass(frozen=True, eq=False)
class _Structure:
    """A block structure with the bookkeeping of its bounds.

    Attributes
    ----------
    blocks : list of dexlib.robust.blocks.Block
        The structure.
    sc : _Scaling
        Its scalar scalings (the fast upper bound).
    fsc : _FullScaling or None
        Its full scalings, only where a real scalar block is repeated (:func:`_repeated`).
    pert : _Perturbation
        Its perturbations' parameterization (the lower bound).
    """

    blocks: list
    sc: _Scaling
    fsc: _FullScaling | None
    pert: _Perturbation

    @classmethod
    def of(cls, blocks) -> _Structure:
        """The bookkeeping of ``blocks``."""
        # a repeated scalar block needs full scalings: d_i I, g_i I alone can leave the bound near
        # the complex one at frequencies the LMI refinement (_refine_grid_lmi) never visits
        fsc = _FullScaling(blocks) if _repeated(blocks) else None
        return cls(blocks, _Scaling(blocks), fsc, _Perturbation(blocks))


@dataclass(frozen=True, eq=False)
class _Grid:
    """:func:`mussv`'s bounds on a frequency grid; its passes fill the arrays in place.

    Attributes
    ----------
    omega : numpy.ndarray
        The frequencies, rad/s.
    H : numpy.ndarray
        M(j omega), shape (frequencies, p, m).
    up, lo : numpy.ndarray
        The upper and lower bound per frequency.
    ds : numpy.ndarray
        Shape (frequencies, blocks): the fast upper bound's scalar D-scales.
    xs : list
        Per frequency the lower bound's parameter vector (None: none found).
    """

    omega: np.ndarray
    H: np.ndarray
    up: np.ndarray
    lo: np.ndarray
    ds: np.ndarray
    xs: list


def _mu_input(M, blk, pointwise: bool):
    """(M, blk, blocks) of mussv's arguments: an UncertainSystem split into its loop and
    structure, a system checked finite and (unless ``pointwise``) stable, a matrix finite."""
    M, blk = as_m_delta(M, blk, "mussv")
    if blk is None:
        raise ValueError("mussv: give the block structure blk (or an UncertainSystem, which carries it)")
    blocks = bl.parse_blk(blk)
    if isinstance(M, (ct.StateSpace, ct.TransferFunction)):
        M = as_statespace(M, "mussv")
        if not all(np.all(np.isfinite(np.asarray(X, float))) for X in (M.A, M.B, M.C, M.D)):
            raise ValueError("mussv: the system's matrices must be finite")
        if M.nstates and not pointwise and np.linalg.eigvals(np.asarray(M.A, float)).real.max() >= 0:
            raise ValueError("mussv: the system is unstable, so its mu bounds say nothing about robust "
                             "stability; pass pointwise=True for the bounds of M(jw) alone")
    elif not np.all(np.isfinite(np.asarray(M, complex))):
        raise ValueError("mussv: M must be finite")
    return M, blk, blocks


def _mussv_constant(M, st: _Structure, refine, lower, rng, guard) -> MuResult:
    """:func:`mussv` of one constant matrix."""
    M = np.asarray(M, complex)
    if M.ndim != 2:
        raise ValueError(f"mussv: a constant M must be a 2-D matrix, got an array of shape {M.shape} "
                         f"(for one frequency response of shape (n, p, m), call mussv on each M[k])")
    bl.check_shape(M, st.blocks)
    sc, fsc, pert = st.sc, st.fsc, st.pert
    up, x = _upper_fast(M, sc)
    if fsc is not None:
        up = min(up, _upper_full(M, fsc, [fsc.from_scalar(x, sc)], guard=guard)[0])
    # With complex blocks alone the lower bound comes first: where it meets the upper
    # bound to the LMI's own tolerance the LMI cannot tighten it, and elsewhere it
    # brackets the LMI's bisection from below.
    lmi_first = refine and not (lower and pert.complex_only)
    if lmi_first:
        up = min(up, upper_lmi(M, st.blocks, (0.0, up * (1 + 1e-9) + 1e-14), guard=guard, rtol=CONSTANT_RTOL))
    lo, xl = (0.0, None)
    if lower:
        lo, xl = _lower(M, pert, rng, upper=_UpperAt(up, sc.unpack(x)[0]), starts=24)
        l1, x1 = _single_block(M, pert)
        if l1 > lo:
            lo, xl = l1, x1
    if refine and not lmi_first and up - lo > LMI_RTOL * up:
        up = min(up, upper_lmi(M, st.blocks, (lo, up * (1 + 1e-9) + 1e-14), guard=guard,
                               rtol=CONSTANT_RTOL))
    up = max(up, lo)  # see the note in mussv
    delta = bl.assemble(st.blocks, pert.values(xl)) if lo > 0 else None
    return MuResult(None, np.array([up]), np.array([lo]), float(up), float(lo), None, delta, None,
                    np.array([sc.unpack(x)[0]]))


def _grid_of(M: ct.StateSpace, omega, st: _Structure) -> _Grid:
    """The grid of ``omega`` (default :func:`default_omega`), checked, with M's frequency
    response on it and every bound 0."""
    bl.check_shape(np.zeros((M.noutputs, M.ninputs)), st.blocks)
    omega = default_omega(M) if omega is None else np.asarray(omega, float).ravel()
    if omega.size == 0 or not np.all(np.isfinite(omega)) or omega.min() < 0:
        raise ValueError(f"mussv: omega must be a non-empty array of finite frequencies >= 0 rad/s, "
                         f"got {omega!r}")
    n = len(omega)
    return _Grid(omega, freqresp(M, omega), np.zeros(n), np.zeros(n), np.zeros((n, st.sc.nb)), [None] * n)


def _grid_passes(g: _Grid, st: _Structure, lower, rng, guard, progress: bool) -> None:
    """The upper bounds, then the lower bounds, over the grid (in place in ``g``), with a
    progress bar over both passes: they are what can take long."""
    with tqdm(total=len(g.omega) * (2 if lower is True else 1), desc="mussv", unit="w",
              disable=not progress) as bar:
        _grid_upper(g, st, guard, bar)
        _grid_lower(g, st, lower, rng, guard, bar)


def _grid_upper(g: _Grid, st: _Structure, guard, bar) -> None:
    """The fast upper bound at each frequency, warm-started from the previous one, then the
    full scalings on repeated real blocks; into ``g.up`` and ``g.ds``."""
    x = None
    x_scalar = [None] * len(g.omega)
    for k in range(len(g.omega)):
        g.up[k], x = _upper_fast(g.H[k], st.sc, x, guard=guard)
        g.ds[k] = st.sc.unpack(x)[0]
        x_scalar[k] = x
        bar.update(1)
    if st.fsc is not None:
        _refine_repeated(g.H, g.up, x_scalar, st.sc, st.fsc, guard)


def _grid_lower(g: _Grid, st: _Structure, lower, rng, guard, bar) -> None:
    """The lower bounds of ``lower`` (True: every frequency, warm-started along the axis;
    "peak": the three largest upper bounds; False: none) into ``g.lo`` and ``g.xs``."""
    pert = st.pert
    if lower == "peak":  # only where it matters: near the largest upper bounds
        for k in np.argsort(g.up)[::-1][:3]:
            guard.check()
            g.lo[k], g.xs[k] = _lower(g.H[k], pert, rng, None, _UpperAt(g.up[k], g.ds[k]), starts=4)
    elif lower:
        xw = None
        for k in range(len(g.omega)):
            guard.check()
            g.lo[k], xk = _lower(g.H[k], pert, rng, xw, _UpperAt(g.up[k], g.ds[k]), starts=1)
            if g.lo[k] > 0:
                xw = xk
                g.xs[k] = xk
            bar.update(1)
    if lower:
        # every frequency's floor, whatever the grid: the searches above start from the
        # neighbour's solution or from random points, and one of them alone can miss a
        # one-parameter destabilizer that another grid's search finds
        for k in range(len(g.omega)):
            l1, x1 = _single_block(g.H[k], pert)
            if l1 > g.lo[k]:
                g.lo[k], g.xs[k] = l1, x1


def _peak_lower(M, g: _Grid, pert: _Perturbation, rng, guard):
    """Look harder near the largest upper bounds (into ``g``), and between grid points around
    them: the lower bound found between grid points as (mu, w, x), (0, None, None) without one."""
    for k in np.argsort(g.up)[::-1][:3]:
        guard.check()
        l2, x2 = _lower(g.H[k], pert, rng, g.xs[k], _UpperAt(g.up[k], g.ds[k]), starts=12)
        if l2 > g.lo[k]:
            g.lo[k], g.xs[k] = l2, x2
    return _refine_peak(M, g, pert)


def _refine_grid_lmi(g: _Grid, blocks, guard) -> None:
    """The LMI upper bound where the grid's bound is largest, in place in ``g.up``.

    A tighter bound there can leave another frequency's (fast) bound on top, which is then
    refined in turn: the peak is the largest bound over the grid, never the refined one alone.
    """
    done = set()
    for _ in range(5):
        kp = int(np.argmax(g.up))
        if kp in done:
            break
        done.add(kp)
        g.up[kp] = min(g.up[kp], upper_lmi(g.H[kp], blocks, (0.0, g.up[kp] * (1 + 1e-9) + 1e-14), guard=guard))


def _refine_peak(M, g: _Grid, pert: _Perturbation):
    """Maximize the lower bound over frequency between the grid points around the peaks."""
    omega, up, lo, xs = g.omega, g.up, g.lo, g.xs
    best = (0.0, None, None)
    cand = set(np.argsort(up)[::-1][:2]) | set(np.argsort(lo)[::-1][:2])
    for k in cand:
        a = omega[max(k - 1, 0)]
        b = omega[min(k + 1, len(omega) - 1)]
        x0 = xs[k]
        if x0 is None or b <= a:
            continue
        cache = {}

        def neg(w):
            Hw = freqresp(M, [w])[0]
            mu, x = _lower_local(Hw, pert, x0)
            cache[w] = (mu, x)
            return -mu
        r = so.minimize_scalar(neg, bounds=(a, b), method="bounded", options=dict(maxiter=30, xatol=1e-6 * b))
        mu, x = cache.get(r.x, (0.0, None))
        if mu > best[0]:
            best = (mu, float(r.x), x)
    return best
