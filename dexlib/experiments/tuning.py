"""Interactive tuning of the weighting functions (Sec. IV-B): a quick nominal H-infinity
design for any set of weights, its step response, and the ipywidgets panel of notebook 02."""
from __future__ import annotations

from dataclasses import dataclass, replace

import control as ct
import numpy as np
import pandas as pd
from tqdm.auto import tqdm

from dexlib import sim
from dexlib.model.lft import Plant
from dexlib.robust.hinf import hinfsyn
from dexlib.sim import metrics
from dexlib.sim.metrics import settling_time
from dexlib.synthesis import plant as pl
from dexlib.synthesis.design import dk_fixed, nominal_floor, scale_performance
from dexlib.synthesis.weights import PAPER_WEIGHTS, WeightSpec

from .runner import run_design


@dataclass
class NominalDesign:
    gamma: float                 #: achieved nominal H-infinity norm of F_l(P, K)
    K: ct.StateSpace
    t: np.ndarray
    y: np.ndarray                #: pose response to the step, (len(t), n_x)
    u: np.ndarray                #: control signal (acceleration command), (len(t), n_x)
    settling: float              #: largest 5% settling time over the channels, s


def nominal_design(G: Plant, specs: dict | None = None, step=None, T: float = 3.0,
                   dt: float = 0.002) -> NominalDesign:
    """H-infinity design on P_general with Delta = 0 for the weights ``specs`` (paper's by
    default) and the nominal loop's response to a reference step ``step`` (m, m, rad).

    Parameters
    ----------
    G : dexlib.model.lft.Plant
        The LFT plant of Eq. (15).
    specs : dict of str to dexlib.synthesis.weights.WeightSpec, optional
        Weights that replace the paper's (``{"W_u": ...}``); the others stay as printed.
    step : array_like, optional
        The reference step per pose coordinate (m, rad); 1 in every channel by default.
    T, dt : float
        The response's duration and sample time (s).

    Returns
    -------
    dexlib.experiments.tuning.NominalDesign
        gamma, K, and the step response: t (s), y, u, and the largest 5% settling time (s).
    """
    specs = {**PAPER_WEIGHTS, **(specs or {})}
    P = pl.generalized_plant(G, specs)
    res = hinfsyn(pl.nominal(P), pl.sizes(P).ny, pl.sizes(P).nu)
    nx = G.nx
    step = np.ones(nx) if step is None else np.asarray(step, float)
    t, y, u = pl.tracking_step(G, res.K, step, T, dt)
    return NominalDesign(res.gamma, res.K, t, y, u,
                         settling_time(t, y, y_final=step, y_start=np.zeros(nx)))


def sweep(G: Plant, weight: str, field: str, values, step=None) -> list[NominalDesign]:
    """Nominal designs with one parameter of one weight varied (the paper's tuning rules).  A
    constant weight (G_l = G_h, as W_u) moves as one: its ``G_l`` sets both."""
    return [nominal_design(G, {weight: changed(weight, field, v)}, step) for v in values]


def changed(weight: str, field: str, value) -> WeightSpec:
    """The paper's ``weight`` with one parameter set to ``value``; a constant weight (G_l =
    G_h, as W_u) moves as one: its ``G_l`` sets both."""
    base = PAPER_WEIGHTS[weight]
    change = {field: value, **({"G_h": value} if field == "G_l" and base.G_l == base.G_h else {})}
    return replace(base, **change)


#: The sweeps of notebook 02: (weight, parameter) -> the values (the paper's in the middle).
SWEEPS = {
    ("W_perf", "omega_c"): [np.pi, 2 * np.pi, 4 * np.pi],
    ("W_perf", "G_l"): [100.0, 1100.0, 5000.0],
    ("W_perf", "G_h"): [0.5, 0.9, 0.99],
    ("W_u", "G_l"): [1e-5, 1e-4, 1e-3],
    ("W_dis", "G_l"): [20.0, 80.0, 300.0],
}


def sweep_table(G: Plant, sweeps: dict = SWEEPS, step=None):
    """Every sweep of ``sweeps``: ``(designs, table)``, designs as (weight, parameter) ->
    [(value, NominalDesign)], the table one row per design (gamma, largest settling time, peak
    |u_X|), each number to 3 significant digits (the rules' input, :func:`rule_verdicts`).

    Parameters
    ----------
    G : dexlib.model.lft.Plant
        The LFT plant of Eq. (15).
    sweeps : dict
        (weight, parameter) -> the values (:data:`SWEEPS` by default).
    step : array_like, optional
        The reference step (m, rad), as :func:`nominal_design`'s.

    Returns
    -------
    designs : dict
        (weight, parameter) -> list of (value, dexlib.experiments.tuning.NominalDesign).
    table : pandas.DataFrame
        ``weight``, ``parameter``, ``value``, ``gamma``, ``settling [s]`` and
        ``max |u_X| [m/s^2]``, one row per design.
    """
    designs, rows = {}, []
    for (wname, field), vals in sweeps.items():
        designs[wname, field] = list(zip(vals, sweep(G, wname, field, vals, step)))
        rows += [(wname, field, v, d.gamma, d.settling, np.abs(d.u[:, 0]).max()) for v, d in designs[wname, field]]
    table = pd.DataFrame(rows, columns=["weight", "parameter", "value", "gamma", "settling [s]", "max |u_X| [m/s^2]"])
    for c in table.columns[2:]:
        table[c] = [float(f"{v:.3g}") for v in table[c]]
    return designs, table


#: The tuning rules of Sec. IV-B that the sweep of notebook 02 can test: (weight, parameter,
#: the column of the sweep's table, the direction the paper states as the parameter grows:
#: -1 smaller, +1 larger, the paper's words).
RULES = [
    ("W_perf", "omega_c", "settling [s]", -1, "larger w_c: shorter time to settle"),
    ("W_perf", "G_l", "settling [s]", +1, "very small G_l: shorter time to converge"),
    ("W_perf", "G_h", "settling [s]", -1, "increasing G_h speeds up the convergence"),
    ("W_u", "G_l", "max |u_X| [m/s^2]", -1, "larger G: smaller force"),
    ("W_u", "G_l", "settling [s]", +1, "larger G: slower convergence"),
    ("W_dis", "G_l", "settling [s]", -1, "increasing G_l makes the response faster"),
    ("W_dis", "G_l", "max |u_X| [m/s^2]", +1, "increasing G_l uses larger control effort"),
]


#: The rules checked in MuJoCo: the two whose nominal verdicts differ, each on
#: the values of the nominal sweep (the paper's in the middle).
MUJOCO_SWEEPS = {("W_u", "G_l"): [1e-5, 1e-4, 1e-3], ("W_dis", "G_l"): [20.0, 80.0, 300.0]}


def robust_sweep(G: Plant, sweeps: dict = MUJOCO_SWEEPS, progress: bool = True) -> dict:
    """The robust design of each sweep value: D-K with K_2d's settings (outputs normalized by
    the nominal floor, :func:`dexlib.synthesis.design.dk_fixed`) on the paper's weights with one
    parameter changed, full order.  The nominal designs of :func:`sweep` cannot be run in
    MuJoCo: with the paper's step they overshoot into the palm or drop the object.  Returns
    (weight, parameter) -> [(value, DKResult)].

    Parameters
    ----------
    G : dexlib.model.lft.Plant
        The LFT plant of Eq. (15) (its ``blk`` is the uncertainty structure).
    sweeps : dict
        (weight, parameter) -> the values (:data:`MUJOCO_SWEEPS` by default).
    progress : bool
        Show a tqdm bar over the designs.

    Returns
    -------
    dict
        (weight, parameter) -> list of (value, :class:`dexlib.robust.DKResult`), in the order
        of ``sweeps``.
    """
    out = {}
    bar = tqdm(total=sum(len(v) for v in sweeps.values()), desc="D-K designs", disable=not progress)
    for (wname, field), vals in sweeps.items():
        out[wname, field] = []
        for v in vals:
            P = pl.generalized_plant(G, {**PAPER_WEIGHTS, wname: changed(wname, field, v)})
            P = scale_performance(P, 1.0 / nominal_floor(P))
            out[wname, field].append((v, dk_fixed(P, G.blk)))
            bar.update(1)
    bar.close()
    return out


def mujoco_table(designs: dict, task: dict | None = None, plant: Plant | None = None):
    """Each design (``designs``: (weight, parameter) -> [(value, a result with ``.K``)]) as
    the K of the dual-stage loop in MuJoCo (:func:`dexlib.sim.run`, registered only for its
    run) on ``task`` (:class:`dexlib.sim.Scenario` fields; default the paper's case of Fig. 6:
    -20% mass, +50% MoI, the paper's step, QP (19) as printed): one row per design with the
    end status, each moving channel's settling time and their maximum (``settling [s]``, the
    column the settling rules read; infinite when the run fails or never settles); given the
    LFT ``plant``, also each channel's overshoot of the task's step in the nominal linear loop
    (:func:`dexlib.synthesis.plant.tracking_step`), %.

    Parameters
    ----------
    designs : dict
        (weight, parameter) -> list of (value, design), a design anything with a ``K``
        (``control.StateSpace``): :func:`robust_sweep`'s.
    task : dict, optional
        :class:`dexlib.sim.Scenario` fields of the run (other than the controller).
    plant : dexlib.model.lft.Plant, optional
        The LFT plant, for the linear overshoot columns.

    Returns
    -------
    pandas.DataFrame
        ``weight``, ``parameter``, ``value``, ``order`` (K's states), ``status``,
        ``settling <p> [s]`` per pose channel, ``settling [s]`` and, given ``plant``,
        ``linear overshoot <p> [%]`` per pose channel.
    """
    rows = []
    for (wname, field), pairs in designs.items():
        for v, des in pairs:
            r = run_design(des.K, "tuning_probe", f"{wname} {field} = {v:.3g}", **(task or {}))
            sc = r.scenario
            names = sim.pose_names(sc)
            m = sim.step_metrics(r)
            row = dict(weight=wname, parameter=field, value=v, order=des.K.nstates, status=r.status,
                       **{f"settling {p} [s]": m[f"settling_{p}_s"] for p in names},
                       **{"settling [s]": m["settling_time_s"]})
            if plant is not None:
                step = np.asarray(sc.goal) - np.asarray(sc.start)
                _, y, _ = pl.tracking_step(plant, des.K, step)
                row.update({f"linear overshoot {p} [%]": round(100 * metrics.overshoot(y[:, i], step[i], 0.0), 1)
                            for i, p in enumerate(names)})
            rows.append(row)
    return pd.DataFrame(rows)


def rule_verdicts(table, resolution: float = 0.002, effort_rel: float = 0.01):
    """Each rule of :data:`RULES` against the sweep (a DataFrame with columns weight,
    parameter, value and the measured columns): ``held`` when every step up in the parameter
    that moves the column by more than the resolution (2 ms for settling times, 1% for the
    control effort) moves it in the stated direction, ``contradicted`` when one moves it the
    other way, ``no effect`` when no step moves it that much, ``not testable`` when a value is
    not finite (a MuJoCo run that failed or never settled).  Rules whose column the table
    does not have are left out.

    Parameters
    ----------
    table : pandas.DataFrame
        The sweep: :func:`sweep_table`'s table or :func:`mujoco_table`.
    resolution : float
        The smallest change of a settling time that counts (s).
    effort_rel : float
        The smallest relative change of the control effort that counts.

    Returns
    -------
    pandas.DataFrame
        One row per rule tested: ``weight``, ``parameter``, ``paper`` (the rule in the
        paper's words), ``measured`` (the column), ``values`` (along the parameter) and
        ``verdict``.
    """
    rows = []
    for weight, param, col, sign, words in RULES:
        t = table[(table["weight"] == weight) & (table["parameter"] == param)].sort_values("value")
        if col not in table or t.empty:        # a table that does not measure this rule
            continue
        v = t[col].to_numpy(float)
        if not np.isfinite(v).all():            # a run that failed or never settled
            rows.append(dict(weight=weight, parameter=param, paper=words, measured=col,
                             values=" -> ".join(f"{x:.3g}" for x in v), verdict="not testable"))
            continue
        d = np.diff(v)
        tol = resolution if col.startswith("settling") else effort_rel * np.abs(v[:-1])
        moved = np.abs(d) > tol
        if not moved.any():
            verdict = "no effect"
        elif np.any(moved & (np.sign(d) != sign)):
            verdict = "contradicted"
        else:
            verdict = "held"
        rows.append(dict(weight=weight, parameter=param, paper=words, measured=col,
                         values=" -> ".join(f"{x:.3g}" for x in v), verdict=verdict))
    return pd.DataFrame(rows)
