"""One run, one row: the summary-row schema the run tables share (the comparison's CSVs and the
atlas's Parquet store alike; ``slip.csv``, an analysis of its own, keeps its columns).

A row is the scenario's columns (:func:`scenario_columns`), how the run ended (``status``,
``error``, ``t_end_s``), then its metrics: for a step, :func:`dexlib.sim.metrics.run_metrics`;
for a hold under an external wrench, the effort and contact columns and the response to the
wrench (:func:`hold_response`).  :func:`summarize_scenario` runs a scenario and never raises,
so that a sweep records a failure as a row instead of losing it.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from . import metrics
from .loop import Run, run
from .scenario import Scenario, pose_names, row_key

#: The named wrench profiles of the disturbance experiments, (t_0, duration) in s: a 0.1 s
#: pulse, and a push that lasts to the end of a 6 s record.
DISTURBANCES = {"pulse": (0.5, 0.1), "push": (0.5, 5.5)}
#: The columns a hold keeps from :func:`dexlib.sim.metrics.run_metrics` (it has no step to settle).
HOLD_COLUMNS = ("peak_tau_Nm", "slip_max_m", "cone_max", "saturated_steps")


def disturbance_kind(sc: Scenario) -> str:
    """The :data:`DISTURBANCES` profile of the scenario's wrench.

    Parameters
    ----------
    sc : Scenario
        The run.

    Returns
    -------
    str
        ``"pulse"`` or ``"push"``; ``"wrench"`` for another profile, ``""`` for no wrench.
    """
    if not sc.wrench:
        return ""
    return next((k for k, v in DISTURBANCES.items() if v == tuple(sc.wrench[:2])), "wrench")


def settling_band(start, goal) -> np.ndarray:
    """The 5% settling band of each channel of the step from ``start`` to ``goal``.

    Parameters
    ----------
    start, goal : array_like
        The step's ends (m, rad).

    Returns
    -------
    numpy.ndarray
        ``SETTLING_THRESHOLD * |goal - start|`` per channel (m, rad).
    """
    return metrics.SETTLING_THRESHOLD * np.abs(np.asarray(goal, float) - np.asarray(start, float))


def scenario_columns(sc: Scenario) -> dict:
    """The scenario as the flat columns that open every summary row.

    Parameters
    ----------
    sc : Scenario
        The run.

    Returns
    -------
    dict
        ``run_id``, ``row`` (:func:`dexlib.sim.row_key`), ``controller``, ``model`` (the file's
        stem), the object's scales, ``qp_weight``, ``friction``, the noise (m, rad), ``seed``,
        ``delay`` (steps), ``ramp_s``, ``duration_s`` and ``disturbance`` (:func:`disturbance_kind`).
    """
    return dict(run_id=sc.run_id, row=row_key(sc), controller=sc.controller, model=Path(sc.model).stem,
                mass_scale=sc.mass_scale, moi_scale=sc.moi_scale, qp_weight=sc.qp_weight, friction=sc.friction,
                noise_pos_m=sc.noise[0], noise_rot_rad=sc.noise[1], seed=sc.seed, delay=sc.delay,
                ramp_s=sc.ramp, duration_s=sc.duration, disturbance=disturbance_kind(sc))


def hold_response(r: Run) -> dict:
    """:func:`dexlib.sim.metrics.disturbance_metrics` of a hold under an external wrench, with
    the bands of the paper's task (5% of its step per channel).

    Parameters
    ----------
    r : Run
        A finished run whose scenario has a wrench.

    Returns
    -------
    dict
        Peak deviation, recovery time and late swing per channel, and ``recovery_s``.
    """
    sc = r.scenario
    t0, dur = sc.wrench[0], sc.wrench[1]
    band = settling_band(Scenario().start, Scenario().goal)
    # a pulse is recovered from once it has ended, a push (to the end of the record) while it acts
    t_from = t0 + dur if disturbance_kind(sc) == "pulse" else t0
    return metrics.disturbance_metrics(r.df, pose_names(sc), sc.goal, metrics.Disturbance(t0, t_from), band,
                                       ok=r.status == "ok")


def step_metrics(r: Run) -> dict:
    """:func:`dexlib.sim.metrics.run_metrics` of a run, with its scenario's pose coordinates,
    start and goal.

    Parameters
    ----------
    r : Run
        A finished run.

    Returns
    -------
    dict
        The step's metrics (settling time of each pose coordinate and their maximum, s;
        overshoot, error, effort, slip, contact).
    """
    sc = r.scenario
    return metrics.run_metrics(r.df, pose_names(sc), sc.start, sc.goal, ok=r.status == "ok")


def summarize(r: Run) -> dict:
    """A run's summary row.

    Parameters
    ----------
    r : Run
        A finished run.

    Returns
    -------
    dict
        :func:`scenario_columns`, ``status``, ``error`` (empty), ``t_end_s``, then for a step
        :func:`dexlib.sim.metrics.run_metrics` (settling time of each pose coordinate and their
        maximum, s; overshoot, error, effort, slip, contact), for a hold :data:`HOLD_COLUMNS` and
        :func:`hold_response`.
    """
    sc = r.scenario
    row = scenario_columns(sc)
    row.update(status=r.status, error="", t_end_s=float(r.df["t"].iloc[-1]) if len(r.df) else 0.0)
    m = step_metrics(r)
    if sc.wrench:        # a hold: no step to settle from, the response to the wrench instead
        row.update({k: m[k] for k in HOLD_COLUMNS})
        row.update(hold_response(r))
    else:
        row.update(m)
    return row


def summarize_scenario(sc: Scenario) -> dict:
    """Run one scenario and summarize it, recording a failure instead of raising.

    Parameters
    ----------
    sc : Scenario
        The run.

    Returns
    -------
    dict
        :func:`summarize` of the run; for a scenario that cannot run, or a run that fails in
        code, :func:`scenario_columns` with status ``error``, the message in ``error`` and
        ``t_end_s`` 0.
    """
    try:
        return summarize(run(sc))
    except Exception as e:  # noqa: BLE001 - recorded, never lost
        return {**scenario_columns(sc), "status": "error", "error": f"{type(e).__name__}: {e}", "t_end_s": 0.0}
