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
