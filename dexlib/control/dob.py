"""Disturbance-observer-based tracking control (Sec. VI-B.1, after Liu & Peng 2000)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from . import registry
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


@dataclass(frozen=True, eq=False)       # no ==: the fields are arrays
class DOBGains:
    """The DOB's gains, per pose coordinate (Sec. VI-C by default).

    Attributes
    ----------
    k1, k2 : numpy.ndarray
        The error gains, one per coordinate.
    Q : numpy.ndarray
        The diagonal of Q in A^T P + P A = -Q, two entries per coordinate: coordinate i has
        Q[i] and Q[n + i] (n coordinates).
    """

    k1: np.ndarray = field(default_factory=lambda: K1)
    k2: np.ndarray = field(default_factory=lambda: K2)
    Q: np.ndarray = field(default_factory=lambda: Q_DOB)

    def __post_init__(self):
        for name in ("k1", "k2", "Q"):
            object.__setattr__(self, name, np.asarray(getattr(self, name), float))
        n = len(self.k1)
        if len(self.k2) != n or len(self.Q) != 2 * n:
            raise ValueError(f"k1, k2 need one entry per channel and Q two ({n} channels)")

    def channel(self, i: int) -> DOBGains:
        """The gains of coordinate ``i`` alone (a one-channel DOBGains)."""
        n = len(self.k1)
        return DOBGains(self.k1[i:i + 1], self.k2[i:i + 1], self.Q[[i, n + i]])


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


def dob_gains(gains: DOBGains = DOBGains()) -> list[DOBChannel]:
    """P and K_o per channel for the gains (those of Sec. VI-C by default).

    Parameters
    ----------
    gains : DOBGains
        The error gains and the diagonal of Q.

    Returns
    -------
    list of DOBChannel
        One per channel.

    Raises
    ------
    ValueError
        When A is not Hurwitz (no positive definite P), or a channel has no real K_o.
    """
    k1, k2, Q = gains.k1, gains.k2, gains.Q
    n = len(k1)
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


#: The two readings of the DOB's units: "force", as printed (u = F - N_bar, F = u + N_bar), and
#: "acceleration" (ours: x_ddot = u + w read literally, F = M_bar u + N_bar).
UNITS = ("force", "acceleration")
LAWS = ("printed", "stable")


def _check(law: str, units: str) -> None:
    if law not in LAWS:
        raise ValueError(f"law must be one of {LAWS}, got {law!r}")
    if units not in UNITS:
        raise ValueError(f"units must be one of {UNITS}, got {units!r}")


def channel_loop(m: float, gains: DOBGains, units: str = "force", law: str = "printed",
                 dt: float | None = None) -> np.ndarray:
    """State matrix of one DOB channel in closed loop with the nominal object, for a constant
    reference: the channel's plant m x_ddot = F - N (N = N_bar), the law of :class:`DOB`, state
    (e, e_dot, w0_hat); ``gains`` are the channel's own (one entry in k1 and k2, two in Q:
    :meth:`DOBGains.channel`).

    ``units`` "force" (printed): F = u + N_bar, so e_ddot = u / m; "acceleration": F =
    m u + N_bar, so e_ddot = u.  With ``dt`` the loop as it runs at 2 ms: u held over each step
    (zero-order hold, exact for the double integrator) and w0_hat integrated by forward Euler as
    :meth:`DOB.step` does; the discrete state matrix is returned (stable when every eigenvalue
    is inside the unit circle).

    Raises
    ------
    ValueError
        For an unknown ``units`` or ``law``, m <= 0, gains of more than one channel, or gains
        without a real K_o.
    """
    _check(law, units)
    if not m > 0:
        raise ValueError(f"the channel's inertia m must be positive, got {m!r}")
    if len(gains.k1) != 1:
        raise ValueError(f"channel_loop takes the gains of one channel, got {len(gains.k1)}")
    k1, k2 = gains.k1[0], gains.k2[0]
    ch = dob_gains(gains)[0]
    K_o = ch.solutions[ch.chosen if law == "printed" else ch.chosen_stable]
    g = ch.P[1] if law == "printed" else -(K_o @ ch.A)
    b = 1.0 / m if units == "force" else 1.0
    # u = -(k2 + K_o[0]) e - (k1 + K_o[1]) e_dot - w0
    ku = np.array([-(k2 + K_o[0]), -(k1 + K_o[1]), -1.0])
    if dt is None:
        return np.array([[0.0, 1.0, 0.0], b * ku, [g[0], g[1], 0.0]])
    Phi = np.array([[1.0, dt], [0.0, 1.0]])
    Gam = b * np.array([dt ** 2 / 2, dt])
    top = np.hstack([Phi, np.zeros((2, 1))]) + np.outer(Gam, ku)
    return np.vstack([top, [dt * g[0], dt * g[1], 1.0]])


def pole_table(M_diag, gains: DOBGains = DOBGains(), dt: float = 0.002, channels=("x", "y", "theta")):
    """Per channel and reading of the units, the slowest and fastest closed-loop poles of
    :func:`channel_loop` (continuous, 1/s) and the spectral radius of the loop at ``dt``
    (stable below 1), for the printed observer law; a list of dicts (one per channel and
    reading).  Default gains: those of Sec. VI-C."""
    rows = []
    for units in UNITS:
        for i in range(len(gains.k1)):
            args = (float(M_diag[i]), gains.channel(i), units, "printed")
            lam = np.linalg.eigvals(channel_loop(*args))
            rad = float(np.abs(np.linalg.eigvals(channel_loop(*args, dt=dt))).max())
            rows.append(dict(units=units, channel=channels[i], max_real_1_per_s=float(lam.real.max()),
                             fastest_1_per_s=float(-np.abs(lam).max()) if np.all(lam.real < 0) else float(lam.real.min()),
                             spectral_radius_at_dt=rad, stable_continuous=bool(lam.real.max() < 0),
                             stable_at_dt=rad < 1.0))
    return rows


class DOB:
    """u = r_ddot - k1 e_dot - k2 e - w_hat, w_hat = w0_hat + K_o E, E = [e; e_dot],
    e = x - r; the desired wrench F = u + N_bar (``units="force"``, as printed: Sec. VI-B.1
    writes u = F - N_bar and F = u + N_bar) or F = M_bar u + N_bar (``units="acceleration"``,
    our reading of x_ddot = u + w; :func:`pole_table` compares the two).  ``law``:

    - "printed": w0_hat' = B^T P E, as printed;
    - "stable": w0_hat' = -K_o A E (which equals B^T P E + K_o B K_o E), the standard
      structure, whose error obeys e_w' = -K_o B e_w.

    Measures the object pose and velocity (DOB assumes full state feedback; the velocity is
    taken from the simulator).

    Parameters
    ----------
    reference : Reference
        The object pose to track.
    gains : DOBGains
        The error gains k1, k2 and the diagonal of Q per pose coordinate (Sec. VI-C by default).
    law : {"printed", "stable"}
        The observer law (above).
    dt : float
        The control period, s.
    units : {"force", "acceleration"}
        How u becomes the wrench (above).
    """

    #: whether the simulation hands it the object velocity (Measurement.xd_o)
    needs_velocity = True

    name = "dob"

    def __init__(self, reference: Reference, gains: DOBGains = DOBGains(), law: str = "printed",
                 dt: float = 0.002, units: str = "force"):
        _check(law, units)
        self.reference, self.law, self.dt, self.units = reference, law, dt, units
        self.k1, self.k2 = gains.k1, gains.k2
        self.channels = dob_gains(gains)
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
        return (terms.M @ u if self.units == "acceleration" else u) + terms.N


registry.register("dob", lambda b: DOB(b.reference, dt=b.dt), family="dob", label="DOB as printed")
registry.register("dob_accel", lambda b: DOB(b.reference, dt=b.dt, units="acceleration"), family="dob",
                  label="DOB, acceleration units", change="u read as an acceleration (F = M_bar u + N_bar)")
registry.register("dob_stable", lambda b: DOB(b.reference, law="stable", dt=b.dt, units="acceleration"),
                  family="dob", label="DOB, standard observer law",
                  change="standard observer law, acceleration units")
registry.register("dob_retuned", lambda b: DOB(b.reference, DOBGains(*b.gains[:2], b.gains[2:].ravel()), dt=b.dt),
                  family="dob", label="DOB retuned", change="k1, k2, Q retuned for this hand (dexlib.experiments.baselines)",
                  gain_groups=4, default_gains=registry.searched_gains("dob_retuned"))
