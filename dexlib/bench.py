"""Benchmarks (``make bench``): wall-clock times of the expensive steps, on this machine.

Run ``python -m dexlib.bench``.  Targets (issue: mu-synthesis): the planar D-K iteration
under 60 s; mussv of the planar closed loop over 200 frequencies under 5 s with the bounds
within 5% at the peak.
"""
from __future__ import annotations

import os
import platform
import time

import numpy as np


def _timed(f, repeat: int = 1):
    best, out = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t)
    return best, out


def main():
    from . import MODELS, lft, plant as pl
    from .design import nominal_floor, scale_performance, uncertainty_loop
    from .robust import dksyn, mussv, load_controller
    from .robust.mu import default_omega

    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"python {platform.python_version()}")
    G = lft.load_plant(MODELS / "controllers" / "plant_2d.npz")
    P = pl.generalized_plant(G)
    P = scale_performance(P, 1.0 / nominal_floor(P))   # as dexlib.design.design does
    s = pl.sizes(P)
    t_dk, res = _timed(lambda: dksyn(P, s["ny"], s["nu"], G["blk"], max_iter=4, fit_order=2,
                                     progress=False, verbose=False))
    print(f"D-K iteration, planar hand: {t_dk:.1f} s ({len(res.history)} K-steps, peak mu "
          f"{res.mu_peak:.4g}, K order {res.K.nstates})   target < 60 s")
    f = load_controller(MODELS / "controllers" / "K_2d.npz")
    M = uncertainty_loop(f["P"], f["K"], {k: f[k] for k in ("nw", "nd", "nu", "nz", "ne", "ny")})
    om = default_omega(M, 200)
    t_mu, r = _timed(lambda: mussv(M, f["blk"], om), repeat=2)
    gap = (r.peak_upper - r.peak_lower) / r.peak_upper
    print(f"mussv, planar closed loop, {len(om)} frequencies: {t_mu:.2f} s; peak upper {r.peak_upper:.4f}, "
          f"lower {r.peak_lower:.4f} (gap {100 * gap:.2f}%) on the grid and at w = inf   targets < 5 s, gap < 5%")


if __name__ == "__main__":
    main()
