"""Textbook problems for dexlib.robust: used by its tests and benchmarks, and a quick start
for a new user."""
from __future__ import annotations

import control as ct
import numpy as np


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
