"""The robustness atlas (beyond the paper): where in (mass, MoI, friction, noise, delay,
disturbance) each registered controller settles, how fast, with how much slip, and how it
fails; and whether the box the mu margin certifies is inside the region that works in MuJoCo.

A sweep is a list of :class:`dexlib.sim.Scenario` (``plan()`` names the atlas's sections).  Each
run is an independent task (:func:`summary_row`): the default executes them on a local process
pool with no set-up, a ``dask.distributed.Client`` runs the same function on a cluster.  Each
finished run is appended at once to a Parquet part file under ``figures/data/atlas/parts/``,
keyed by ``run_id``, so an interrupted sweep resumes where it stopped; a finished sweep compacts
its parts into ``figures/data/atlas/<section>.parquet``.  A run that raises is recorded with its
error (status ``error``), never lost.  The stored rows are summaries only (no trajectories).

    python -m dexlib.experiments.atlas [--scheduler tcp://host:8786] [--workers 2] [--section main ...]
"""
from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from dexlib import sim
from dexlib.paths import ATLAS, output
from dexlib.robust import resolve_options
from dexlib.sim.summary import DISTURBANCES, summarize_scenario

from . import comparison as cmp
from .runner import Execution, PartStore, run_scenarios

#: the main map: mass -60..+60% (13 values) x MoI -60..+100% (9 values)
MASS = tuple(round(0.4 + 0.1 * k, 10) for k in range(13))
MOI = tuple(round(0.4 + 0.2 * k, 10) for k in range(9))
#: the coarser grid of the slices and of the 3D map
COARSE_MASS = (0.4, 0.7, 1.0, 1.3, 1.6)
COARSE_MOI = (0.4, 0.8, 1.2, 1.6, 2.0)
COARSE_3D_MASS = (0.6, 1.0, 1.4)
COARSE_3D_MOI = (0.5, 1.0, 1.5)
#: the smoothed step of the main map (s)
SMOOTH_RAMP = 0.5
#: the slices beyond the nominal world: one field changed at a time from the defaults
SLICES = {
    "friction": [{"friction": 0.7}, {"friction": 0.5}],
    "noise": [{"noise": (1e-4, np.deg2rad(0.1)), "seed": 1}, {"noise": (3e-4, np.deg2rad(0.3)), "seed": 1}],
    "delay": [{"delay": 1}, {"delay": 2}],
}
#: the controllers of the slices (the best of each family as the comparison found it, and the
#: plain H-infinity ablation): a choice of ours, to bound the sweep's length
SLICE_CONTROLLERS = ("dual_stage", "dual_stage_hinf", "robust_no_fl", "dob_retuned", "mic_retuned")
MAP_3D_CONTROLLERS = ("dual_stage", "dual_stage_hinf")
#: the design box (mass 40%, MoI 50%) as (mass_lo, mass_hi, moi_lo, moi_hi) in scales
DESIGN_BOX = (0.6, 1.4, 0.5, 1.5)


def certified_box(margin: float, box=DESIGN_BOX) -> tuple:
    """The design box scaled by a robust stability margin (1.62 x: mass 1 -+ 0.65, ...).

    Parameters
    ----------
    margin : float
        The certified robust stability margin (a multiple of the design uncertainty).
    box : tuple of float
        (mass_lo, mass_hi, moi_lo, moi_hi) in scales of the nominal object
        (:data:`DESIGN_BOX` by default).

    Returns
    -------
    tuple of float
        (mass_lo, mass_hi, moi_lo, moi_hi): the half-widths of ``box`` times ``margin``, about
        the nominal object (1, 1).
    """
    dm, di = (box[1] - box[0]) / 2, (box[3] - box[2]) / 2
    return (1 - margin * dm, 1 + margin * dm, 1 - margin * di, 1 + margin * di)


def _controllers(controllers) -> tuple:
    return tuple(controllers) if controllers is not None else sim.controller_names()


def main_map(controllers=None, masses=MASS, mois=MOI) -> list:
    """Every registered controller on mass x MoI, with the paper's step and the smoothed step."""
    return [cmp.scenario(c, m, i, ramp=r) for c in _controllers(controllers) for r in (0.0, SMOOTH_RAMP)
            for m in masses for i in mois]


def slice_maps(controllers=SLICE_CONTROLLERS, masses=COARSE_MASS, mois=COARSE_MOI) -> list:
    """The coarse mass x MoI grid with one true-world field changed (:data:`SLICES`), with the
    paper's step; and the disturbance profiles of the comparison (a hold of each true object
    under :data:`dexlib.experiments.comparison.DISTURBANCES`)."""
    out = []
    for changes in SLICES.values():
        for ch in changes:
            out += [cmp.scenario(c, m, i, **ch) for c in controllers for m in masses for i in mois]
    start = tuple(sim.Scenario().start)
    for t0, dur in DISTURBANCES.values():
        out += [cmp.scenario(c, m, i, goal=start, duration=cmp.DISTURBANCE_DURATION, wrench=(t0, dur) + cmp.WRENCH)
                for c in controllers for m in masses for i in mois]
    return out


def map_3d(controllers=MAP_3D_CONTROLLERS, masses=COARSE_3D_MASS, mois=COARSE_3D_MOI) -> list:
    """The 3D task (Fig. 12's step) on a coarse mass x MoI grid."""
    base = cmp.SCENARIO_3D
    return [dataclasses.replace(base, controller=c, mass_scale=m, moi_scale=i) for c in controllers
            for m in masses for i in mois]


def plan() -> dict:
    """The atlas's sections: name -> scenarios.

    Returns
    -------
    dict of str to list of dexlib.sim.Scenario
        ``"main"`` (every controller on mass x MoI, two steps), ``"slices"`` (friction, noise,
        delay and disturbances on the coarse grid) and ``"hand3d"`` (Fig. 12's task).
    """
    return {"main": main_map(), "slices": slice_maps(), "hand3d": map_3d()}


# -- one run and the store ---------------------------------------------------------------------

def summary_row(sc: sim.Scenario) -> dict:
    """Run one scenario and return its row (:func:`dexlib.sim.summary.summarize_scenario`: the
    schema the run tables share).  Never raises: a scenario that cannot run, or a run that
    fails in code, gives status ``error`` and its message in ``error``.

    Parameters
    ----------
    sc : dexlib.sim.Scenario
        The run.

    Returns
    -------
    dict
        Its row, with ``run_id`` and ``status``.
    """
    return summarize_scenario(sc)


def load(store: str | Path = ATLAS) -> pd.DataFrame:
    """Every stored row (compacted sections and parts of an interrupted sweep), one per run_id.

    Parameters
    ----------
    store : str or Path
        The store's folder (``figures/data/atlas`` by default).

    Returns
    -------
    pandas.DataFrame
        The rows (a row run again, ``retry_errors``, replaces its compacted one); only a
        ``run_id`` column when the store is empty.
    """
    return PartStore(Path(store)).load()


@dataclasses.dataclass(frozen=True)
class SweepOptions:
    """Where and how :func:`sweep` runs; each field is also a keyword of :func:`sweep`.

    Attributes
    ----------
    client : dask.distributed.Client or str, optional
        Run on that cluster; for a scheduler address, a client is made for it and closed on return.
    workers : int
        Local processes when there is no client (1: in this process).
    progress : bool
        Show a tqdm bar with the count of errors.
    retry_errors : bool
        Run again the stored runs whose status is ``error``.
    limit : int, optional
        Run at most this many new runs and return without compacting (for a partial sweep;
        the next call resumes).
    """

    client: Any = None
    workers: int = 2
    progress: bool = True
    retry_errors: bool = False
    limit: int | None = None


def sweep(scenarios, section: str = "sweep", store: str | Path | None = None,
          *, options: SweepOptions | None = None, **overrides) -> pd.DataFrame:
    """Run the scenarios not yet in ``store`` and return every one's row, in their order
    (:func:`dexlib.experiments.runner.run_scenarios` with a :class:`~dexlib.experiments.runner.PartStore`).

    Parameters
    ----------
    scenarios : iterable of dexlib.sim.Scenario
        The sweep (duplicates are run once).
    section : str
        The name of the compacted file, ``<store>/<section>.parquet``.
    store : str or Path, optional
        The store's folder (default ``paths.output("data", "atlas")``).
    options : SweepOptions, optional
        Where and how it runs (two local processes, a bar, by default).
    **overrides
        Any field of :class:`SweepOptions`, by keyword (``client=...``, ``workers=1``, ...).

    Returns
    -------
    pandas.DataFrame
        One stored row per scenario.
    """
    o = resolve_options(SweepOptions, options, overrides, "sweep")
    store = output("data", "atlas") if store is None else Path(store)
    scenarios = list({sc.run_id: sc for sc in scenarios}.values())
    client, own = o.client, None
    if isinstance(client, str):
        from distributed import Client  # optional: the atlas extra (Dask)
        client = own = Client(client)
    try:
        how = Execution(workers=o.workers, client=client, progress=o.progress, desc=f"atlas {section}")
        return run_scenarios(scenarios, summary_row, PartStore(store, section, o.retry_errors), how, o.limit)
    finally:
        if own is not None:        # a client made here is closed here
            own.close()


# -- tables ----------------------------------------------------------------------------------

def pivot(rows: pd.DataFrame, index: str, columns: str, values: str) -> pd.DataFrame:
    """A table of ``values`` with the axes read from the data (sorted unique values)."""
    return rows.pivot_table(index=index, columns=columns, values=values, aggfunc="first").sort_index().sort_index(axis=1)


def share_table(rows: pd.DataFrame, boxes: dict | None = None, margin: float | None = None) -> pd.DataFrame:
    """Per controller (rows, in the registry's order), the share of the runs inside each box
    that settle.  ``boxes``: name -> (mass_lo, mass_hi, moi_lo, moi_hi) in scales; by default
    the design box and, given ``margin``, the certified box (:func:`certified_box`).

    Parameters
    ----------
    rows : pandas.DataFrame
        The atlas's rows (:func:`load`, :func:`sweep`).
    boxes : dict of str to tuple of float, optional
        The boxes, edges included.
    margin : float, optional
        The certified robust stability margin, for the default boxes.

    Returns
    -------
    pandas.DataFrame
        One row per controller; per box, ``"<box>: settled"`` (the share, 0 to 1) and
        ``"<box>: runs"``.
    """
    if boxes is None:
        boxes = {"design box": DESIGN_BOX}
        if margin is not None:
            boxes[f"certified box ({margin:.2f}x)"] = certified_box(margin)
    ok = cmp.settled(rows)
    out = {}
    eps = 1e-9
    for name, (m0, m1, i0, i1) in boxes.items():
        inside = ((rows["mass_scale"] >= m0 - eps) & (rows["mass_scale"] <= m1 + eps)
                  & (rows["moi_scale"] >= i0 - eps) & (rows["moi_scale"] <= i1 + eps))
        g = pd.DataFrame({"controller": rows["controller"], "ok": ok})[inside]
        out[f"{name}: settled"] = g.groupby("controller")["ok"].mean()
        out[f"{name}: runs"] = g.groupby("controller").size()
    tab = pd.DataFrame(out)
    order = [c for c in sim.controller_names() if c in tab.index] + [c for c in tab.index if c not in sim.controller_names()]
    return tab.loc[order]


def status_counts(rows: pd.DataFrame, by: str = "controller") -> pd.DataFrame:
    """How each controller's runs ended (``not settled``: finished, never inside the band).

    Parameters
    ----------
    rows : pandas.DataFrame
        The atlas's rows.
    by : str
        The column to count by.

    Returns
    -------
    pandas.DataFrame
        Counts of runs, one row per value of ``by``, one column per way a run ended (its
        status, with ``ok`` runs that never settle as ``not settled``).
    """
    st = rows["status"].where(~((rows["status"] == "ok") & ~cmp.settled(rows)), "not settled")
    return pd.crosstab(rows[by], st)


def slice_table(rows: pd.DataFrame) -> pd.DataFrame:
    """Per controller and slice (the field changed), the share of the coarse grid that settles
    (holds: that stays within the band, for the disturbance slices).

    Parameters
    ----------
    rows : pandas.DataFrame
        The rows of the ``slices`` section (with ``disturbance``, ``friction``,
        ``noise_pos_m``, ``noise_rot_rad``, ``delay`` and, for a hold, ``recovery_s``).

    Returns
    -------
    pandas.DataFrame
        One row per controller (the registry's order), one column per slice (``"friction
        0.7"``, ``"delay 1 steps"``, ...): the share, 0 to 1.
    """
    def name(r):
        if r["disturbance"]:
            return f"disturbance: {r['disturbance']}"
        if r["friction"] != 1.0:
            return f"friction {r['friction']:g}"
        if r["noise_pos_m"] > 0:
            return f"noise {1e3 * r['noise_pos_m']:g} mm / {np.rad2deg(r['noise_rot_rad']):g} deg"
        if r["delay"] > 0:
            return f"delay {r['delay']} steps"
        return "nominal world"
    g = rows.assign(slice=rows.apply(name, axis=1))
    hold_ok = (g["status"] == "ok") & np.isfinite(g.get("recovery_s", pd.Series(np.inf, index=g.index)).astype(float))
    g["works"] = np.where(g["disturbance"] != "", hold_ok, cmp.settled(g))
    t = g.pivot_table(index="controller", columns="slice", values="works", aggfunc="mean")
    order = [c for c in sim.controller_names() if c in t.index]
    return t.loc[order]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="python -m dexlib.experiments.atlas", description=__doc__.split("\n\n")[0])
    ap.add_argument("--scheduler", default=None, help="a Dask scheduler address (default: a local process pool)")
    ap.add_argument("--workers", type=int, default=2, help="local processes without a scheduler")
    ap.add_argument("--section", action="append", choices=list(plan()), help="only these sections")
    ap.add_argument("--store", default=None, help="the Parquet store (default: paths.output('data', 'atlas'); "
                    "make passes figures/data/atlas)")
    a = ap.parse_args(argv)
    sections = plan()
    for name in a.section or list(sections):
        rows = sweep(sections[name], name, store=a.store, client=a.scheduler, workers=a.workers)
        n_err = int((rows["status"] == "error").sum())
        print(f"{name}: {len(rows)} runs, {int(cmp.settled(rows).sum())} settled, {n_err} errors")


if __name__ == "__main__":
    main()
