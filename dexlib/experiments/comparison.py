"""The comparison of Sec. VI on the planar hand: the paper's cases, the robustness grid, and
the table of each claim beside our number.  Runs come from :mod:`dexlib.sim`, metrics from
:mod:`dexlib.sim.metrics`; this module only composes them."""
from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

from dexlib import sim
from dexlib.control import registry
from dexlib.io.artifacts import must_compute, recompute_requested
from dexlib.model import hand as hand_mod
from dexlib.model.lft import Plant
from dexlib.model.reference import HAND3D_GOAL, HAND3D_START
from dexlib.paths import DATA, MODELS, output
from dexlib.robust import resolve_options
from dexlib.sim.scenario import row_key
from dexlib.sim.summary import DISTURBANCES, disturbance_kind, settling_band
from dexlib.synthesis import plant as pl

from .runner import CsvStore, Execution, SimTask, run_scenarios

#: the controllers whose rows come twice: as printed, and with QP (19) weighing Psi per channel
#: (the baselines too, so that a comparison with that change gives it to every method)
PSI_ROWS = ("dual_stage", "robust_no_fl", "dob", "dob_retuned", "mic", "mic_retuned")
PSI_CHANGE = "per-channel Psi weighting in QP (19)"


def _rows() -> dict:
    out = {}
    for k in registry.names(paper_only=True):
        spec = registry.get(k)
        out[k] = (spec.label, spec.change)
        if k in PSI_ROWS:
            out[k + "+psi"] = (f"{spec.label}, per-channel Psi", f"{spec.change}; {PSI_CHANGE}" if spec.change
                               else PSI_CHANGE)
    return out


class _Live(Mapping):
    """A mapping recomputed from the registry on every access, so that a controller
    registered after import (``registry.temporary``) is in it."""

    def __init__(self, build):
        self._build = build

    def __getitem__(self, key):
        return self._build()[key]

    def __iter__(self):
        return iter(self._build())

    def __len__(self):
        return len(self._build())

    def __repr__(self):
        return repr(self._build())


#: The controller rows of the comparison of Sec. VI: key -> (label, the change from the
#: paper's configuration as printed, "" for none), in the registry's order
#: (:mod:`dexlib.control.registry`).  The key is the scenario's controller, with "+psi" where
#: QP (19) weighs Psi per channel instead of uniformly (:func:`dexlib.sim.scenario.row_key`).
ROWS = _Live(_rows)
#: The family each row belongs to (the claims compare against the best row of each).
FAMILY = _Live(lambda: {k: registry.get(k.removesuffix("+psi")).family for k in _rows()})


def row_order(present) -> list:
    """The rows of ``present`` in table order: :data:`ROWS`' order, then any other controller
    (one outside the paper's comparison) in the order first seen.

    Parameters
    ----------
    present : iterable of str
        Row keys (``"dual_stage"``, ``"dob+psi"``, ...); duplicates count once.

    Returns
    -------
    list of str
        The distinct keys of ``present``, in table order.
    """
    present = list(dict.fromkeys(present))
    return [c for c in ROWS if c in present] + [c for c in present if c not in ROWS]
def scenario(key: str, mass_scale: float = 0.8, moi_scale: float = 1.5, **kw) -> sim.Scenario:
    """The scenario of a :data:`ROWS` row on a true object (the paper's -20% mass, +50% MoI by
    default); keyword arguments go to :class:`dexlib.sim.Scenario`.

    Parameters
    ----------
    key : str
        A row of :data:`ROWS` (a controller, with ``"+psi"`` for QP (19) weighing Psi per
        channel) or any other registered controller.
    mass_scale, moi_scale : float
        The true object's mass and moment of inertia, as multiples of the nominal ones.
    **kw
        Other fields of :class:`dexlib.sim.Scenario`; without ``gains``, a controller with
        searched gain groups gets its gains from the registry
        (:func:`dexlib.control.registry.gains_for`).

    Returns
    -------
    dexlib.sim.Scenario
        The scenario, with ``qp_weight`` ``"per_channel"`` for a ``"+psi"`` row, else
        ``"paper"``.

    Raises
    ------
    ValueError
        For a key that is neither a row nor a registered controller.
    """
    if key not in ROWS and key not in registry.names():
        raise ValueError(f"unknown row {key!r}; the rows are {tuple(ROWS)}, the other controllers "
                         f"{tuple(k for k in registry.names() if k not in ROWS)}")
    controller = key.removesuffix("+psi")
    qp = "per_channel" if key.endswith("+psi") else "paper"
    if "gains" not in kw and registry.get(controller).gain_groups:
        kw["gains"] = registry.gains_for(controller)
    return sim.Scenario(controller, mass_scale, moi_scale, qp_weight=qp, **kw)


#: (case, row, true mass scale, the paper's settling time in s, figure): the paper's cases
PAPER_CASES = [
    ("dual-stage, -20% mass, +50% MoI", "dual_stage", 0.8, 0.91, "Figs. 5, 6"),
    ("robust without FL, -20% mass, +50% MoI", "robust_no_fl", 0.8, 1.6836, "Fig. 7"),
    ("DOB, -20% mass, +50% MoI", "dob", 0.8, 3.3321, "Fig. 9"),
    ("MIC, -20% mass, +50% MoI", "mic", 0.8, 3.6097, "Fig. 10"),
    ("dual-stage, -40% mass, +50% MoI", "dual_stage", 0.6, 1.6804, "Fig. 11"),
]

#: Fig. 12: the 3D task, -20% mass, +50% MoI (the paper: max settling 1.1064 s).
SCENARIO_3D = sim.Scenario("dual_stage", 0.8, 1.5, model="hand3d.xml",
                           start=tuple(HAND3D_START), goal=tuple(HAND3D_GOAL), duration=3.0)

#: the rows run on the robustness grid (the DOB's other readings, acceleration units and the
#: standard law, which fail at the nominal object, are reported in the paper's cases only)
GRID_ROWS = ("dual_stage", "dual_stage+psi", "dual_stage_dksyn", "robust_no_fl", "robust_no_fl+psi",
             "dob", "dob+psi", "dob_retuned", "dob_retuned+psi", "mic", "mic+psi", "mic_retuned", "mic_retuned+psi")
GRID_MASS = (0.6, 0.8, 1.0, 1.2, 1.4)
GRID_MOI = (0.5, 1.0, 1.5)

#: External wrench during a hold of the nominal object at the start pose (disturbance
#: rejection, design goal 2 of Sec. IV): 1 N down and 20 N mm about z, from t = 0.5 s, for
#: 0.1 s (pulse) or to the end (push).
WRENCH = (0.0, -1.0, 0.02)
DISTURBANCE_DURATION = 6.0

#: The 1.62x box (beyond the design box): mass +-65%, MoI +-81% (1.62 x 40% and 50%).
BEYOND_MASS = (0.35, 1.0, 1.65)
BEYOND_MOI = (0.19, 1.0, 1.81)

#: A task where theta is the binding channel: a 15 deg turn in place (x and y stay).
THETA_TASK_DEG = 15.0
THETA_MOI = (0.5, 0.75, 1.0, 1.25, 1.5)


#: The DOB rows run again without the harness's saturation stop (:data:`dexlib.sim.loop.SATURATED_S`):
#: the paper's simulation has no such stop, so a run the watchdog ends as ``saturated`` is the
#: harness's verdict, not the paper's configuration's.
NO_STOP_ROWS = ("dob", "dob+psi", "dob_retuned", "dob_retuned+psi")


def no_stop_scenarios(rows=NO_STOP_ROWS) -> list:
    """:data:`NO_STOP_ROWS` at the nominal object and on the paper's case, run to the end of
    the record (``saturation_stop=False``).

    Parameters
    ----------
    rows : sequence of str
        The row keys (:data:`NO_STOP_ROWS` by default).

    Returns
    -------
    list of dexlib.sim.Scenario
        Per row, the nominal object (1.0, 1.0) then the paper's case (0.8, 1.5).
    """
    return [scenario(k, m, i, saturation_stop=False) for k in rows for m, i in ((1.0, 1.0), (0.8, 1.5))]


def disturbance_scenarios(rows=None) -> list:
    """Every row holding the nominal object at the start pose under each disturbance.

    The hold lasts :data:`DISTURBANCE_DURATION` (s); the wrench :data:`WRENCH` (N, N, N m)
    starts and lasts as each profile of :data:`dexlib.sim.DISTURBANCES` says.

    Parameters
    ----------
    rows : sequence of str, optional
        The row keys (every row of :data:`ROWS` by default).

    Returns
    -------
    list of dexlib.sim.Scenario
        Per row, one scenario per disturbance profile.
    """
    start = tuple(sim.Scenario().start)
    return [scenario(k, 1.0, 1.0, goal=start, duration=DISTURBANCE_DURATION, wrench=(t0, dur) + WRENCH)
            for k in (rows or [r for r in ROWS]) for t0, dur in DISTURBANCES.values()]


def theta_task_scenarios(rows=("dual_stage", "dual_stage+psi", "dob_retuned", "mic", "mic_retuned")) -> list:
    """The 15 deg turn in place on the nominal mass, along the MoI axis.

    Parameters
    ----------
    rows : sequence of str
        The row keys.

    Returns
    -------
    list of dexlib.sim.Scenario
        Per row, one scenario per MoI scale of :data:`THETA_MOI`: the goal is the start pose
        turned by :data:`THETA_TASK_DEG` (x and y stay).
    """
    start = np.array(sim.Scenario().start)
    goal = start + np.array([0.0, 0.0, np.deg2rad(THETA_TASK_DEG)])
    return [scenario(k, 1.0, i, goal=tuple(goal)) for k in rows for i in THETA_MOI]


def beyond_box_scenarios(rows=("dual_stage", "dual_stage+psi")) -> list:
    """The corners and edge midpoints of the 1.62x box, with the paper's step and with the
    0.5 s smoothed step.

    Parameters
    ----------
    rows : sequence of str
        The row keys.

    Returns
    -------
    list of dexlib.sim.Scenario
        Per row and step (``ramp`` 0 s, then 0.5 s), the 8 points of :data:`BEYOND_MASS` x
        :data:`BEYOND_MOI` other than the nominal object.
    """
    pts = [(m, i) for m in BEYOND_MASS for i in BEYOND_MOI if (m, i) != (1.0, 1.0)]
    return [scenario(k, m, i, ramp=ramp) for k in rows for ramp in (0.0, 0.5) for m, i in pts]


#: The paper's cases and the nominal object for D-K on the weights as printed (the paper's
#: configuration of the dual-stage controller; its K is K_2d_printed.npz): (mass, MoI) scales.
PRINTED_CASES = ((0.8, 1.5), (0.6, 1.5), (1.0, 1.0))


def printed_weights_scenarios() -> list:
    """The dual-stage loop with K_2d_printed.npz on :data:`PRINTED_CASES`, the paper's step.

    Returns
    -------
    list of dexlib.sim.Scenario
        One scenario of the ``dual_stage_printed`` controller per case.
    """
    return [scenario("dual_stage_printed", m, i) for m, i in PRINTED_CASES]


#: What causes the slip: MuJoCo's soft friction made stiffer and softer than the
#: models' (impratio 20, solref time constant 4 ms; 0 below keeps the model's value), on the
#: paper's planar case and on Fig. 12's 3D task.  Soft-contact creep shrinks as impratio grows
#: and grows with the time constant; a slide of the tip at the friction cone would not depend
#: on impratio.
SLIP_IMPRATIO = (1.0, 5.0, 0.0, 100.0)
SLIP_TIMECONST = (0.02,)
#: the hold: the slip after this time is accumulated with the object (nearly) at rest
SLIP_HOLD_FROM_S = 2.0


def slip_scenarios() -> list:
    """The dual-stage row on the paper's case (planar) and on Fig. 12's task (3D), at each
    impratio of :data:`SLIP_IMPRATIO` and each softer contact of :data:`SLIP_TIMECONST`.

    Returns
    -------
    list of dexlib.sim.Scenario
        The planar scenarios, then the 3D ones; in each, one per impratio, then one per solref
        time constant (s).
    """
    out = []
    for base in (scenario("dual_stage"), SCENARIO_3D):
        out += [replace(base, impratio=ir) for ir in SLIP_IMPRATIO]
        out += [replace(base, contact_timeconst=tc) for tc in SLIP_TIMECONST]
    return out


def slip_summary(r: sim.Run) -> dict:
    """One row of ``slip.csv``: the soft-contact parameters in effect, the end status, the
    largest friction use, and the largest accumulated slip per fingertip over the run, before
    :data:`SLIP_HOLD_FROM_S` (the motion) and after it (the hold), m.

    Parameters
    ----------
    r : dexlib.sim.Run
        A run of :func:`slip_scenarios` (any run with ``slip_*`` and ``cone_*`` columns).

    Returns
    -------
    dict
        ``run_id``, ``hand``, ``status``, ``impratio``, ``contact_timeconst_s`` (s),
        ``cone_max``, ``slip_max_m``, ``slip_motion_m``, ``slip_hold_m`` (m) and ``hold_s``
        (s); a parameter the scenario leaves at 0 is the model's own value.
    """
    sc, df = r.scenario, r.df
    S = df[[c for c in df.columns if c.startswith("slip_")]].to_numpy()
    k = int(np.searchsorted(df["t"].to_numpy(), SLIP_HOLD_FROM_S))
    k = min(k, len(df) - 1)
    m = hand_mod.load(MODELS / sc.model).model       # the model's own values, where the scenario keeps them
    model = "planar" if sc.model == sim.DEFAULTS["model"] else Path(sc.model).stem
    return dict(run_id=sc.run_id, hand=model, status=r.status, impratio=sc.impratio or float(m.opt.impratio),
                contact_timeconst_s=sc.contact_timeconst or float(m.pair_solref[0, 0]),
                cone_max=float(df[[c for c in df.columns if c.startswith("cone_")]].max().max()),
                slip_max_m=float(S[-1].max()), slip_motion_m=float(S[k].max()),
                slip_hold_m=float((S[-1] - S[k]).max()), hold_s=float(df["t"].iloc[-1] - df["t"].iloc[k]))


@dataclass(frozen=True)
class RunManyOptions:
    """What :func:`run_many` saves and reuses, and where it runs; each field is also a keyword
    of :func:`run_many`.

    Attributes
    ----------
    save_runs : bool or set of str
        Save each run's CSV (True), none (False), or those whose run id is in the set.
    progress : bool
        Show a tqdm bar (unless ``how`` says otherwise).
    cache : str or Path, optional
        A CSV table of summaries (:class:`dexlib.experiments.runner.CsvStore`): with ``rerun``
        False the scenarios it holds are read from it, else every scenario is simulated; it is
        rewritten when a row was computed.
    rerun : bool
        Simulate every scenario even when ``cache`` holds it.
    how : dexlib.experiments.runner.Execution, optional
        Where the runs execute (default: in this process).
    summary : callable, optional
        ``summary(run)`` -> dict, :func:`dexlib.sim.summarize` by default.
    """

    save_runs: bool | set = True
    progress: bool = True
    cache: str | Path | None = None
    rerun: bool = True
    how: Execution | None = None
    summary: Callable | None = None


def run_many(scenarios, *, options: RunManyOptions | None = None, **overrides) -> pd.DataFrame:
    """Run each scenario and return one ``summary(run)`` row per run, in their order.

    Parameters
    ----------
    scenarios : iterable of dexlib.sim.Scenario
        The runs (every run is independent and seeded by its scenario).
    options : RunManyOptions, optional
        What is saved and reused (by default: every run saved, nothing cached, in this process).
    **overrides
        Any field of :class:`RunManyOptions`, by keyword (``save_runs=False``, ``cache=...``,
        ...).

    Returns
    -------
    pandas.DataFrame
        One row per scenario.
    """
    o = resolve_options(RunManyOptions, options, overrides, "run_many")
    how = o.how or Execution(progress=o.progress)
    store = CsvStore(o.cache, reuse=not o.rerun) if o.cache is not None else None
    save = o.save_runs if isinstance(o.save_runs, bool) else frozenset(o.save_runs)
    return run_scenarios(scenarios, SimTask(save, o.summary), store, how)


def run_set(name: str, scenarios, save_runs=False, summary=None) -> pd.DataFrame:
    """The summaries of a named run set: simulated (two processes) when a recompute is requested
    (``make figures``) or the set has no stored table, else read from ``figures/data/<name>.csv``.

    Parameters
    ----------
    name : str
        The set's table, ``<name>.csv``: read from ``figures/data``, written to
        ``paths.output("data")`` (the same folder under ``make``).
    scenarios : iterable of dexlib.sim.Scenario
        The runs.
    save_runs : bool or set of str
        As :class:`RunManyOptions`'s.
    summary : callable, optional
        As :class:`RunManyOptions`'s (:func:`dexlib.sim.summarize` by default).

    Returns
    -------
    pandas.DataFrame
        One summary row per scenario, in their order.
    """
    rerun = must_compute(name)
    cache = output("data") / f"{name}.csv" if rerun else DATA / f"{name}.csv"
    return run_many(scenarios, save_runs=save_runs, cache=cache, rerun=rerun,
                    how=Execution(workers=2 if recompute_requested() else 1), summary=summary)


def grid_scenarios(rows=GRID_ROWS, masses=GRID_MASS, mois=GRID_MOI, **kw):
    """The robustness grid: every row on every mass x MoI change.

    Parameters
    ----------
    rows : sequence of str
        The row keys (:data:`GRID_ROWS` by default).
    masses, mois : sequence of float
        The true object's mass and MoI scales (:data:`GRID_MASS`, :data:`GRID_MOI`).
    **kw
        Other fields of :class:`dexlib.sim.Scenario` (``ramp=0.5``, say), the same for every
        run.

    Returns
    -------
    list of dexlib.sim.Scenario
        Row by row, masses outer and MoIs inner.
    """
    return [scenario(k, m, i, **kw) for k in rows for m in masses for i in mois]


def _case(m, i) -> str:
    return f"m {100 * (m - 1):+.0f}%, I {100 * (i - 1):+.0f}%"


def settled(g: pd.DataFrame, column: str = "settling_time_s") -> pd.Series:
    """Whether each run finished and settled within its record.

    Parameters
    ----------
    g : pandas.DataFrame
        Summary rows (:func:`dexlib.sim.summarize`), with ``status`` and ``column``.
    column : str
        The settling time read (s): the maximum over the channels by default.

    Returns
    -------
    pandas.Series of bool
        True where ``status`` is ``ok`` and ``column`` is finite.
    """
    return (g["status"] == "ok") & np.isfinite(g[column].astype(float))


def robustness_table(grid: pd.DataFrame, column: str = "settling_time_s") -> pd.DataFrame:
    """Settling time (s; ``column``: the maximum over the channels, or one channel's) per row
    of :data:`ROWS` and mass / MoI change; a failed run shows its status, one that does not
    settle within the record '> T'.

    Parameters
    ----------
    grid : pandas.DataFrame
        The summaries of :func:`grid_scenarios`' runs (with ``row``, ``mass_scale``,
        ``moi_scale``, ``status``, ``duration_s`` and ``column``).
    column : str
        The settling time shown (s).

    Returns
    -------
    pandas.DataFrame
        One row per grid row, in :func:`row_order`; one column per case (``"m -20%, I +50%"``),
        mass outer; cells are strings.
    """
    def cell(r):
        if r["status"] != "ok":
            return r["status"]
        ts = r[column]
        return f"{ts:.2f}" if np.isfinite(ts) else f"> {r['duration_s']:g}"
    g = grid.copy()
    g["case"] = [_case(m, i) for m, i in zip(g["mass_scale"], g["moi_scale"])]
    g["cell"] = g.apply(cell, axis=1)
    t = g.pivot(index="row", columns="case", values="cell")
    order = row_order(t.index)
    cols = [_case(m, i) for m in sorted(set(g["mass_scale"])) for i in sorted(set(g["moi_scale"]))]
    return t.loc[order, [c for c in cols if c in t.columns]]


def robustness_counts(grid: pd.DataFrame) -> pd.DataFrame:
    """Per row: how many grid cases it finished, and how many it settled within the record.

    Parameters
    ----------
    grid : pandas.DataFrame
        The summaries of :func:`grid_scenarios`' runs.

    Returns
    -------
    pandas.DataFrame
        Indexed by row, in :func:`row_order`: ``ok`` (runs finished), ``settled`` (of those,
        settled, :func:`settled`) and ``cases`` (runs).
    """
    g = grid.assign(ok=grid["status"] == "ok", settled=settled(grid))
    out = g.groupby("row")[["ok", "settled"]].sum().astype(int)
    out["cases"] = g.groupby("row").size()
    return out.loc[row_order(out.index)]


def case_scenarios(rows=None) -> list:
    """Every row of :data:`ROWS` on the nominal object and on the paper's cases (-20% and
    -40% mass, +50% MoI).

    Parameters
    ----------
    rows : sequence of str, optional
        The row keys (every row of :data:`ROWS` by default).

    Returns
    -------
    list of dexlib.sim.Scenario
        Per row, the three cases in that order.
    """
    return [scenario(k, m, i) for k in (rows or list(ROWS)) for m, i in ((1.0, 1.0), (0.8, 1.5), (0.6, 1.5))]


def paper_table(summary: pd.DataFrame) -> pd.DataFrame:
    """Each case of :data:`PAPER_CASES`: the paper's settling time, then every row of the same
    family (the paper's configuration first, then each labelled change) with its status and
    per-channel settling times.

    Parameters
    ----------
    summary : pandas.DataFrame
        Summary rows with ``run_id`` (those of :func:`case_scenarios`); a row missing from it
        is left out of the table.

    Returns
    -------
    pandas.DataFrame
        One line per case and row: ``case``, ``figure``, ``paper_s``, ``row``, ``change``,
        ``status``, the settling time of each channel of :data:`dexlib.sim.POSE_2D` and
        ``max_s`` (s, to 1 ms).
    """
    out = []
    by = summary.set_index("run_id")
    for case, key, m, paper, fig in PAPER_CASES:
        for k in ROWS:
            if FAMILY[k] != FAMILY[key]:
                continue
            try:
                r = by.loc[scenario(k, m, 1.5).run_id]
            except (KeyError, FileNotFoundError):
                continue
            out.append(dict(case=case, figure=fig, paper_s=paper, row=ROWS[k][0], change=ROWS[k][1] or "(as printed)",
                            status=r["status"], **{p: round(float(r[f"settling_{p}_s"]), 3) for p in sim.POSE_2D},
                            max_s=round(float(r["settling_time_s"]), 3)))
    return pd.DataFrame(out)


#: The rows whose disturbance runs (pulse and push) are saved and drawn (the disturbance figure).
DISTURBANCE_SHOWN = ("dual_stage", "dual_stage+psi", "dob_retuned", "mic", "mic_retuned")


def disturbances_shown(scenarios) -> dict:
    """The disturbance scenarios of :data:`DISTURBANCE_SHOWN` (the figure's), by kind of
    :data:`DISTURBANCES`: {"pulse": [...], "push": [...]}.

    Parameters
    ----------
    scenarios : iterable of dexlib.sim.Scenario
        The disturbance scenarios (:func:`disturbance_scenarios`); read more than once, so a
        list rather than an iterator.

    Returns
    -------
    dict of str to list of dexlib.sim.Scenario
        Kind -> the scenarios of that kind whose row is in :data:`DISTURBANCE_SHOWN`.
    """
    return {kind: [sc for sc in scenarios if disturbance_kind(sc) == kind and row_key(sc) in DISTURBANCE_SHOWN]
            for kind in DISTURBANCES}


def d_lti_effect(plant: Plant, K, d_lti: pd.DataFrame) -> pd.DataFrame:
    """The linear loop's response to d_LTI of Eq. (20) along the reference (notebook 01's
    ``fig08_d_lti.csv``): per pose channel, its peak error beside the 5% settling band.

    Parameters
    ----------
    plant : dexlib.model.lft.Plant
        The planar plant (:func:`dexlib.model.lft.load_plant`).
    K : control.StateSpace
        The controller.
    d_lti : pandas.DataFrame
        ``t`` and the ``d_LTI[...]`` columns.

    Returns
    -------
    pandas.DataFrame
        ``channel``, ``peak_error`` (m, rad) and ``band`` (m, rad).
    """
    y = pl.disturbance_response(plant, K, d_lti["t"], d_lti[[c for c in d_lti.columns if c.startswith("d_LTI[")]])
    band = settling_band(sim.Scenario().start, sim.Scenario().goal)
    return pd.DataFrame(dict(channel=list(sim.POSE_2D), peak_error=np.abs(y).max(axis=0), band=band))


def describe_3d_run(label: str, r: sim.Run, row: dict) -> str:
    """Fig. 12's run in words: settling per moving channel, overshoot, the channels that should
    stay, contact, slip, palm clearance, torque and the gravity estimate.

    Parameters
    ----------
    label : str
        The row's label.
    r : dexlib.sim.Run
        A run of the 3D hand.
    row : dict
        Its :func:`dexlib.sim.summarize` row.

    Returns
    -------
    str
        The lines, as notebook 05 prints them.
    """
    sc, df = r.scenario, r.df
    moving = {p: round(row[f"settling_{p}_s"], 3) for p, a, b in zip(sim.POSE_3D, sc.start, sc.goal) if a != b}
    fn = df[[f"fn_{k}" for k in range(1, 5)]].to_numpy()
    lost = df.t[fn.min(axis=1) <= 0]
    slip = [round(float(1e3 * df[f"slip_{k}"].iloc[-1]), 3) for k in range(1, 5)]
    return "\n".join([
        f"{label} ({sc.run_id}): status {r.status}",
        f"  settling per moving channel [s]: {moving} maximum {row['settling_time_s']:.3f} s (paper 1.1064 s)",
        f"  overshoot [% of the step]: { {p: round(100 * row[f'overshoot_{p}']) for p in ('x', 'z', 'rz')} }",
        f"  largest excursion of the channels that should stay: y {1e3 * df.y.abs().max():.2f} mm, "
        f"rx {np.rad2deg(df.rx.abs().max()):.2f} deg, ry {np.rad2deg(df.ry.abs().max()):.2f} deg",
        f"  smallest normal force {row['fn_min_N']:.2f} N; steps with a fingertip off the object: "
        f"{row['contact_lost_steps']}" + (f" (between {lost.min():.3f} and {lost.max():.3f} s)" if len(lost) else ""),
        f"  slip per fingertip [mm]: {slip}; friction use <= {row['cone_max']:.2f} of the true cone",
        f"  closest approach to the palm: {1e3 * row['palm_gap_min_m']:.1f} mm; peak torque {row['peak_tau_Nm']:.3f} N m, "
        f"saturated steps {row['saturated_steps']}",
        f"  final desired F_z {df.F_z.iloc[-1]:.4f} N against the true composite gravity {df.N_true_z.iloc[-1]:.4f} N "
        f"(gap {row['gravity_gap_pct']:.2f}%)"])
