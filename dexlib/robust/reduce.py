"""Controller order reduction by balanced truncation, the unstable part kept whole.

Written here (square-root method on SciPy's Lyapunov solvers) rather than through
python-control's ``balred``, which had a memory-corruption bug on some inputs (python-control issue 1177);
every reduction is checked against the full system's frequency response by the caller.
"""
from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np
import scipy.linalg as sla

from .lti import as_statespace


@dataclass
class Reduction:
    """What :func:`balred` returns: the reduced system, the Hankel singular values and the
    error bound.

    Attributes
    ----------
    K : control.StateSpace
        The reduced system (the system itself when ``order`` leaves nothing to truncate).
    hsv : numpy.ndarray
        Hankel singular values of the stable part, largest first (empty when nothing was
        truncated).
    n_unstable : int
        States kept whole (poles with Re >= -stab_tol).
    bound : float
        2 * sum of the discarded Hankel singular values: the H-infinity norm of the error is
        at most this (0 when nothing was truncated).

    Examples
    --------
    >>> import control as ct
    >>> r = balred(ct.tf([1.0], [1, 3, 3, 1]), 1)
    >>> r.K.nstates, r.n_unstable, len(r.hsv), bool(r.bound >= 2 * r.hsv[1:].sum() - 1e-12)
    (1, 0, 3, True)
    """

    K: ct.StateSpace           #: the reduced system
    hsv: np.ndarray            #: Hankel singular values of the stable part
    n_unstable: int            #: states kept whole (poles with Re >= -stab_tol)
    bound: float               #: 2 * sum of the discarded Hankel singular values (H-inf error bound)


def stable_unstable(sys: ct.StateSpace, stab_tol: float = 0.0):
    """Split sys = G_s + G_u (stable + antistable/marginal) by an ordered Schur form and a
    Sylvester equation."""
    A, B, C, D = (np.asarray(X, float) for X in (sys.A, sys.B, sys.C, sys.D))
    T, Z, ns = sla.schur(A, output="real", sort=lambda x, y: x < -stab_tol)
    B1, C1 = Z.T @ B, C @ Z
    A11, A12, A22 = T[:ns, :ns], T[:ns, ns:], T[ns:, ns:]
    # decouple: X with A11 X - X A22 + A12 = 0
    X = sla.solve_sylvester(A11, -A22, -A12) if ns and ns < A.shape[0] else np.zeros((ns, A.shape[0] - ns))
    Bs = B1[:ns] - X @ B1[ns:]
    Cu = C1[:, ns:] + C1[:, :ns] @ X
    Gs = ct.ss(A11, Bs, C1[:, :ns], D) if ns else ct.ss([], [], [], D)
    Gu = ct.ss(A22, B1[ns:], Cu, np.zeros_like(D)) if ns < A.shape[0] else None
    return Gs, Gu


def balred(sys: ct.StateSpace, order: int, stab_tol: float = 0.0) -> Reduction:
    """Balanced truncation to ``order`` states (square-root method); unstable and marginal
    modes are kept whole.

    Parameters
    ----------
    sys : control.StateSpace or control.TransferFunction
        The system to reduce, continuous time.
    order : int
        States of the reduced system, the kept unstable and marginal ones included; at or
        above the system's own number of states it is returned unchanged (as a StateSpace).
    stab_tol : float
        Poles with Re < -stab_tol (1/s) form the stable part, which is truncated; the others
        are kept whole.

    Returns
    -------
    Reduction
        The reduced system, the Hankel singular values and the error bound.

    Raises
    ------
    ValueError
        When ``order`` is smaller than the number of unstable modes, or ``sys`` is
        discrete-time or not a python-control LTI system.

    Examples
    --------
    >>> import control as ct
    >>> r = balred(ct.ss(ct.tf([1.0], [1, 3, 3, 1])), 2)
    >>> r.K.nstates, bool(r.bound < 0.05)
    (2, True)
    >>> balred(ct.tf([1.0], [1, 3, 3, 1]), 2).K.nstates              # a TransferFunction as well
    2
    """
    sys = as_statespace(sys, "balred")
    Gs, Gu = stable_unstable(sys, stab_tol)
    nu = 0 if Gu is None else Gu.nstates
    if order < nu:
        raise ValueError(f"cannot reduce to {order} states: {nu} unstable modes are kept whole")
    r = order - nu
    A, B, C, D = (np.asarray(X, float) for X in (Gs.A, Gs.B, Gs.C, Gs.D))
    n = A.shape[0]
    if r >= n:
        return Reduction(sys, np.array([]), nu, 0.0)
    Wc = sla.solve_continuous_lyapunov(A, -B @ B.T)
    Wo = sla.solve_continuous_lyapunov(A.T, -C.T @ C)
    Lc = _psd_factor(Wc)
    Lo = _psd_factor(Wo)
    U, hsv, Vt = np.linalg.svd(Lo.T @ Lc)
    S = np.diag(hsv[:r] ** -0.5)
    Tl = S @ U[:, :r].T @ Lo.T          # r x n
    Tr = Lc @ Vt[:r].T @ S              # n x r
    Kr = ct.ss(Tl @ A @ Tr, Tl @ B, C @ Tr, D)
    if Gu is not None:
        Kr = ct.parallel(Kr, Gu)
    return Reduction(ct.ss(Kr), hsv, nu, float(2 * hsv[r:].sum()))


def _psd_factor(W):
    """L with W = L L^T for a (numerically) positive semidefinite W."""
    W = 0.5 * (W + W.T)
    lam, V = np.linalg.eigh(W)
    return V * np.sqrt(np.clip(lam, 0.0, None))
