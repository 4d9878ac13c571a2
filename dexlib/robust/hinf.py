"""H-infinity synthesis that returns: the standard assumptions checked first, then SLICOT
SB10AD from a finite gamma (python-control's ``hinfsyn`` starts it at gamma = 1e100 with a
bisection-then-scan search that was seen to spin for minutes on this package's plants)."""
from __future__ import annotations

import multiprocessing as mp
from dataclasses import dataclass, replace

import control as ct
import numpy as np
import scipy.linalg as sla
import slycot

from .budget import ComputationTimeout, as_deadline, require_count
from .lti import as_statespace
from .options import resolve_options


class UnstableError(ValueError):
    """A system that must be stable is not (:func:`hinfnorm`)."""


class AssumptionError(ValueError):
    """A generalized plant violates a standard H-infinity assumption.

    Examples
    --------
    z = x does not see the control (D12 = 0): assumption (A2) fails, by name.

    >>> import control as ct
    >>> P = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 0.0], [1.0, 0.0]])
    >>> try:
    ...     hinfsyn(P, 1, 1)
    ... except AssumptionError as e:
    ...     print(str(e)[:37])
    (A2) D12 (1x1) does not have full col
    """


def _partition(P: ct.StateSpace, nmeas: int, ncon: int):
    A, B, C, D = (np.asarray(M, float) for M in (P.A, P.B, P.C, P.D))
    m1, p1 = B.shape[1] - ncon, C.shape[0] - nmeas
    if p1 < 0:
        raise ValueError(f"the plant has {C.shape[0]} outputs: nmeas = {nmeas} measurements cannot be "
                         f"taken from them (the measurements are the last nmeas outputs)")
    if m1 < 0:
        raise ValueError(f"the plant has {B.shape[1]} inputs: ncon = {ncon} controls cannot be taken from "
                         f"them (the controls are the last ncon inputs)")
    return A, B[:, :m1], B[:, m1:], C[:p1], C[p1:], D[:p1, :m1], D[:p1, m1:], D[p1:, :m1], D[p1:, m1:]


def _invariant_zeros(A, B, C, D) -> np.ndarray:
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    out = slycot.ab08nd(n, m, p, A, B, C, D, equil="S")
    nu, Af, Bf = out[0], out[8], out[9]
    if nu == 0:
        return np.zeros(0, complex)
    z = sla.eigvals(Af[:nu, :nu], Bf[:nu, :nu])
    return z[np.isfinite(z)]


def balance(P: ct.StateSpace) -> ct.StateSpace:
    """A diagonal state-coordinate scaling of P that balances [A B; C 0] (LAPACK's gebal
    without permutation): the same input-output system, far better conditioned when states
    of very different magnitude meet (the paper's weights span eight decades)."""
    A, B, C, D = (np.asarray(M, float) for M in (P.A, P.B, P.C, P.D))
    n = A.shape[0]
    if n == 0:
        return P
    m, p = B.shape[1], C.shape[0]
    big = np.zeros((n + m + p, n + m + p))
    big[:n, :n], big[:n, n:n + m], big[n + m:, :n] = A, B, C
    _, (sc, _) = sla.matrix_balance(big, permute=False, separate=True)
    T = sc[:n] / np.sqrt(sc[n:].prod() ** (1.0 / (m + p))) if m + p else sc[:n]
    return ct.ss(A * (1 / T)[:, None] * T[None, :], B / T[:, None], C * T[None, :], D)


def _check_ranks(D12, D21, tol: float = 1e-12):
    """(A2): D12 full column rank, D21 full row rank; their singular values."""
    s12 = np.linalg.svd(D12, compute_uv=False) if D12.size else np.zeros(1)
    s21 = np.linalg.svd(D21, compute_uv=False) if D21.size else np.zeros(1)
    if D12.shape[0] < D12.shape[1] or s12.min() <= tol * max(1.0, s12.max()):
        raise AssumptionError(f"(A2) D12 ({D12.shape[0]}x{D12.shape[1]}) does not have full column rank: "
                              f"the control input must be weighted in the error output")
    if D21.shape[1] < D21.shape[0] or s21.min() <= tol * max(1.0, s21.max()):
        raise AssumptionError(f"(A2) D21 ({D21.shape[0]}x{D21.shape[1]}) does not have full row rank: "
                              f"every measurement needs noise")
    return s12, s21


def check_assumptions(P: ct.StateSpace, nmeas: int, ncon: int, tol: float = 1e-12) -> dict:
    """Check the standard H-infinity assumptions (A1)-(A4) of a generalized plant.

    (A1) (A, B2) stabilizable, (C2, A) detectable; (A2) D12 full column rank, D21 full row
    rank; (A3)/(A4) no invariant zero of (A, B2, C1, D12) or (A, B1, C2, D21) on the
    imaginary axis (the rank conditions "at every frequency", checked exactly through the
    zeros rather than on a grid).

    ``tol`` is relative to ||A||_1: the paper's weights put poles at 2.5e-3 rad/s beside
    zeros at 6e3 rad/s, so rank decisions must look far below the usual sqrt(eps).

    Parameters
    ----------
    P : control.StateSpace
        The generalized plant, inputs [w, u], outputs [z, y].
    nmeas, ncon : int
        The number of measurements y (last outputs) and controls u (last inputs).
    tol : float
        Rank and axis tolerance, relative to ||A||_1.

    Returns
    -------
    dict
        The margins found: smallest singular values of D12, D21, the distance of the nearest
        invariant zero to the imaginary axis for (A3) and (A4).

    Raises
    ------
    AssumptionError
        Naming the first assumption that fails.

    Examples
    --------
    >>> import control as ct
    >>> P = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]], [[0.0, 0.0], [0.0, 0.1], [1.0, 0.0]])
    >>> check_assumptions(P, 1, 1)["sigma_min_D12"]
    0.1
    """
    A, B1, B2, C1, C2, D11, D12, D21, D22 = _partition(P, nmeas, ncon)
    n = A.shape[0]
    scale = max(1.0, np.linalg.norm(A, 1))
    for lam in np.linalg.eigvals(A):
        if lam.real >= -tol * scale:
            if np.linalg.matrix_rank(np.hstack([A - lam * np.eye(n), B2]), tol * scale) < n:
                raise AssumptionError(f"(A1) (A, B2) is not stabilizable: mode {lam:.4g} is uncontrollable from u")
            if np.linalg.matrix_rank(np.vstack([A - lam * np.eye(n), C2]), tol * scale) < n:
                raise AssumptionError(f"(A1) (C2, A) is not detectable: mode {lam:.4g} is unobservable from y")
    s12, s21 = _check_ranks(D12, D21, tol)
    out = dict(sigma_min_D12=float(s12.min()), sigma_min_D21=float(s21.min()))
    for name, sysm in (("A3", (A, B2, C1, D12)), ("A4", (A.T, C2.T, B1.T, D21.T))):
        z = _invariant_zeros(*sysm)
        dist = np.abs(z.real) / np.maximum(1.0, np.abs(z)) if z.size else np.array([np.inf])
        if dist.min() <= 1e-8:
            zz = z[np.argmin(dist)]
            which = "[A - jwI, B2; C1, D12] loses column rank" if name == "A3" else \
                    "[A - jwI, B1; C2, D21] loses row rank"
            raise AssumptionError(f"({name}) {which} at w = {abs(zz.imag):.4g} rad/s "
                                  f"(invariant zero {zz:.4g} on the imaginary axis)")
        out[f"{name}_zero_distance"] = float(dist.min())
    return out


@dataclass
class HinfResult:
    """What :func:`hinfsyn` returns; it unpacks as ``control.hinfsyn``'s tuple.

    Attributes
    ----------
    K : control.StateSpace
        The controller, u = K e.
    CL : control.StateSpace
        The closed loop F_l(P, K).
    gamma : float
        The closed loop's H-infinity norm, measured (SB10AD's level with ``verify=False``).
    rcond : numpy.ndarray
        SB10AD's condition estimates (small values: an ill-conditioned plant).

    Examples
    --------
    >>> import control as ct
    >>> P = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]], [[0.0, 0.0], [0.0, 0.1], [1.0, 0.0]])
    >>> r = hinfsyn(P, 1, 1)
    >>> round(r.gamma, 3), (r.CL.ninputs, r.CL.noutputs), r.K.nstates
    (0.1, (1, 2), 1)
    """

    K: ct.StateSpace        #: the controller, u = K e
    CL: ct.StateSpace       #: the closed loop F_l(P, K)
    gamma: float            #: the closed loop's H-infinity norm, measured (SB10AD's level with verify=False)
    rcond: np.ndarray       #: SB10AD's condition estimates (small values: an ill-conditioned plant)

    def __iter__(self):
        """Unpacks as ``control.hinfsyn``'s result: ``K, CL, gam, rcond = hinfsyn(...)``."""
        return iter((self.K, self.CL, self.gamma, self.rcond))


@dataclass(frozen=True, eq=False)
class _Sb10adPlant:
    """A generalized plant as SB10AD takes it: the realization, and how many of its last inputs
    are controls and of its last outputs measurements.

    Attributes
    ----------
    A, B, C, D : numpy.ndarray
        The realization (float), inputs [w, u], outputs [z, y].
    ncon, nmeas : int
        The number of controls u and of measurements y.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    ncon: int
    nmeas: int

    def sb10ad(self, g: float, gtol: float, job: int):
        """SLICOT SB10AD on this plant from the level ``g`` (slycot's function looked up at the
        call, so that a replaced one is used); its output tuple."""
        n, m, p = self.A.shape[0], self.B.shape[1], self.C.shape[0]
        return slycot.sb10ad(n, m, p, self.ncon, self.nmeas, g, self.A, self.B, self.C, self.D, job=job, gtol=gtol)


def _sb10ad_bounded(guard, plant: _Sb10adPlant, g: float, gtol: float, job: int = 1):
    """SB10AD (bisection, job 1, or one gamma, job 4) in a forked child that is killed when
    the call's hang guard ``guard`` runs out: SLICOT cannot be interrupted from Python, and a
    call must not hang."""
    guard.check()
    timeout = guard.left()
    try:
        ctx = mp.get_context("fork")
    except ValueError:  # pragma: no cover - no fork on this platform: call directly
        return plant.sb10ad(g, gtol, job)
    recv, send = ctx.Pipe(duplex=False)

    def child():
        try:
            send.send(("ok", plant.sb10ad(g, gtol, job)))
        except Exception as e:  # noqa: BLE001 - report SLICOT's own error to the parent
            send.send(("err", str(e)))
        finally:
            send.close()

    proc = ctx.Process(target=child, daemon=True)
    proc.start()
    send.close()
    try:
        if not recv.poll(None if not np.isfinite(timeout) else max(timeout, 0.0)):
            proc.kill()
            raise ComputationTimeout(f"hinfsyn: SLICOT SB10AD did not return within the call's "
                                     f"{guard.seconds:g} s hang guard (gamma start {g:.3g}); check "
                                     f"the plant's scaling and assumptions")
        status, val = recv.recv()
    finally:
        proc.join(1.0)
        recv.close()
    if status == "err":
        raise RuntimeError(val)
    return val


def _central(guard, plant: _Sb10adPlant, g: float, what: str = "gamma") -> HinfResult:
    """SB10AD's central controller at the level ``g`` (job 4) and its closed loop's H-infinity
    norm (AB13DD) as ``gamma``.

    Raises
    ------
    RuntimeError
        When ``g`` is not admissible (SLICOT's reason) or the controller does not stabilize.
    """
    try:
        out = _sb10ad_bounded(guard, plant, g, 0.0, job=4)
    except TimeoutError:
        raise
    except Exception as e:  # noqa: BLE001 - SLICOT's word: not admissible at this gamma
        raise RuntimeError(f"hinfsyn: {what} = {g:g} is not reachable ({str(e).strip()})") from e
    _, Ak, Bk, Ck, Dk, Ac, Bc, Cc, Dc, rcond = out
    if np.linalg.eigvals(Ac).real.max() >= 0:
        raise RuntimeError(f"hinfsyn: the controller at {what} = {g:g} does not stabilize the "
                           f"plant (below the optimal level)")
    CL = ct.ss(Ac, Bc, Cc, Dc)
    return HinfResult(ct.ss(Ak, Bk, Ck, Dk), CL, float(hinfnorm(CL, unstable="inf")[0]), np.asarray(rcond))


def _achieved(res: HinfResult, plant: _Sb10adPlant, guard, known: float | None = None) -> HinfResult:
    """The controller's closed-loop norm, measured (:func:`hinfnorm`), in place of SB10AD's
    gamma.  Where the bisection accepted a gamma its controller does not reach
    (ill-conditioned Riccati equations: seen on the D-scaled planar plant, gamma 1.0002
    against a closed-loop norm of 1.50), the suboptimal controllers a little above that gamma
    are tried, and the one with the smallest closed-loop norm is kept; so is SB10AD's
    controller at ``known``, a gamma known to be achievable (by the current controller, in a
    D-K iteration).

    Parameters
    ----------
    res : HinfResult
        SB10AD's bisection result, ``gamma`` its level.
    plant : _Sb10adPlant
        The (balanced) plant, for the retries.
    guard : dexlib.robust.budget.Deadline
        The call's hang guard.
    known : float or None
        A level some controller is known to reach.

    Returns
    -------
    HinfResult
        The controller kept, ``gamma`` its closed loop's norm.
    """
    achieved = hinfnorm(res.CL, unstable="inf")[0]
    best = HinfResult(res.K, res.CL, float(achieved), res.rcond)
    if achieved <= res.gamma * 1.01:
        return best
    g0 = res.gamma
    tries = [g0 * f for f in (1.01, 1.03, 1.1, 1.3, 2.0)]
    if known is not None and known < achieved:
        tries = sorted([g for g in tries if g < known] + [known * 1.001])
    for g in tries:
        try:
            r = _central(guard, plant, g)
        except RuntimeError:             # not admissible at this gamma either
            continue
        if r.gamma < best.gamma:
            best = r
        if r.gamma <= g * 1.01:
            break
    return best


@dataclass(frozen=True)
class HinfsynOptions:
    """The settings of :func:`hinfsyn`; each field is also a keyword of ``hinfsyn``.

    Attributes
    ----------
    gamma0 : float or None
        The bisection's start (default ten times the largest entry of D, at least 10).
    gtol : float
        SB10AD's bisection tolerance: the level found is within it of the optimum.
    max_tries : int
        How many times an inadmissible start is raised tenfold.
    check : bool
        Check (A1)-(A4) first.
    timeout : float or None
        The hang guard of all SLICOT calls together, in seconds.
    verify : bool
        Measure the closed loop (see :func:`hinfsyn`); False reports SB10AD's level.
    gamma_known : float or None
        A level some controller is known to reach, tried when the bisection's controller does
        worse.
    gamma_try : float or None
        Skip the bisection: the central controller at this level.

    Examples
    --------
    >>> HinfsynOptions(gtol=1e-4)
    HinfsynOptions(gamma0=None, gtol=0.0001, max_tries=12, check=True, timeout=600.0, verify=True, gamma_known=None, gamma_try=None)
    """

    gamma0: float | None = None
    gtol: float = 1e-3
    max_tries: int = 12
    check: bool = True
    timeout: float | None = 600.0
    verify: bool = True
    gamma_known: float | None = None
    gamma_try: float | None = None


def hinfsyn(P: ct.StateSpace, nmeas: int, ncon: int, *, options: HinfsynOptions | None = None,
            **overrides) -> HinfResult:
    """gamma-optimal H-infinity controller of P (last ``nmeas`` outputs, ``ncon`` inputs).

    Checks (A1)-(A4) first (:func:`check_assumptions`; with ``check`` False only the rank
    conditions (A2), which SB10AD needs and which cost nothing), then runs SB10AD's bisection
    (job 1) from a finite ``gamma0``; when that gamma is not achievable the start is raised
    tenfold, at most ``max_tries`` times.  ``timeout`` is one hang guard for all SLICOT calls
    of this call together (a call is killed when it runs out), so no call runs unbounded.
    With ``verify`` the result's ``gamma`` is the returned closed loop's H-infinity norm as
    measured (:func:`hinfnorm`: AB13DD, checked by direct evaluation), not SB10AD's word for
    it (see :func:`_achieved`);
    ``gamma_known``, a level some controller is known to reach, is tried where SB10AD's
    bisection ends at a controller that does worse.  ``gamma_try`` skips the bisection: the
    central controller at that level (SB10AD job 4; MATLAB's ``hinfsyn(P, nmeas, ncon, gamTry)``),
    as the mu toolbox's bisection, which stops within its tolerance above the optimum, returns;
    its ``gamma`` is that controller's closed-loop norm, measured.

    Parameters
    ----------
    P : control.StateSpace
        The generalized plant, inputs [w, u], outputs [z, y].
    nmeas, ncon : int
        The number of measurements y (last outputs) and controls u (last inputs).
    options : HinfsynOptions, optional
        The settings (default ``HinfsynOptions()``).
    **overrides
        Any field of :class:`HinfsynOptions`, by keyword (``hinfsyn(P, 2, 2, gtol=1e-4)``).

    Returns
    -------
    HinfResult
        The controller ``K``, the closed loop ``CL``, ``gamma`` and SB10AD's ``rcond``.

    Raises
    ------
    AssumptionError
        When the plant violates an assumption.
    ValueError
        For a discrete-time or static plant, ``nmeas`` / ``ncon`` that are not positive
        integers the plant has room for, or a ``gamma0`` that is not a positive number.
    RuntimeError
        When no admissible controller was found (at ``gamma_try``: that level is not reachable).
    TypeError
        For a keyword that is not a field of :class:`HinfsynOptions`.
    dexlib.robust.budget.ComputationTimeout
        When the SLICOT calls together took longer than ``timeout`` seconds.

    Examples
    --------
    x' = -x + w + u, z = [x; 0.1 u], y = x + w: unpacks as ``control.hinfsyn`` does.

    >>> import control as ct
    >>> P = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]], [[0.0, 0.0], [0.0, 0.1], [1.0, 0.0]])
    >>> K, CL, gam, rcond = hinfsyn(P, 1, 1)
    >>> round(gam, 3), K.nstates
    (0.1, 1)
    >>> hinfsyn(P, 1, 1, options=HinfsynOptions(verify=False)).gamma == hinfsyn(P, 1, 1, verify=False).gamma
    True
    """
    opts = resolve_options(HinfsynOptions, options, overrides, "hinfsyn")
    P = as_statespace(P, "hinfsyn")
    if P.nstates == 0:
        raise ValueError("hinfsyn: the plant is static (no states); a static H-infinity problem "
                         "needs no Riccati synthesis")
    for name, v in (("nmeas", nmeas), ("ncon", ncon)):
        require_count("hinfsyn", name, v, 1)
    for name, v in (("gamma0", opts.gamma0), ("gamma_try", opts.gamma_try)):
        if v is not None and not (np.isfinite(v) and v > 0):
            raise ValueError(f"hinfsyn: {name} must be a positive number or None, got {v!r}")
    guard = as_deadline(opts.timeout, "hinfsyn")
    P = balance(P)
    if opts.check:
        check_assumptions(P, nmeas, ncon)
    else:
        _check_ranks(*_partition(P, nmeas, ncon)[6:8])
    plant = _Sb10adPlant(*(np.asarray(M, float) for M in (P.A, P.B, P.C, P.D)), ncon, nmeas)
    if opts.gamma_try is not None:
        res = _central(guard, plant, opts.gamma_try, "gamma_try")
        return res if opts.verify else replace(res, gamma=float(opts.gamma_try))
    g = opts.gamma0 if opts.gamma0 is not None else 10.0 * max(1.0, np.abs(plant.D).max())
    last = None
    for _ in range(opts.max_tries):
        try:
            out = _sb10ad_bounded(guard, plant, g, opts.gtol)
        except TimeoutError:
            raise
        except Exception as e:  # SLICOT reports an inadmissible start gamma as an error
            last = e
            g *= 10.0
            continue
        gamma, Ak, Bk, Ck, Dk, Ac, Bc, Cc, Dc, rcond = out
        if np.linalg.eigvals(Ac).real.max() >= 0:
            raise RuntimeError("SB10AD returned a controller that does not stabilize the plant")
        res = HinfResult(K=ct.ss(Ak, Bk, Ck, Dk), CL=ct.ss(Ac, Bc, Cc, Dc), gamma=float(gamma),
                         rcond=np.asarray(rcond))
        return _achieved(res, plant, guard, opts.gamma_known) if opts.verify else res
    raise RuntimeError(f"H-infinity synthesis found no admissible controller up to gamma = {g / 10:.3g} "
                       f"({last})")


def _gain(A, B, C, D, w: float, refine: bool = True) -> float:
    """sigma_max(C (jwI - A)^-1 B + D) evaluated on the realization as given.

    An LU solve with partial pivoting on jwI - A keeps the state coordinates, where an
    orthogonal reduction (Hessenberg or Schur, as AB13DD uses) mixes states of very different
    magnitude; near a pole close to the origin that mixing costs several digits.  One step of
    iterative refinement with the residual in extended precision (``numpy.longdouble``, where
    the platform has more than double) recovers what the solve itself loses when jwI - A is
    nearly singular.

    Parameters
    ----------
    A, B, C, D : numpy.ndarray
        The realization.
    w : float
        The frequency in rad/s; ``inf`` gives ||D||.
    refine : bool
        Refine the solve (ten times the cost of the solve alone on an 80-state loop).

    Returns
    -------
    float
        The largest singular value of the frequency response at ``w``.
    """
    if not np.isfinite(w):
        return float(np.linalg.norm(D, 2)) if D.size else 0.0
    n = A.shape[0]
    M = 1j * w * np.eye(n) - A
    lu = sla.lu_factor(M, check_finite=False)
    X = sla.lu_solve(lu, B.astype(complex), check_finite=False)
    if not refine:
        return float(np.linalg.svd(C @ X + D, compute_uv=False)[0])
    Ml = (np.clongdouble(1j) * np.longdouble(w)) * np.eye(n, dtype=np.clongdouble) - A.astype(np.longdouble)
    R = B.astype(np.clongdouble) - Ml @ X.astype(np.clongdouble)
    Xl = X.astype(np.clongdouble) + sla.lu_solve(lu, R.astype(complex), check_finite=False)
    H = (C.astype(np.longdouble) @ Xl + D).astype(complex)
    return float(np.linalg.svd(H, compute_uv=False)[0])


@dataclass(frozen=True, eq=False)
class _Realization:
    """A state-space realization (A, B, C, D), kept in the coordinates given: its gain is
    evaluated there (:func:`_gain`).

    Attributes
    ----------
    A, B, C, D : numpy.ndarray
        The matrices (float).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray

    def gain(self, w: float, refine: bool = True) -> float:
        """sigma_max of the frequency response at ``w`` (:func:`_gain`)."""
        return _gain(self.A, self.B, self.C, self.D, w, refine)


def _peak_search(sys: _Realization, w0: float, n_grid: int = 300, n_refine: int = 60) -> tuple[float, float]:
    """The peak gain over frequency by direct evaluation (:func:`_gain`): a grid of the
    origin, ``w0``, the poles' natural frequencies and damped frequencies and a log grid one
    decade past them, scanned with plain solves; the five largest evaluated again with the
    refined solve, and golden-section refinement (refined solves) between the best one's
    neighbours.  Counts, not a tolerance, bound the work.

    Parameters
    ----------
    sys : _Realization
        A stable realization with at least one state.
    w0 : float
        A frequency to include (AB13DD's peak).
    n_grid : int
        Points of the log grid.
    n_refine : int
        Golden-section steps (0.618 ** 60 ~ 3e-13 of the bracket).

    Returns
    -------
    (float, float)
        The largest gain found and its frequency.
    """
    lam = np.linalg.eigvals(sys.A)
    mags = np.abs(lam)
    mags = mags[mags > 0]
    lo, hi = (mags.min() / 10, mags.max() * 10) if mags.size else (1e-3, 1e3)
    w = np.concatenate([[0.0], np.logspace(np.log10(lo), np.log10(hi), n_grid), mags,
                        np.abs(lam.imag[lam.imag > 0])] + ([[w0]] if np.isfinite(w0) else []))
    w = np.unique(w)
    v = np.array([sys.gain(x, refine=False) for x in w])
    top = {int(i): sys.gain(w[i]) for i in np.argsort(v)[-5:]}
    k = max(top, key=lambda i: (top[i], -i))
    best_g, best_w = float(top[k]), float(w[k])
    a, b = w[max(k - 1, 0)], w[min(k + 1, len(w) - 1)]
    r = (np.sqrt(5.0) - 1) / 2
    x1, x2 = b - r * (b - a), a + r * (b - a)
    f1, f2 = sys.gain(x1), sys.gain(x2)
    for _ in range(n_refine):
        if f1 >= f2:
            b, x2, f2 = x2, x1, f1
            x1 = b - r * (b - a)
            f1 = sys.gain(x1)
        else:
            a, x1, f1 = x1, x2, f2
            x2 = a + r * (b - a)
            f2 = sys.gain(x2)
    for g, x in ((f1, x1), (f2, x2)):
        if g > best_g:
            best_g, best_w = float(g), float(x)
    g_inf = sys.gain(np.inf)
    if g_inf > best_g:
        best_g, best_w = g_inf, np.inf
    return best_g, best_w


def hinfnorm(sys: ct.StateSpace, tol: float = 1e-6, unstable: str = "raise") -> tuple[float, float]:
    """H-infinity norm and peak frequency (rad/s) of a stable system (SLICOT AB13DD, checked).

    ``control.norm(sys, "inf")`` calls the same AB13DD without the check below.

    AB13DD's peak gain is evaluated again at its peak frequency by a direct solve
    (:func:`_gain`).  Where the two disagree by more than ``tol`` (relative), AB13DD's
    arithmetic has lost the digits: seen on closed loops with a pole near the origin that the
    controller nearly cancels (the distillation column's W_p pole at -1e-6 rad/s under D-scales),
    where AB13DD and ``control``'s ``norm(sys, 'inf')`` answer up to 0.1% high and differently
    for each realization of one system.  The norm is then searched by direct evaluation
    (:func:`_peak_search`).  Where they agree AB13DD's answer is returned unchanged.

    Parameters
    ----------
    sys : control.StateSpace or control.TransferFunction
        A continuous-time system.
    tol : float
        AB13DD's relative tolerance.
    unstable : {"raise", "inf"}
        For a system with a pole in the closed right half plane: raise
        :class:`UnstableError` (the default), or return ``(inf, nan)``, its H-infinity norm
        (what a search over controllers needs).

    Returns
    -------
    (float, float)
        The norm and the frequency where it is reached.

    Raises
    ------
    UnstableError
        For an unstable system, unless ``unstable="inf"``; it names the pole.

    Examples
    --------
    1 / (s^2 + 0.2 s + 1) peaks at 1 / (2 zeta sqrt(1 - zeta^2)) = 5.025 near 0.99 rad/s.

    >>> import control as ct
    >>> g, w = hinfnorm(ct.ss(ct.tf([1.0], [1.0, 0.2, 1.0])))
    >>> round(g, 3), round(w, 3)
    (5.025, 0.99)
    >>> round(hinfnorm(ct.tf([1.0], [1.0, 0.2, 1.0]))[0], 3)        # a TransferFunction as well
    5.025
    """
    sys = as_statespace(sys, "hinfnorm")
    if unstable not in ("raise", "inf"):
        raise ValueError(f"hinfnorm: unstable must be 'raise' or 'inf', got {unstable!r}")
    A, B, C, D = (np.asarray(M, float) for M in (sys.A, sys.B, sys.C, sys.D))
    poles = np.linalg.eigvals(A) if A.shape[0] else np.zeros(0)
    if poles.size and poles.real.max() >= 0:
        if unstable == "inf":
            return np.inf, np.nan
        p = poles[np.argmax(poles.real)]
        raise UnstableError(f"hinfnorm: the system is unstable (pole at {p:.6g}): its H-infinity norm is "
                            f"infinite; pass unstable='inf' to get (inf, nan)")
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    if n == 0:
        return float(np.linalg.norm(D, 2)), 0.0
    gpeak, fpeak = slycot.ab13dd("C", "I", "S", "D", n, m, p, A, np.eye(n), B, C, D, tol=tol)
    real = _Realization(A, B, C, D)
    if abs(real.gain(fpeak) - gpeak) <= tol * max(gpeak, np.finfo(float).tiny):
        return float(gpeak), float(fpeak)
    return _peak_search(real, fpeak)
