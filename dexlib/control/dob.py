"""Disturbance-observer-based tracking control (Sec. VI-B.1, after Liu & Peng 2000)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .base import Measurement, Reference, state_errors

#: Sec. VI-C.
K1 = 95 * np.array([1.0, 1.0, 0.008])
K2 = 95 * np.array([1.0, 1.0, 0.01])
Q_DOB = np.array([51000.0, 51000.0, 6.0, 51000.0, 51000.0, 1.0])


@dataclass
class DOBChannel:
    """The observer of one channel: A = [[0, 1], [-k2, -k1]], B = [0; 1], P of
    A^T P + P A = -Q, and every real solution K_o (1 x 2) of
    K_o A + K_o B K_o + B^T P = 0, with its residual and the eigenvalues of the observer error
    dynamics under a constant disturbance, for the printed law (w0_hat' = B^T P E) and the
    standard one (w0_hat' = -K_o A E)."""

    A: np.ndarray
    P: np.ndarray
    solutions: list            #: real K_o, each (2,)
    residuals: list            #: |K_o A + K_o B K_o + B^T P| of each
    eig_printed: list          #: eigenvalues of [[A, B], [K_o B K_o, -K_o B]] of each
    eig_stable: list           #: eigenvalues of [[A, B], [0, -K_o B]] of each
    chosen: int                #: index of the solution used by the printed law
    chosen_stable: int         #: ... and by the standard law


_B = np.array([[0.0], [1.0]])


def error_dynamics(A, K_o, law: str = "printed") -> np.ndarray:
    """State matrix of (E, e_w) under a constant disturbance: E' = A E + B e_w and
    e_w' = K_o B K_o E - K_o B e_w (printed law) or e_w' = -K_o B e_w (standard law)."""
    K_o = np.atleast_2d(K_o)
    kb = float((K_o @ _B)[0, 0])
    low = kb * K_o if law == "printed" else np.zeros_like(K_o)
    return np.block([[A, _B], [low, np.array([[-kb]])]])


def solve_nare(A, P, tol: float = 1e-8):
    """Every real solution K_o of K_o A + K_o B K_o + B^T P = 0 (B = [0; 1]), through the
    invariant subspaces of H^T, H = [[A, B], [-B^T P, 0]]: a left invariant subspace spanned
    by [X, I] gives X A - B^T P = X B X, and K_o = -X."""
    H = np.block([[A, _B], [-_B.T @ P, np.zeros((1, 1))]])
    lam, V = np.linalg.eig(H.T)
    out = []
    for k in range(len(lam)):
        v = V[:, k]
        if abs(lam[k].imag) > tol * max(1.0, abs(lam[k])) or abs(v[2]) < 1e-12:
            continue
        K_o = -(v[:2] / v[2]).real
        if not any(np.allclose(K_o, s) for s in out):
            out.append(K_o)
    return out


def dob_gains(k1=K1, k2=K2, Q=Q_DOB) -> list[DOBChannel]:
    """P and K_o per channel for the gains of Sec. VI-C.

    Raises
    ------
    ValueError
        When A is not Hurwitz (no positive definite P), or a channel has no real K_o.
    """
    k1, k2, Q = (np.asarray(a, float) for a in (k1, k2, Q))
    n = len(k1)
    if len(k2) != n or len(Q) != 2 * n:
        raise ValueError(f"k1, k2 need one entry per channel and Q two ({n} channels)")
    chans = []
    for i in range(n):
        A = np.array([[0.0, 1.0], [-k2[i], -k1[i]]])
        if np.linalg.eigvals(A).real.max() >= 0:
            raise ValueError(f"channel {i}: k1, k2 must be positive (A is not Hurwitz)")
        P = scipy.linalg.solve_continuous_lyapunov(A.T, -np.diag([Q[i], Q[n + i]]))
        sols = solve_nare(A, P)
        if not sols:
            raise ValueError(f"channel {i}: K_o A + K_o B K_o + B^T P = 0 has no real solution")
        res = [float(np.abs(K @ A + (K @ _B) * K + (_B.T @ P).ravel()).max()) for K in sols]
        ep = [np.linalg.eigvals(error_dynamics(A, K, "printed")) for K in sols]
        es = [np.linalg.eigvals(error_dynamics(A, K, "stable")) for K in sols]
        # Printed law: the solution whose error dynamics decay fastest (stable if any is).
        # Standard law: e_w' = -K_o B e_w, so the largest K_o B (the fastest estimate).
        chosen = int(np.argmin([e.real.max() for e in ep]))
        chosen_std = int(np.argmax([K[1] for K in sols]))
        chans.append(DOBChannel(A, P, sols, res, ep, es, chosen, chosen_std))
    return chans


class DOB:
    """u = r_ddot - k1 e_dot - k2 e - w_hat, w_hat = w0_hat + K_o E, E = [e; e_dot],
    e = x - r; the desired wrench F = M_bar u + N_bar.

    The paper writes x_ddot = u + w with u = F - N_bar; u is then an acceleration, so the
    consistent force is F = M_bar u + N_bar (reading u = F - N_bar literally puts a theta pole
    near -4e3 1/s, which chatters at 2 ms).  ``law``:

    - "printed" (``dob``): w0_hat' = B^T P E, as printed;
    - "stable" (``dob_stable``): w0_hat' = -K_o A E (which equals B^T P E + K_o B K_o E), the
      standard structure, whose error obeys e_w' = -K_o B e_w.

    Measures the object pose and velocity (DOB assumes full state feedback; the velocity is
    taken from the simulator).
    """

    #: whether the simulation hands it the object velocity (Measurement.xd_o)
    needs_velocity = True

    def __init__(self, reference: Reference, k1=K1, k2=K2, Q=Q_DOB, law: str = "printed",
                 dt: float = 0.002):
        if law not in ("printed", "stable"):
            raise ValueError(f"law must be 'printed' or 'stable', got {law!r}")
        self.name = "dob" if law == "printed" else "dob_stable"
        self.reference, self.law, self.dt = reference, law, dt
        self.k1, self.k2 = np.asarray(k1, float), np.asarray(k2, float)
        self.channels = dob_gains(k1, k2, Q)
        self.K_o = np.array([c.solutions[c.chosen if law == "printed" else c.chosen_stable]
                             for c in self.channels])                              # (n, 2)
        self.BtP = np.array([c.P[1] for c in self.channels])                     # (n, 2)
        self.K_oA = np.array([self.K_o[i] @ c.A for i, c in enumerate(self.channels)])
        self.w0 = np.zeros(len(self.k1))

    def reset(self, x_o0=None):
        self.w0[:] = 0.0

    def step(self, t: float, meas: Measurement, terms) -> np.ndarray:
        e, ed, rdd = state_errors(meas, self.reference, t, "DOB")
        w_hat = self.w0 + self.K_o[:, 0] * e + self.K_o[:, 1] * ed
        u = rdd - self.k1 * ed - self.k2 * e - w_hat
        G = self.BtP if self.law == "printed" else -self.K_oA
        self.w0 += self.dt * (G[:, 0] * e + G[:, 1] * ed)
        return terms.M @ u + terms.N
