"""Block diagrams of Figs. 1-3, drawn by matplotlib (no external graph tool).

Each diagram is described as data (:data:`FIG1`, :data:`FIG2`, :data:`FIG3`: blocks, sums,
and wires with the paper's signal names) and drawn by :func:`draw`.  Fig. 2's external signals
are those :func:`dexlib.synthesis.plant.generalized_plant` wires (tested against its signal labels).
"""
from __future__ import annotations

import matplotlib.pyplot as plt
from matplotlib.patches import Circle, FancyBboxPatch

# A diagram: blocks {name: (x, y, w, h, label)}, sums {name: (x, y, signs)},
# wires [(from, to, label, route)] where from/to are a block or sum name or a free point
# (x, y), and route an optional list of corner points.

FIG1 = dict(
    title="Fig. 1: the dual-stage grasp controller",
    size=(7.0, 2.4),
    blocks={
        "K": (2.6, 1.5, 1.6, 0.9, "robust\ncontroller K"),
        "FL": (5.0, 1.5, 2.2, 0.9, "feedback\nlinearization (13)\nF = M̄u + N̄"),
        "MC": (7.9, 1.5, 2.4, 0.9, "manipulation\ncontroller: QP (19)\n+ τ = J_hᵀ f*"),
        "H": (10.8, 1.5, 2.0, 0.9, "hand + object\n(MuJoCo, 2 ms)"),
    },
    sums={"s_e": (1.2, 1.5, "r: +, y + n: -"), "s_n": (10.8, 0.2, "++"), "s_d": (10.8, 2.7, "++")},
    wires=[((0.0, 1.5), "s_e", "r", None), ("s_e", "K", "e", None), ("K", "FL", "u", None),
           ("FL", "MC", "F", None), ("MC", "H", "τ", None),
           ((12.3, 2.7), "s_d", "u_dis", None), ("s_d", "H", "", None),
           ("H", "s_n", "y", [(12.05, 1.5), (12.05, 0.2)]),
           ((12.3, -0.5), "s_n", "n", [(10.8, -0.5)]),
           ("s_n", "s_e", "y + n", [(1.2, 0.2)])],
    inputs=["r", "u_dis", "n"], outputs=["y"],
)

FIG2 = dict(
    title="Fig. 2: the generalized plant P_general with weighting functions",
    size=(7.0, 3.3),
    blocks={
        "D": (6.0, 4.3, 1.4, 0.7, "Δ"),
        "G": (6.0, 2.5, 3.6, 1.4, "G_NL with FL (Eq. 15)\nẋ = Ax + L₁w + B_F(u + d)\nz = R₁Ax + R₁L₁w\n    + R₁B_F(u + d)"),
        "Wd": (2.0, 3.4, 1.3, 0.7, "W_dis"),
        "Wu": (2.2, 0.9, 1.2, 0.7, "W_u"),
        "Wn": (10.9, 0.6, 1.2, 0.7, "W_n"),
        "Wp": (11.3, 3.4, 1.3, 0.7, "W_perf"),
    },
    sums={"s_u": (3.2, 2.2, "u: +, d: +"), "s_e": (9.4, 2.2, "r: +, y: -, W_n n: -")},
    wires=[((0.2, 3.4), "Wd", "u_dis", None), ("Wd", "s_u", "d", [(3.2, 3.4)]),
           ((0.2, 2.2), "s_u", "u", None), ((1.0, 2.2), "Wu", "", [(1.0, 0.9)]),
           ("Wu", (3.9, 0.9), "w_u", None),
           ("s_u", "G", "u + d", None),
           ("D", "G", "w", [(4.0, 4.3), (4.0, 2.9)]),
           ("G", "D", "z", [(8.1, 2.9), (8.1, 4.3)]),
           ("G", "s_e", "y", None),
           ((9.4, 3.7), "s_e", "r", None),
           ((12.4, 0.6), "Wn", "n", None), ("Wn", "s_e", "", [(9.4, 0.6)]),
           ("s_e", "Wp", "e", [(10.1, 2.2), (10.1, 3.4)]), ("Wp", (12.9, 3.4), "w_perf", None),
           ("s_e", (12.9, 2.2), "e (to K)", None)],
    inputs=["w", "r", "u_dis", "n", "u"], outputs=["z", "w_perf", "w_u", "e"],
)

FIG3 = dict(
    title="Fig. 3: the closed loop as a lower LFT, F_l(P_general, K), with Δ on top",
    size=(5.5, 3.2),
    blocks={
        "D": (4.0, 3.6, 1.4, 0.7, "Δ"),
        "P": (4.0, 2.0, 2.6, 1.2, "P_general"),
        "K": (4.0, 0.4, 1.4, 0.7, "K"),
    },
    sums={},
    wires=[("D", "P", "w", [(2.2, 3.6), (2.2, 2.3)]), ("P", "D", "z", [(5.8, 2.3), (5.8, 3.6)]),
           ((0.3, 1.9), "P", "d = {r, u_dis, n}", None), ("P", (7.7, 1.9), "e = {w_perf, w_u}", None),
           ("P", "K", "e", [(5.8, 1.6), (5.8, 0.4)]), ("K", "P", "u", [(2.2, 0.4), (2.2, 1.6)])],
    inputs=["d"], outputs=["e"],
)


def _anchor(spec, node, toward):
    """Where a wire leaves/enters ``node``: the point of its box (or circle) facing ``toward``."""
    if isinstance(node, tuple):
        return node
    if node in spec["blocks"]:
        x, y, w, h, _ = spec["blocks"][node]
        tx, ty = toward
        inside_y, inside_x = abs(ty - y) <= h / 2, abs(tx - x) <= w / 2
        if inside_y or (not inside_x and abs(tx - x) * h >= abs(ty - y) * w):
            return (x + (w / 2 if tx > x else -w / 2), min(max(ty, y - h / 2), y + h / 2))
        return (min(max(tx, x - w / 2), x + w / 2), y + (h / 2 if ty > y else -h / 2))
    x, y, _ = spec["sums"][node]
    tx, ty = toward
    r = 0.15
    if abs(tx - x) >= abs(ty - y):
        return (x + (r if tx > x else -r), y)
    return (x, y + (r if ty > y else -r))


def _center(spec, node):
    if isinstance(node, tuple):
        return node
    if node in spec["blocks"]:
        return spec["blocks"][node][:2]
    return spec["sums"][node][:2]


def draw(spec: dict, ax=None):
    """Draw a diagram described as :data:`FIG1`-:data:`FIG3` are."""
    if ax is None:
        _, ax = plt.subplots(figsize=spec["size"])
        ax.set_position((0.01, 0.01, 0.98, 0.88))      # the whole width: the text is sized for it
    for x, y, w, h, label in spec["blocks"].values():
        ax.add_patch(FancyBboxPatch((x - w / 2, y - h / 2), w, h, boxstyle="round,pad=0.02",
                                    fc="#eef3fb", ec="k", lw=1.0))
        ax.text(x, y, label, ha="center", va="center", fontsize=8)
    for x, y, signs in spec["sums"].values():
        ax.add_patch(Circle((x, y), 0.15, fc="w", ec="k", lw=1.0))
        ax.text(x, y, "Σ", ha="center", va="center", fontsize=8)
        if len(signs) > 2 and ":" in signs:
            # under the sum and the block it feeds, clear of the wire that comes up into it
            ax.text(x + 0.12, y - 0.5, signs, ha="left", va="top", fontsize=8, color="0.35")
    for src, dst, label, route in spec["wires"]:
        pts_mid = list(route or [])
        first_target = pts_mid[0] if pts_mid else _center(spec, dst)
        last_source = pts_mid[-1] if pts_mid else _center(spec, src)
        pts = [_anchor(spec, src, first_target)] + pts_mid + [_anchor(spec, dst, last_source)]
        for a, b in zip(pts[:-1], pts[1:]):
            ax.plot([a[0], b[0]], [a[1], b[1]], "k-", lw=1.0)
        ax.annotate("", xy=pts[-1], xytext=pts[-2],
                    arrowprops=dict(arrowstyle="-|>", lw=1.0, color="k", shrinkA=0, shrinkB=0))
        if label:
            a, b = pts[0], pts[1]
            mid = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)
            if abs(a[0] - b[0]) < 1e-9:        # a vertical wire: the label beside it, not on it
                ax.text(mid[0] + 0.12, mid[1], label, ha="left", va="center", fontsize=8, color="#1f3b73")
            else:
                ax.text(mid[0], mid[1] + 0.12, label, ha="center", va="bottom", fontsize=8, color="#1f3b73")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.margins(0.03)
    ax.axis("off")
    ax.set_title(spec["title"])
    return ax.figure
