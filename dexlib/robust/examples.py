"""Textbook problems for dexlib.robust: used by its tests and benchmarks, and a quick start
for a new user."""
from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

from . import uncertain as U


def distillation_column() -> ct.StateSpace:
    """Skogestad & Postlethwaite (2005), Sec. 8.12.4: the distillation column with input
    uncertainty (Table 8.2), as a generalized plant P: [udel, w, u] -> [zi, zp, y], for
    ``dksyn(P, 2, 2, [[1, 0], [1, 0]])``."""
    G0 = np.array([[87.8, -86.4], [108.2, -109.6]])
    G = ct.ss(-np.eye(2) / 75, G0 / 75, np.eye(2), np.zeros((2, 2)),
              inputs=["ug[0]", "ug[1]"], outputs=["yg[0]", "yg[1]"], name="G")
    wp, wi = ct.ss(ct.tf([0.5, 0.05], [1, 1e-6])), ct.ss(ct.tf([1, 0.2], [0.5, 1]))
    Wp = ct.ss(ct.append(wp, wp), inputs=["v[0]", "v[1]"], outputs=["zp[0]", "zp[1]"], name="Wp")
    Wi = ct.ss(ct.append(wi, wi), inputs=["u[0]", "u[1]"], outputs=["zi[0]", "zi[1]"], name="Wi")
    s1 = ct.summing_junction(inputs=["u", "udel"], output="ug", dimension=2, name="s1")
    s2 = ct.summing_junction(inputs=["yg", "w"], output="v", dimension=2, name="s2")
    neg = ct.ss([], [], [], -np.eye(2), inputs=["v[0]", "v[1]"], outputs=["y[0]", "y[1]"], name="neg")
    ins = ["udel[0]", "udel[1]", "w[0]", "w[1]", "u[0]", "u[1]"]
    outs = ["zi[0]", "zi[1]", "zp[0]", "zp[1]", "y[0]", "y[1]"]
    return ct.ss(ct.interconnect([G, Wp, Wi, s1, s2, neg], inplist=ins, outlist=outs,
                                 inputs=ins, outputs=outs))


def mass_spring_damper(m_percentage: float = 20.0, controller=None) -> U.UncertainSystem:
    """1 / (m s^2 + c s + k) in unit feedback with ``controller``, written the way a
    python-control user writes it: m = ``ureal('m', 1, percentage=m_percentage)``,
    k = ``ureal('k', 4, percentage=30)``, c = 0.5; by default the filtered PID
    20 + 10 / s + 5 s / (0.01 s + 1).  At the defaults the exact robust stability margin is 5
    (the mass reaches 0 first; tests/robust/test_small_systems.py derives it from the
    characteristic polynomial).

    Parameters
    ----------
    m_percentage : float
        The mass's uncertainty, in percent of its nominal 1 kg.
    controller : control.LTI or float, optional
        The controller in the forward path (default: the filtered PID above).

    Returns
    -------
    UncertainSystem
        The closed loop from the reference to the position.

    Examples
    --------
    >>> from dexlib.robust import robstab
    >>> r = robstab(mass_spring_damper())
    >>> print(f"{r.lower:.3f} <= k <= {r.upper:.3f}, certified: {r.certified}")
    4.973 <= k <= 5.000, certified: True
    """
    m = U.ureal("m", 1.0, percentage=m_percentage)
    k = U.ureal("k", 4.0, percentage=30)
    s = U.tf("s")
    if controller is None:
        p = ct.tf("s")
        controller = 20.0 + 10.0 / p + 5.0 * p / (0.01 * p + 1.0)
    return U.feedback(U.series(controller, 1 / (m * s ** 2 + 0.5 * s + k)), 1)


def two_mass_spring(k_unc: float = 0.6) -> ct.StateSpace:
    """Two unit masses joined by a spring k = 1 + ``k_unc`` delta (delta real, |delta| <= 1),
    the first also held by a unit spring to the ground, both lightly damped (0.01 N s/m): the
    force u acts on the first mass, a disturbance force d on the second, and the second's
    position x2 is measured with noise (0.01 n).  Performance: 0.3 (s + 0.3)/(s + 0.003) x2
    and 0.05 u.  Generalized plant [w, d, n, u] -> [z, e1, e2, y] for
    ``dksyn(P, 1, 1, [[-1, 0]], mixed=True)``: real parametric uncertainty where D-G-K
    reaches robust performance (mixed mu < 1) and D-K does not."""
    k0, kg, c = 1.0, 1.0, 0.01
    A = np.array([[0, 0, 1, 0], [0, 0, 0, 1],
                  [-k0 - kg, k0, -2 * c, c], [k0, -k0, c, -c]], float)
    B = np.array([[0, 0, 0], [0, 0, 0], [-1, 0, 1], [1, 1, 0]], float)   # [w, d, u]
    C = np.array([[k_unc * k0, -k_unc * k0, 0, 0], [0, 1, 0, 0]], float)  # [z, x2]
    G = ct.ss(A, B, C, np.zeros((2, 3)), inputs=["w", "d", "u"], outputs=["z", "x2"], name="G")
    Wp = ct.ss(ct.tf([0.3, 0.09], [1, 0.003]), inputs=["x2"], outputs=["e1"], name="Wp")
    Wu = ct.ss([], [], [], [[0.05]], inputs=["u"], outputs=["e2"], name="Wu")
    Wn = ct.ss([], [], [], [[0.01]], inputs=["n"], outputs=["nn"], name="Wn")
    sj = ct.summing_junction(inputs=["x2", "nn"], output="y", name="sj")
    ins, outs = ["w", "d", "n", "u"], ["z", "e1", "e2", "y"]
    return ct.ss(ct.interconnect([G, Wp, Wu, Wn, sj], inplist=ins, outlist=outs,
                                 inputs=ins, outputs=outs))


@dataclass(frozen=True)
class Sliver:
    """A real-parameter loop whose only instability is a thin sliver inside a face of the box,
    at a lightly damped resonance: the characteristic polynomial
    s^2 + a (1 + c (d2 - t0)^2 - d1) s + w0^2, a = 2 zeta w0, is Hurwitz exactly when
    d1 < 1 + c (d2 - t0)^2, so the true margin is 1, at d = (1, t0) and w0 rad/s, and past it
    the unstable set is a parabola of width ~ 2 sqrt((k - 1) / c) in d2.  d2 enters squared: a
    repeated scalar (split as sqrt(c) per pass, which keeps M balanced).  With ``decoy``, a
    second, well-damped loop s^2 + w_d s + w_d^2 (1 + (d3 + d4) / (2 k_decoy)) whose margin
    ``k_decoy`` sits at the vertex d3 = d4 = -k_decoy.

    Attributes
    ----------
    c : float
        The parabola's curvature.
    t0 : float
        Its apex in d2.
    zeta : float
        The resonance's damping.
    w0 : float
        The resonance, rad/s.
    decoy : bool
        Whether the decoy loop is appended.
    k_decoy : float
        The decoy's margin.
    w_decoy : float
        The decoy's natural frequency, rad/s.

    Examples
    --------
    >>> M, blk = Sliver(decoy=False).loop()
    >>> from dexlib.robust import spectral_abscissa
    >>> spectral_abscissa(M, np.diag([0.999, 0.3, 0.3])) < 0 < spectral_abscissa(M, np.diag([1.001, 0.3, 0.3]))
    True
    """

    c: float = 1000.0
    t0: float = 0.3
    zeta: float = 1e-3
    w0: float = 10.0
    decoy: bool = True
    k_decoy: float = 1.1
    w_decoy: float = 3.0

    def loop(self) -> tuple[ct.StateSpace, list]:
        """The loop M and its structure: [[-1, 0], [-2, 0]] (+ [[-1, 0], [-1, 0]] with the
        decoy), for d1, d2 (twice), d3, d4."""
        c, t0, w0 = self.c, self.t0, self.w0
        a, r = 2 * self.zeta * w0, np.sqrt(c)
        A = np.array([[0.0, 1.0], [-w0 ** 2, -a * (1 + c * t0 ** 2)]])
        # w1 = d1 z1, z1 = v;  w2 = d2 z2, z2 = r v;  w3 = d2 z3, z3 = r w2  (so w3 = c d2^2 v)
        B = np.zeros((2, 3))
        B[1] = [a, 2 * a * r * t0, -a]
        C = np.zeros((3, 2))
        C[0, 1], C[1, 1] = 1.0, r
        D = np.zeros((3, 3))
        D[2, 1] = r
        M, blk = ct.ss(A, B, C, D), [[-1, 0], [-2, 0]]
        if self.decoy:
            wd = self.w_decoy
            Ad = np.array([[0.0, 1.0], [-wd ** 2, -wd]])
            Bd = np.zeros((2, 2))
            Bd[1] = -wd ** 2 / (2 * self.k_decoy)
            Cd = np.zeros((2, 2))
            Cd[:, 0] = 1.0
            M = ct.append(M, ct.ss(Ad, Bd, Cd, np.zeros((2, 2))))
            blk = blk + [[-1, 0], [-1, 0]]
        return M, blk

    def box_stable(self, centre, radius) -> bool:
        """Exactly whether every point of the box ``centre +- radius`` (d1, d2[, d3, d4]) keeps
        the loop stable, from the Hurwitz conditions: d1 < 1 + c (d2 - t0)^2 on the whole box,
        and d3 + d4 > -2 k_decoy.  The independent truth for its tests."""
        lo, hi = np.asarray(centre, float) - radius, np.asarray(centre, float) + radius
        d2_near = np.clip(self.t0, lo[1], hi[1])            # where the parabola is lowest on the box
        ok = hi[0] < 1 + self.c * (d2_near - self.t0) ** 2
        if self.decoy:
            ok = ok and lo[2] + lo[3] > -2 * self.k_decoy
        return bool(ok)

    def box_mu(self, centre, radius, k_max: float = 1e3) -> float:
        """Exact mu of the loop recentred on the box ``centre +- radius``
        (:func:`dexlib.robust.robstab.recentre`): 1 / k for the smallest k at which the box
        ``centre +- k radius`` holds an unstable point (0 when none up to ``k_max``), by
        bisection on :meth:`box_stable`, which is monotone in k."""
        def ok(k):
            return self.box_stable(centre, k * np.asarray(radius, float))
        if ok(k_max):
            return 0.0
        lo, hi = 0.0, k_max
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if ok(mid) else (lo, mid)
            if hi - lo <= 1e-15 * hi:
                break
        return 1.0 / hi


def mathworks_robstab_loop(open_loop: bool = False):
    """MathWorks, robstab reference page: G = tf([1 3 1+r^2], [1 q1+q2 q1+q2 6q1+6q2+2q1q2]),
    r = 0.1, in unit negative feedback (``open_loop``: G itself), q1 real in [0.3, 2.5] (nominal
    1.4), q2 real in [0, 1.7] (nominal 0.85), built with :mod:`dexlib.robust.uncertain`.  The loop is unstable only
    inside the disc (q1 - 1)^2 + (q2 - 1)^2 < 0.01, strictly inside the box: the exact margin
    is 3/11 (at q1 = 1.1, q2 = 1, sqrt(5.1) rad/s).  q2 enters bilinearly: a repeated block.

    Examples
    --------
    >>> from dexlib.robust import lftdata
    >>> lftdata(mathworks_robstab_loop())[1].tolist()
    [[-1, 0], [-2, 0]]
    """
    q1 = U.ureal("q1", 1.4, range=(0.3, 2.5))
    q2 = U.ureal("q2", 0.85, range=(0.0, 1.7))
    r = 0.1
    a0 = 6 * q1 + 6 * q2 + 2 * q1 * q2
    A = U.block([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-1 * a0, -1 * (q1 + q2), -1 * (q1 + q2)]])
    G = U.state_space(A, np.array([[0.0], [0.0], [1.0]]), np.array([[1 + r ** 2, 3.0, 1.0]]), np.zeros((1, 1)))
    return G if open_loop else U.feedback(G, 1)


def window_loop(centre=(0.5, -0.3), semi_axes=(0.1, 0.1), a1: float = 2.0):
    """A system unstable only inside an ellipsoid strictly inside the box:
    the characteristic polynomial s^3 + a_2 s^2 + a_1 s + a_0 with a_2 = 1 and
    a_0 = a_1 - c (sum_i ((p_i - centre_i) / semi_i)^2 - 1), so that its Hurwitz determinant
    a_2 a_1 - a_0 is negative exactly inside the ellipsoid; the parameters p_i are ureals
    (nominal 0, +-1, each entering squared: a repeated block), and the crossing is at
    sqrt(a_1) rad/s.  c is chosen so that a_0 >= a_1 / 2 on the box of the margin (no real
    root reaches 0 first).  The exact margin is :func:`window_margin`.

    Examples
    --------
    >>> from dexlib.robust import lftdata
    >>> lftdata(window_loop())[1].tolist()
    [[-2, 0], [-2, 0]]
    """
    k = window_margin(centre, semi_axes)
    widest = sum(((k + abs(float(m))) / float(sd)) ** 2 for m, sd in zip(centre, semi_axes))
    c = 0.5 * a1 / (widest - 1.0)
    ps = [U.ureal(f"p{i + 1}", 0.0, plusminus=1.0) for i in range(len(centre))]
    quad = sum(((p - float(m)) * (1.0 / float(s))) * ((p - float(m)) * (1.0 / float(s)))
               for p, m, s in zip(ps, centre, semi_axes))
    a0 = a1 - c * (quad - 1.0)
    A = U.block([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-1 * a0, -a1, -1.0]])
    return U.state_space(A, np.array([[0.0], [0.0], [1.0]]), np.array([[1.0, 0.0, 0.0]]), np.zeros((1, 1)))


def window_margin(centre, semi_axes) -> float:
    """The exact margin of :func:`window_loop`: the smallest k for which the box k [-1, 1]^n
    meets the ellipsoid, by bisection on the exact distance test (per coordinate, the point of
    the box nearest the centre; the ellipsoid's distance is convex, so this is exact)."""
    m, s = np.abs(np.asarray(centre, float)), np.asarray(semi_axes, float)

    def meets(k):
        near = np.clip(m, -k, k)
        return float((((near - m) / s) ** 2).sum()) <= 1.0
    lo, hi = 0.0, float(m.max())
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if meets(mid) else (mid, hi)
    return hi


def companion_sliver(c: float = 1000.0, t0: float = 0.35, zeta: float = 1e-3, w0: float = 10.0,
                     k_decoy: float | None = 1.1):
    """The structure of ``robstab_sliver_decoy.npz``: four non-repeated real scalars, each
    entering the last row of a companion form once (rank one, affine), whose thin sliver of
    instability comes from the Hurwitz determinant, not from a square in the LFT.

    Block 1 (d1, d2): (s + 1)(s^2 + 2 zeta w0 s + w0^2) with its coefficients a_0, a_1, a_2
    moved affinely by d1 and d2 so that the Hurwitz determinant a_2 a_1 - a_0 is
    g1 (1 + c (d2 - t0)^2 - d1): unstable beyond a parabola of curvature ``c`` whose apex
    (1, t0) lies inside the face d1 = +k.  Block 2 (d3, d4), with ``k_decoy``: the
    well-damped (s + 1)(s^2 + 1.2 s + 4), d3 on a_2 and d4 on a_1, whose Hurwitz
    determinant (2.2 + d3)(5.2 + gamma d4) - 4 vanishes first at the vertex
    d3 = d4 = -k_decoy.  With the defaults this is the shared case itself.

    Returns
    -------
    M : control.StateSpace
    blk : list
        [[-1, 0]] per scalar: 2 without the decoy, 4 with it.
    margin : float
        The exact margin, from the Hurwitz conditions (cubics: a_0, a_1, a_2 > 0 and
        a_2 a_1 > a_0): the smallest of 1 (the apex, for |t0| < 1), each coefficient's zero
        over the box, and ``k_decoy``.
    witness : ndarray
        A point at 1.001 ``margin`` (the apex, a coefficient's zero or the decoy's vertex)
        where the loop is unstable.

    Examples
    --------
    >>> from dexlib.robust import spectral_abscissa
    >>> M, blk, k, w = companion_sliver(k_decoy=None)
    >>> round(k, 6), spectral_abscissa(M, np.diag(w)) > 0
    (1.0, True)
    """
    if abs(t0) >= 1:
        raise ValueError(f"companion_sliver: the apex t0 = {t0} must lie inside the face (|t0| < 1)")
    a2, a1, a0 = 1 + 2 * zeta * w0, w0 ** 2 + 2 * zeta * w0, w0 ** 2
    g1 = (a2 * a1 - a0) / (1 + c * t0 ** 2)
    # a = a_nom + d1 (g1, 0, 0) + d2 (v0, v1, v2): v1 v2 = g1 c gives the square, v0 the apex
    v2 = np.sqrt(g1 * c * a2 / a1)
    v1 = v2 * a1 / a2
    v0 = a2 * v1 + a1 * v2 + 2 * g1 * c * t0
    A = np.zeros((3, 3))
    A[0, 1] = A[1, 2] = 1.0
    A[2] = [-a0, -a1, -a2]
    B = np.zeros((3, 2))
    B[2] = 1.0
    C = -np.array([[g1, 0.0, 0.0], [v0, v1, v2]])
    zeros = [a0 / (g1 + abs(v0)), a1 / v1, a2 / v2]
    margin = min([1.0] + zeros)
    i = int(np.argmin(zeros))
    if margin == 1.0:
        witness = [1.001, t0]
    elif i == 0:
        witness = list(-1.001 * margin * np.sign([g1, v0]))
    else:
        witness = [0.0, -1.001 * margin]
    M = ct.ss(A, B, C, np.zeros((2, 2)))
    if k_decoy is not None:
        gamma = (5.2 - 4 / (2.2 - k_decoy)) / k_decoy
        Ad = np.zeros((3, 3))
        Ad[0, 1] = Ad[1, 2] = 1.0
        Ad[2] = [-4.0, -5.2, -2.2]
        Cd = np.zeros((2, 3))
        Cd[0, 2], Cd[1, 1] = -1.0, -gamma
        M = ct.append(M, ct.ss(Ad, B.copy(), Cd, np.zeros((2, 2))))
        if k_decoy < margin:
            witness = [0.0, 0.0]
        margin = min(margin, k_decoy)
        witness = witness + ([-1.001 * k_decoy] * 2 if margin == k_decoy else [0.0, 0.0])
    return M, [[-1, 0]] * len(witness), float(margin), np.array(witness, float)
