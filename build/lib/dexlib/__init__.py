"""dexlib: reproducibility library for *Robust Dexterous Manipulation under Object Dynamics
Uncertainties* (Fan, Sun, Zheng, Gao, Tomizuka, 2017).

Packages, bottom to top (each imports only those below it; ``make test`` checks this):

- :mod:`dexlib.paths`, :mod:`dexlib.io`  where files live; atomic writes and artifacts.
- :mod:`dexlib.robust`       mu analysis, H-infinity synthesis, D-K iteration (17); knows no hand.
- :mod:`dexlib.model`        hands, composite dynamics (1)-(4), LFT (5)-(15), references, d_LTI (20).
- :mod:`dexlib.synthesis`    weights (18), the generalized plant of Fig. 2, the paper's designs.
- :mod:`dexlib.control`      the controllers of the comparison, one registry; QP (19).
- :mod:`dexlib.sim`          scenarios and closed-loop runs in MuJoCo at 2 ms; run metrics.
- :mod:`dexlib.experiments`  the paper's comparison, baselines' search, tuning sweeps, the
  design ensemble, the robustness atlas.
- :mod:`dexlib.figures`      every figure, drawn from saved data.
- :mod:`dexlib.ui`           the weight-tuning panel.
- :mod:`dexlib.report`       verdicts, claims and REPRODUCTION.md.
- :mod:`dexlib.tools`        benchmarks, output checks, notebook cleaning.
"""
import os

# Headless by default (offscreen rendering for Figs. 4, 5): set before mujoco is imported.
os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"
