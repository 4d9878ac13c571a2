"""The weight-tuning panel of notebook 02 (Sec. IV-B): sliders on every weight, redrawn live."""
from __future__ import annotations

from functools import partial

import ipywidgets as w
import matplotlib.pyplot as plt

from dexlib.experiments.tuning import nominal_design
from dexlib.figures import plot_pose_response, plot_weights
from dexlib.model.lft import Plant
from dexlib.synthesis.weights import PAPER_WEIGHTS, WeightSpec, from_spec


def weight_panel(G: Plant, step=None):
    """ipywidgets panel: sliders for every weight's omega_c, G_l, G_h, a_i, n; the magnitude
    plots and the nominal closed loop redraw as they move.

    Parameters
    ----------
    G : Plant
        The planar plant (:func:`dexlib.model.lft.load_plant`).
    step : array_like, optional
        The reference step of the nominal loop's response (the paper's step by default).

    Returns
    -------
    ipywidgets.VBox
        The panel.
    """
    # a change redraws once, on release: each redraw is a nominal H-infinity design
    log = partial(w.FloatLogSlider, base=10, step=0.05, continuous_update=False)
    sliders = {}
    for name, s in PAPER_WEIGHTS.items():
        row = {}
        if s.omega_c is not None:
            row["omega_c"] = log(value=s.omega_c, min=-1, max=4, description=f"{name} omega_c")
        row["G_l"] = log(value=s.G_l, min=-5, max=4, description=f"{name} G_l")
        if s.G_l != s.G_h:
            row["G_h"] = log(value=s.G_h, min=-5, max=4, description=f"{name} G_h")
        for i, ai in enumerate(s.a):
            row[f"a{i + 1}"] = log(value=ai, min=-2, max=2, description=f"{name} a{i + 1}")
        row["n"] = w.IntSlider(value=s.n, min=1, max=3, description=f"{name} n", continuous_update=False)
        sliders[name] = row
    out = w.Output()

    def specs_now():
        sp = {}
        for name, row in sliders.items():
            s = PAPER_WEIGHTS[name]
            G_l = row["G_l"].value
            G_h = row["G_h"].value if "G_h" in row else G_l
            sp[name] = WeightSpec(row["omega_c"].value if "omega_c" in row else None, G_l, G_h,
                                  tuple(row[f"a{i + 1}"].value for i in range(len(s.a))), row["n"].value)
        return sp

    def redraw(_=None):
        with out:
            out.clear_output(wait=True)
            sp = specs_now()
            fig, ax = plt.subplots(2, 4, figsize=(15, 6))
            try:
                Ws = {k: from_spec(v) for k, v in sp.items()}
                plot_weights(Ws, ax[0])
                des = nominal_design(G, sp, step)
                plot_pose_response(des.t, des.y, step, ax[1, :3],
                                   title=f"nominal loop: gamma = {des.gamma:.3g}, "
                                         f"settling {des.settling:.2f} s")
                ax[1, 3].plot(des.t, des.u)
                ax[1, 3].set_xlabel("time [s]")
                ax[1, 3].set_ylabel("u [m/s^2, rad/s^2]")
            except (ValueError, RuntimeError) as e:
                ax[1, 0].text(0, 0.5, f"no design: {e}", wrap=True)
            fig.tight_layout()
            plt.show()

    for row in sliders.values():
        for s in row.values():
            s.observe(redraw, names="value")
    redraw()
    boxes = [w.VBox(list(row.values())) for row in sliders.values()]
    return w.VBox([w.HBox(boxes), out])
