"""dexlib: reproducibility library for *Robust Dexterous Manipulation under Object Dynamics
Uncertainties* (Fan, Sun, Zheng, Gao, Tomizuka, 2017).

Modules, in the order data flows through them:

- :mod:`dexlib.hand`      MuJoCo models, named handles, keyframes, fingertip contacts.
- :mod:`dexlib.dynamics`  composite hand-object dynamics, Eqs. (1)-(4).
- :mod:`dexlib.lft`       nominal/uncertain split, feedback linearization, LFT, d_LTI (5)-(15), (20).
- :mod:`dexlib.weights`   weighting functions, Eq. (18).
- :mod:`dexlib.plant`     the generalized plant P_general of Fig. 2.
- :mod:`dexlib.robust`    mu analysis, H-infinity synthesis, D-K iteration (17); knows no hand.
- :mod:`dexlib.design`    the paper's robust controllers (with and without FL) and their checks.
- :mod:`dexlib.control`   the four controllers of the comparison, one interface.
- :mod:`dexlib.forceopt`  the force optimizer, QP (19).
- :mod:`dexlib.sim`       closed-loop runs in MuJoCo at 2 ms.
- :mod:`dexlib.metrics`, :mod:`dexlib.comparison`  settling times and the paper's tables.
- :mod:`dexlib.figures`, :mod:`dexlib.diagrams`, :mod:`dexlib.reproduction`  figures, Figs. 1-3,
  and REPRODUCTION.md, drawn from the saved data.
"""
import os
from pathlib import Path

# Headless by default (offscreen rendering for Figs. 4, 5): set before mujoco is imported.
os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"

#: Repository root (where ``models/``, ``figures/`` live) when dexlib is installed editable.
ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models"
