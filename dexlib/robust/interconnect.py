"""Interconnections of state-space systems that the rest of dexlib.robust needs."""
from __future__ import annotations

import control as ct
import numpy as np


def lft_lower(P: ct.StateSpace, K: ct.StateSpace, ny: int, nu: int) -> ct.StateSpace:
    """Lower LFT of state-space systems, with well-posedness checked.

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
