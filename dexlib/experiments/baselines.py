"""The baselines retuned for this hand (Sec. VI-B; issue: fair baselines): the paper's DOB and
MIC structures with their gains chosen by one stated search, the same budget for both.

The search, written down once here and reported in notebook 04:

- **object**: the nominal one only (mass and MoI as the controller's model); never a test case;
- **task**: the paper's step (Sec. VI-D), QP (19) as printed, 6 s;
- **objective**: the largest settling time over x, y and theta (``inf`` for a run that fails or
  a channel that does not settle), ties broken by the sum over the channels;
- **space**: each printed gain times a factor 10^s, s uniform in [-1, 1] (one decade either
  way), with one factor for the two translation channels and one for theta, per gain (DOB: k1,
  k2, Q; MIC: K^d, B^d, I^d): 6 factors;
- **budget**: :data:`N_GLOBAL` points of a Latin hypercube (seed 0) plus the printed gains,
  then :data:`N_LOCAL` points around the best (factors 10^s, s in [-0.25, 0.25], seed 1).
"""
from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.stats import qmc

from dexlib import sim
from dexlib.control.dob import K1, K2, Q_DOB
from dexlib.control.mic import B_D, I_D, K_D

from .comparison import run_many
from .runner import Execution

N_GLOBAL = 40
N_LOCAL = 20

#: printed gains, flat in the order of Scenario.gains
PRINTED = {"dob_retuned": np.concatenate([K1, K2, Q_DOB]),
           "mic_retuned": np.concatenate([K_D, B_D, I_D])}
#: for each of the 6 factors (per gain: translation, rotation), the entries of the flat gain
#: vector it multiplies
_GROUPS = {"dob_retuned": [[0, 1], [2], [3, 4], [5], [6, 7, 9, 10], [8, 11]],
           "mic_retuned": [[0, 1], [2], [3, 4], [5], [6, 7], [8]]}
FACTOR_NAMES = {"dob_retuned": ["k1_xy", "k1_theta", "k2_xy", "k2_theta", "Q_xy", "Q_theta"],
                "mic_retuned": ["Kd_xy", "Kd_theta", "Bd_xy", "Bd_theta", "Id_xy", "Id_theta"]}


def gains_of(controller: str, log_factors) -> tuple:
    """The flat gains for 6 log10-factors on the printed ones."""
    g = PRINTED[controller].copy()
    for f, idx in zip(log_factors, _GROUPS[controller]):
        g[idx] *= 10.0 ** f
    return tuple(float(v) for v in g)


def objective(row) -> tuple:
    """(largest settling time over the channels, their sum): smaller is better, ``inf`` for a
    failed run."""
    ts = [row[f"settling_{p}_s"] for p in sim.POSE_2D]
    if row["status"] != "ok":
        return (np.inf, np.inf)
    return (max(ts), sum(ts))


def candidates(controller: str, n: int, seed: int, center=None, width: float = 1.0) -> np.ndarray:
    """``n`` log10-factor vectors of a Latin hypercube on [center - width, center + width]^6."""
    c = np.zeros(6) if center is None else np.asarray(center, float)
    u = qmc.LatinHypercube(d=6, seed=seed).random(n)
    return c + width * (2 * u - 1)


def search(controller: str, n_global: int = N_GLOBAL, n_local: int = N_LOCAL, workers: int = 1,
           progress: bool = True) -> pd.DataFrame:
    """The stated search (module docstring) for ``"dob_retuned"`` or ``"mic_retuned"``.

    Every candidate runs the paper's step on the nominal object (:func:`run_many`, no run
    saved).

    Parameters
    ----------
    controller : str
        ``"dob_retuned"`` or ``"mic_retuned"``.
    n_global : int
        Points of the Latin hypercube over one decade either way (seed 0), after the printed
        gains (:data:`N_GLOBAL` by default).
    n_local : int
        Points around the best so far, a quarter decade either way (seed 1); 0 for none
        (:data:`N_LOCAL` by default).
    workers : int
        Local processes for the runs (1: in this process).
    progress : bool
        Show a tqdm bar per stage.

    Returns
    -------
    pandas.DataFrame
        One row per candidate: stage ("printed", "global", "local"), the 6 log10-factors, the
        gains, the run's status and per-channel settling times, the objective, and ``best``
        (True on the chosen row).

    Raises
    ------
    ValueError
        For another controller, or a budget too small (``n_global`` below 1, ``n_local`` below 0).
    """

    if controller not in PRINTED:
        raise ValueError(f"search tunes {tuple(PRINTED)}, got {controller!r}")
    if n_global < 1 or n_local < 0:
        raise ValueError(f"the budget must be n_global >= 1 and n_local >= 0, got {n_global}, {n_local}")

    def evaluate(stage, F):
        scs = [sim.Scenario(controller, 1.0, 1.0, gains=gains_of(controller, f)) for f in F]
        out = run_many(scs, save_runs=False, how=Execution(workers=workers, progress=progress))
        out.insert(0, "stage", stage)
        for j, name in enumerate(FACTOR_NAMES[controller]):
            out[f"log10_{name}"] = F[:, j]
        out["gains"] = [" ".join(repr(g) for g in sc.gains) for sc in scs]     # exact: the run_id hashes them
        return out

    first = evaluate("printed", np.zeros((1, 6)))
    glob = evaluate("global", candidates(controller, n_global, seed=0))
    tab = pd.concat([first, glob], ignore_index=True)
    obj = [objective(r) for _, r in tab.iterrows()]
    best = int(min(range(len(obj)), key=lambda k: obj[k]))
    if n_local:
        c = tab.loc[best, [f"log10_{n}" for n in FACTOR_NAMES[controller]]].to_numpy(float)
        loc = evaluate("local", candidates(controller, n_local, seed=1, center=c, width=0.25))
        tab = pd.concat([tab, loc], ignore_index=True)
    obj = [objective(r) for _, r in tab.iterrows()]
    tab["objective_s"] = [o[0] for o in obj]
    best = int(min(range(len(obj)), key=lambda k: obj[k]))
    tab["best"] = False
    tab.loc[best, "best"] = True
    return tab

