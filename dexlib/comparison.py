"""The comparison of Sec. VI on the planar hand: the paper's cases, the robustness grid, and
the table of each claim beside our number.  Runs come from :mod:`dexlib.sim`, metrics from
:mod:`dexlib.metrics`; this module only composes them."""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from . import metrics, sim
from .reference import HAND3D_GOAL, HAND3D_START
from .robust.atomic import atomic_write

#: (case, scenario, the paper's settling time in s, figure)
PAPER_CASES = [
    ("dual-stage, -20% mass, +50% MoI", sim.Scenario("dual_stage", 0.8, 1.5), 0.91, "Figs. 5, 6"),
    ("robust without FL, -20% mass, +50% MoI", sim.Scenario("robust_no_fl", 0.8, 1.5), 1.6836, "Fig. 7"),
    ("DOB (as printed), -20% mass, +50% MoI", sim.Scenario("dob", 0.8, 1.5), 3.3321, "Fig. 9"),
    ("DOB (standard observer), -20% mass, +50% MoI", sim.Scenario("dob_stable", 0.8, 1.5), 3.3321, "Fig. 9"),
    ("MIC, -20% mass, +50% MoI", sim.Scenario("mic", 0.8, 1.5), 3.6097, "Fig. 10"),
    ("dual-stage, -40% mass, +50% MoI", sim.Scenario("dual_stage", 0.6, 1.5), 1.6804, "Fig. 11"),
]

#: Fig. 12: the 3D task, -20% mass, +50% MoI (the paper: max settling 1.1064 s).
SCENARIO_3D = sim.Scenario("dual_stage", 0.8, 1.5, model="hand3d.xml",
                           start=tuple(HAND3D_START), goal=tuple(HAND3D_GOAL), duration=3.0)

GRID_CONTROLLERS = ("dual_stage", "robust_no_fl", "dob", "dob_stable", "mic")
GRID_MASS = (0.6, 0.8, 1.0, 1.2, 1.4)
GRID_MOI = (0.5, 1.0, 1.5)


def summarize(r: sim.Run) -> dict:
    """One row of ``settling_times.csv``: the scenario, the status and the run's metrics."""
    sc = r.scenario
    pose = sim.POSE_2D if "theta" in r.df.columns else sim.POSE_3D
    row = dict(run_id=sc.run_id, controller=sc.controller, mass_scale=sc.mass_scale,
               moi_scale=sc.moi_scale, qp_weight=sc.qp_weight, noise_pos_m=sc.noise[0],
               noise_rot_rad=sc.noise[1], ramp_s=sc.ramp, duration_s=sc.duration,
               status=r.status, t_end_s=float(r.df["t"].iloc[-1]) if len(r.df) else 0.0)
    row.update(metrics.run_metrics(r.df, pose, sc.start, sc.goal, ok=r.status == "ok"))
    return row


def run_many(scenarios, save_runs: bool = True, progress: bool = True,
             cache: str | Path | None = None, rerun: bool = True) -> pd.DataFrame:
    """Run each scenario (tqdm progress), save each run's CSV when ``save_runs``, and return
    one :func:`summarize` row per run.

    With a ``cache`` (a CSV of earlier summaries) and ``rerun`` False, scenarios whose run_id
    is in the cache are taken from it instead of being simulated; with ``rerun`` True every
    scenario is simulated and the cache is rewritten.
    """
    from tqdm.auto import tqdm
    cached = None
    if cache is not None and not rerun and Path(cache).exists():
        cached = pd.read_csv(cache).set_index("run_id", drop=False)
    rows = []
    for sc in tqdm(list(scenarios), disable=not progress, desc="runs"):
        if cached is not None and sc.run_id in cached.index:
            rows.append(cached.loc[sc.run_id].to_dict())
            continue
        r = sim.run(sc)
        if save_runs:
            sim.save_run(r)
        rows.append(summarize(r))
    out = pd.DataFrame(rows)
    if cache is not None and (rerun or cached is None or len(cached) != len(out)):
        atomic_write(cache, lambda p: out.to_csv(p, index=False))
    return out


def grid_scenarios(controllers=GRID_CONTROLLERS, masses=GRID_MASS, mois=GRID_MOI, **kw):
    """The robustness grid: every controller on every mass x MoI change."""
    return [sim.Scenario(c, m, i, **kw) for c in controllers for m in masses for i in mois]


def robustness_table(grid: pd.DataFrame) -> pd.DataFrame:
    """Settling time (s) per controller (rows) and mass / MoI change (columns); a failed run
    shows its status, one that does not settle within the record '> T s'."""
    def cell(r):
        if r["status"] != "ok":
            return r["status"]
        ts = r["settling_time_s"]
        return f"{ts:.2f}" if np.isfinite(ts) else f"> {r['duration_s']:g}"
    g = grid.copy()
    g["case"] = [f"m {100 * (m - 1):+.0f}%, I {100 * (i - 1):+.0f}%"
                 for m, i in zip(g["mass_scale"], g["moi_scale"])]
    g["cell"] = g.apply(cell, axis=1)
    t = g.pivot(index="controller", columns="case", values="cell")
    order = [c for c in GRID_CONTROLLERS if c in t.index]
    cols = [f"m {100 * (m - 1):+.0f}%, I {100 * (i - 1):+.0f}%" for m in GRID_MASS for i in GRID_MOI]
    return t.loc[order, [c for c in cols if c in t.columns]]


def robustness_counts(grid: pd.DataFrame, limit_s: float = 5.0) -> pd.DataFrame:
    """Per controller: how many grid cases it finished, and how many it settled within
    ``limit_s`` seconds."""
    g = grid.assign(ok=grid["status"] == "ok",
                    settled=(grid["status"] == "ok") & (grid["settling_time_s"] <= limit_s))
    out = g.groupby("controller")[["ok", "settled"]].sum().astype(int)
    out["cases"] = g.groupby("controller").size()
    return out.loc[[c for c in GRID_CONTROLLERS if c in out.index]]


def paper_table(summary: pd.DataFrame) -> pd.DataFrame:
    """The paper's settling times beside ours, one row per case of :data:`PAPER_CASES`."""
    rows = []
    by_id = summary.set_index("run_id")
    for case, sc, paper, fig in PAPER_CASES:
        r = by_id.loc[sc.run_id]
        ts = r["settling_time_s"]
        rows.append(dict(case=case, figure=fig, paper_s=paper,
                         ours_s=round(float(ts), 3) if np.isfinite(ts) else np.inf,
                         status=r["status"], slip_max_mm=round(1e3 * float(r["slip_max_m"]), 3)))
    return pd.DataFrame(rows)


def paper_scenarios(**kw):
    """The scenarios of :data:`PAPER_CASES` (keyword arguments override fields)."""
    return [replace(sc, **kw) for _, sc, _, _ in PAPER_CASES]
