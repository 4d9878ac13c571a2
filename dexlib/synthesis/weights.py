"""Weighting functions of Sec. IV-B, Eq. (18), and the paper's values (table of Sec. VI-C)."""
from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np


@dataclass(frozen=True)
class WeightSpec:
    """Parameters of one weighting function of Eq. (18).

    Attributes
    ----------
    omega_c : float or None
        Cross-over frequency, rad/s (None for a constant weight).
    G_l : float
        Low-frequency gain.
    G_h : float
        High-frequency gain.
    a : tuple of float
        Per-channel weights a_i.
    n : int
        Order.
    """

    omega_c: float | None   #: cross-over frequency, rad/s (None for a constant weight)
    G_l: float              #: low-frequency gain
    G_h: float              #: high-frequency gain
    a: tuple = (1.0, 1.0, 1.0)  #: per-channel weights a_i
    n: int = 1              #: order


#: The table of Sec. VI-C.
PAPER_WEIGHTS = {
    "W_perf": WeightSpec(2 * np.pi, 1100.0, 0.9, (1.0, 1.0, 2.0), 2),
    "W_u": WeightSpec(None, 1e-4, 1e-4, (1.0, 1.0, 0.5), 1),
    "W_dis": WeightSpec(200 * np.pi, 80.0, 0.1, (1.0, 1.0, 10.0), 2),
    "W_n": WeightSpec(20 * np.pi, 0.1, 10.0, (1.0, 1.0, 1.0), 1),
}


def pole(omega_c: float, G_l: float, G_h: float) -> float:
    """The pole p = sqrt((G_h^2 - 1) / (1 - G_l^2)) omega_c of Eq. (18) (checks the inputs).

    Parameters
    ----------
    omega_c : float
        Cross-over frequency, rad/s.
    G_l, G_h : float
        Low- and high-frequency gains.

    Returns
    -------
    float
        The pole p, rad/s.

    Raises
    ------
    ValueError
        Naming the condition that fails: positive gains, omega_c > 0, G_l and G_h on
        opposite sides of 1.
    """
    if not (G_l > 0 and G_h > 0):
        raise ValueError(f"weight gains must be positive, got G_l = {G_l}, G_h = {G_h}")
    if omega_c is None or not omega_c > 0 or not np.isfinite(omega_c):
        raise ValueError(f"omega_c must be a positive frequency in rad/s, got {omega_c}")
    ratio = (G_h ** 2 - 1.0) / (1.0 - G_l ** 2) if G_l != 1.0 else np.nan
    if not ratio > 0:
        raise ValueError(
            f"Eq. (18) has no real pole for G_l = {G_l}, G_h = {G_h}: they must lie on "
            f"opposite sides of 1 (|W| crosses 1 at omega_c)")
    return float(np.sqrt(ratio) * omega_c)


def weight_siso(omega_c, G_l, G_h, n: int = 1) -> ct.StateSpace:
    """W_ii(s) of Eq. (18): ((G_h s + G_l p) / (s + p))^n; constant G_l^n when G_l == G_h."""
    if int(n) != n or n < 1:
        raise ValueError(f"the order n of a weighting function must be an integer >= 1, got {n}")
    n = int(n)
    if G_l == G_h:
        if not G_l > 0:
            raise ValueError(f"weight gains must be positive, got G_l = G_h = {G_l}")
        return ct.ss([], [], [], [[G_l ** n]])
    p = pole(omega_c, G_l, G_h)
    # one section: G_h + p (G_l - G_h) / (s + p); n sections in series
    sec = ct.ss([[-p]], [[1.0]], [[p * (G_l - G_h)]], [[G_h]])
    W = sec
    for _ in range(n - 1):
        W = ct.series(W, sec)
    return W


def weight(omega_c, G_l, G_h, a=(1.0, 1.0, 1.0), n: int = 1) -> ct.StateSpace:
    """Diagonal weighting function W(s) = diag(a_i W_ii(s)) of Eq. (18).

    Parameters
    ----------
    omega_c : float or None
        Cross-over frequency, rad/s (ignored for a constant weight, G_l == G_h).
    G_l, G_h : float
        Low- and high-frequency gains (per section): |W_ii(0)| = G_l^n, |W_ii(inf)| = G_h^n.
    a : sequence of float
        Channel weights a_i (one per channel; 3 for the paper's planar hand).
    n : int
        Order.

    Returns
    -------
    control.StateSpace
        len(a) x len(a) diagonal weight; constant (no states) when G_l == G_h.

    Raises
    ------
    ValueError
        When G_l and G_h lie on the same side of 1, omega_c <= 0, n < 1, or a gain or a_i is
        not positive.
    """
    a = np.asarray(a, float)
    if a.ndim != 1 or np.any(a <= 0):
        raise ValueError(f"channel weights a_i must be positive, got {a}")
    Wi = weight_siso(omega_c, G_l, G_h, n)
    return ct.append(*[Wi * float(ai) for ai in a])


def from_spec(spec: WeightSpec, channels: int = 3) -> ct.StateSpace:
    """:func:`weight` from a :class:`WeightSpec`; ``a`` is cycled to ``channels`` entries
    (the 3D hand's six channels reuse the translation/rotation pattern).

    Parameters
    ----------
    spec : WeightSpec
        The weight's parameters (:data:`PAPER_WEIGHTS`, say).
    channels : int
        The number of channels, n_x (3 planar, 6 in 3D).

    Returns
    -------
    control.StateSpace
        channels x channels diagonal weight.

    Raises
    ------
    ValueError
        As :func:`weight`.
    """
    a = np.asarray(spec.a, float)
    if channels != len(a):
        a = np.concatenate([np.full(channels // 2, a[0]), np.full(channels - channels // 2, a[-1])])
    return weight(spec.omega_c, spec.G_l, spec.G_h, a, spec.n)
