"""dexlib: reproducibility library for *Robust Dexterous Manipulation under Object Dynamics
Uncertainties* (Fan, Sun, Zheng, Gao, Tomizuka, 2017).

Modules, in the order data flows through them:

- :mod:`dexlib.hand`      MuJoCo models, named handles, keyframes, fingertip contacts.
- :mod:`dexlib.dynamics`  composite hand-object dynamics, Eqs. (1)-(4).
- :mod:`dexlib.lft`       nominal/uncertain split, feedback linearization, LFT, d_LTI (5)-(15), (20).
- :mod:`dexlib.weights`   weighting functions, Eq. (18).
- :mod:`dexlib.plant`     the generalized plant P_general of Fig. 2.
- :mod:`dexlib.robust`    mu analysis, H-infinity synthesis, D-K iteration (17); knows no hand.
"""
import os
from pathlib import Path

# Headless by default (offscreen rendering for Figs. 4, 5): set before mujoco is imported.
os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"

#: Repository root (where ``models/``, ``figures/`` live) when dexlib is installed editable.
ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models"
