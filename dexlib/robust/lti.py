"""Interconnections of state-space systems that the rest of dexlib.robust needs."""
from __future__ import annotations

import control as ct
import numpy as np


def as_statespace(sys, who: str) -> ct.StateSpace:
    """A continuous-time StateSpace from a StateSpace or TransferFunction.

    Raises
    ------
    ValueError
        For a discrete-time system (this package's analysis is continuous-time only: the
        frequency axis, stability and synthesis of a discrete system differ), or anything
        that is not a python-control LTI system.
    """
    if isinstance(sys, ct.TransferFunction):
        sys = ct.ss(sys)
    if not isinstance(sys, ct.StateSpace):
        raise ValueError(f"{who}: expected a control.StateSpace or TransferFunction, got {type(sys).__name__}")
    if sys.dt not in (0, None):
        raise ValueError(f"{who}: the system is discrete-time (dt = {sys.dt}); only continuous-time "
                         f"systems are supported (convert with control.d2c, or analyse the sampled "
                         f"loop by its continuous equivalent)")
    return sys


def lft_lower(P: ct.StateSpace, K: ct.StateSpace, ny: int, nu: int) -> ct.StateSpace:
    """Lower LFT of state-space systems, with well-posedness checked.

    The same loop as python-control's ``StateSpace.lft`` (tests/robust/test_interop.py); it is
    kept written out because D-K on the planar plant depends on rounding, and the saved
    designs and ensembles are reproduced by this order of operations.  For uncertain systems,
    :func:`dexlib.robust.lft`.

    Raises
    ------
    ValueError
        When I - D22 D_K is singular.
    """
    A, B, C, D = (np.asarray(M, float) for M in (P.A, P.B, P.C, P.D))
    m1, p1 = B.shape[1] - nu, C.shape[0] - ny
    B1, B2, C1, C2 = B[:, :m1], B[:, m1:], C[:p1], C[p1:]
    D11, D12, D21, D22 = D[:p1, :m1], D[:p1, m1:], D[p1:, :m1], D[p1:, m1:]
    Ak, Bk, Ck, Dk = (np.asarray(M, float) for M in (K.A, K.B, K.C, K.D))
    nk = Ak.shape[0]
    Bk, Ck = Bk.reshape(nk, ny), Ck.reshape(nu, nk)
    X = np.eye(ny) - D22 @ Dk
    if np.linalg.cond(X) > 1e12:
        raise ValueError("F_l(P, K) is ill-posed: I - D22 D_K is singular")
    Xi = np.linalg.inv(X)             # y = Xi (C2 x + D21 w + D22 Ck xk)
    Yi = np.eye(nu) + Dk @ Xi @ D22   # u = Ck xk + Dk y
    # u = Yi Ck xk + Dk Xi (C2 x + D21 w)
    Acl = np.block([[A + B2 @ Dk @ Xi @ C2, B2 @ Yi @ Ck],
                    [Bk @ Xi @ C2, Ak + Bk @ Xi @ D22 @ Ck]])
    Bcl = np.vstack([B1 + B2 @ Dk @ Xi @ D21, Bk @ Xi @ D21])
    Ccl = np.hstack([C1 + D12 @ Dk @ Xi @ C2, D12 @ Yi @ Ck])
    Dcl = D11 + D12 @ Dk @ Xi @ D21
    return ct.ss(Acl, Bcl, Ccl, Dcl)


def close_upper(M: ct.StateSpace, Delta) -> ct.StateSpace:
    """The state matrix of F_u(M, Delta) as a system with no inputs or outputs: the loop
    w = Delta z closed around z = M w (for stability checks).

    Raises
    ------
    ValueError
        When I - D Delta is singular (the loop is ill-posed).
    """
    Delta = np.asarray(Delta)
    A, B, C, D = (np.asarray(X, float) for X in (M.A, M.B, M.C, M.D))
    X = np.eye(D.shape[0]) - D @ Delta
    if np.linalg.cond(X) > 1e12:
        raise ValueError("I - D Delta is singular: the loop is ill-posed for this Delta")
    Acl = A + B @ Delta @ np.linalg.solve(X, C)
    return Acl


def spectral_abscissa(M: ct.StateSpace, Delta) -> float:
    """Largest real part of the closed loop's poles for a constant Delta (inf if ill-posed;
    -inf for a well-posed loop without states, which has no poles).

    Parameters
    ----------
    M : control.StateSpace
        The system Delta sees, z = M w.
    Delta : array-like, shape (M.ninputs, M.noutputs)
        The constant perturbation closing w = Delta z.

    Returns
    -------
    float
        max Re(lambda) over the eigenvalues of F_u(M, Delta)'s state matrix, 1/s.

    Examples
    --------
    >>> import control as ct
    >>> spectral_abscissa(ct.ss(ct.tf([2.0], [1.0, 1.0])), [[0.25]])
    -0.5
    """
    try:
        Acl = close_upper(M, Delta)
    except ValueError:
        return np.inf
    return float(np.linalg.eigvals(Acl).real.max()) if Acl.size else -np.inf


def discretize(K: ct.StateSpace, dt: float, method: str = "tustin") -> ct.StateSpace:
    """K sampled at ``dt``, refused if sampling makes it unstable.

    Tustin by default: a controller's poles may lie above the Nyquist rate (the dual-stage K's
    reach 6.3e3 rad/s against 1.6e3 rad/s at 2 ms); Tustin maps them inside the unit circle.

    Parameters
    ----------
    K : control.StateSpace
        Continuous-time controller.
    dt : float
        Sampling period, s.
    method : str
        ``control.sample_system``'s method.

    Returns
    -------
    control.StateSpace
        The sampled controller.

    Raises
    ------
    ValueError
        When the sampled K has a pole outside the unit circle that K does not have in the
        right half plane.
    """
    Kd = ct.sample_system(K, dt, method)
    n_unst_c = int(np.sum(np.linalg.eigvals(K.A).real > 0)) if K.nstates else 0
    n_unst_d = int(np.sum(np.abs(np.linalg.eigvals(Kd.A)) > 1)) if K.nstates else 0
    if n_unst_d > n_unst_c:
        raise ValueError(f"sampling K at {dt} s with {method!r} creates unstable poles")
    return Kd
