"""Performance metrics used across the paper's figures (one home each)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Footnote 1 of the paper: "5% threshold is used for all settling time calculations".
SETTLING_THRESHOLD = 0.05


def settling_time(t, y, y_final=None, y_start=None, threshold: float = SETTLING_THRESHOLD) -> float:
    """Time after which |y - y_final| stays within ``threshold`` of the step size.

    python-control's ``step_info(..., SettlingTimeThreshold=0.05)`` measures the band as a
    fraction of the final value, which is the step size only for a step from 0; the hand's
    steps start from a pose, so the band here is taken from ``y_start`` to ``y_final``.  For a
    step from 0 the two agree (tests/sim/test_metrics.py).

    Parameters
    ----------
    t : array (N,)
    y : array (N,) or (N, k)
        Response(s); with k columns the largest settling time of all channels is returned
        ("the maximum settling time of all channels", Sec. VI-D).
    y_final, y_start : optional
        Final and initial values (default: the last and first samples).

    Returns
    -------
    float
        Settling time in the units of ``t`` (``t[0]`` if always settled, ``inf`` if the
        response never settles within the record).
    """
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    if y.ndim == 2:
        yf = y[-1] if y_final is None else np.broadcast_to(y_final, y.shape[1])
        ys = y[0] if y_start is None else np.broadcast_to(y_start, y.shape[1])
        return max(settling_time(t, y[:, i], yf[i], ys[i], threshold) for i in range(y.shape[1]))
    yf = y[-1] if y_final is None else float(y_final)
    ys = y[0] if y_start is None else float(y_start)
    band = threshold * abs(yf - ys)
    if band == 0:
        return float(t[0])
    j = _after_last_outside(y - yf, band)
    return float(t[j]) if j < len(t) else np.inf


def _after_last_outside(dev, band: float) -> int:
    """Index of the first sample after the last one with |dev| > band (0 when none is
    outside, len(dev) when the last one is)."""
    outside = np.nonzero(np.abs(dev) > band)[0]
    return int(outside[-1]) + 1 if outside.size else 0


def overshoot(y, y_final: float, y_start: float) -> float:
    """Largest excursion beyond ``y_final`` in the direction of the step, as a fraction of the
    step size (0 when the response never passes the final value or the step is zero)."""
    step = y_final - y_start
    if step == 0:
        return 0.0
    return float(max(0.0, np.max((np.asarray(y, float) - y_final) * np.sign(step)) / abs(step)))


def steady_state_error(t, y, y_final: float, window: float = 0.2) -> float:
    """Mean of y - y_final over the last ``window`` seconds of the record."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    return float(np.mean(y[t >= t[-1] - window] - y_final))


def run_metrics(df, pose_names, start, goal, ok: bool = True) -> dict:
    """Metrics of one closed-loop run (a DataFrame as :func:`dexlib.sim.run` gives it).

    Settling times (5% band of each channel's step, around the goal: a steady-state error
    above 5% never settles), per channel and their maximum over the channels that move
    (``settling_time_s``: the paper's "maximum settling time of all channels"); overshoot and
    steady-state error per channel; the peak joint torque; slip; the friction used, the
    smallest normal force and how many steps had a fingertip without normal force; how many
    steps had a torque at its limit; and the final gap between the desired force and the true
    composite gravity along gravity (Fig. 6b), in %, beside the gap between the nominal and the
    true composite gravity (``gravity_mismatch_pct``).  A run
    that did not finish (``ok`` False) has infinite settling times.
    """
    t = df["t"].to_numpy()
    out = {}
    moving = []
    for i, p in enumerate(pose_names):
        y = df[p].to_numpy()
        ts = settling_time(t, y, goal[i], start[i]) if ok and len(t) else np.inf
        out[f"settling_{p}_s"] = ts
        out[f"overshoot_{p}"] = overshoot(y, goal[i], start[i]) if len(t) else np.nan
        out[f"sse_{p}"] = steady_state_error(t, y, goal[i]) if len(t) else np.nan
        if goal[i] != start[i]:
            moving.append(ts)
    out["settling_time_s"] = max(moving) if moving else 0.0
    taus = df[[c for c in df.columns if c.startswith("tau_")]].to_numpy()
    out["peak_tau_Nm"] = float(np.abs(taus).max()) if taus.size else np.nan
    slips = df[[c for c in df.columns if c.startswith("slip_")]]
    out["slip_max_m"] = float(slips.iloc[-1].max()) if len(df) else np.nan
    out["cone_max"] = float(df[[c for c in df.columns if c.startswith("cone_")]].max().max())
    fn = df[[c for c in df.columns if c.startswith("fn_")]].to_numpy()
    out["fn_min_N"] = float(fn.min()) if fn.size else np.nan
    out["contact_lost_steps"] = int((fn.min(axis=1) <= 0).sum()) if fn.size else 0
    out["saturated_steps"] = int(df["saturated"].sum())
    if "palm_gap" in df:
        out["palm_gap_min_m"] = float(df["palm_gap"].min()) if len(df) else np.nan
    out["qp_not_optimal"] = int((df["qp_status"] != "optimal").sum())
    g = "y" if "theta" in pose_names else "z"
    if len(df):
        Fg, Ng = df[f"F_{g}"].iloc[-1], df[f"N_true_{g}"].iloc[-1]
        out["gravity_gap_pct"] = float(100 * abs(Fg - Ng) / abs(Ng))
        if f"N_bar_{g}" in df:
            out["gravity_mismatch_pct"] = float(100 * abs(df[f"N_bar_{g}"].iloc[-1] - Ng) / abs(Ng))
    return out


def max_drift(df, names, ref) -> float:
    """Largest distance (m) of the object's position from ``ref`` over a run (``names``: its
    translation columns)."""
    X = df[list(names)].to_numpy() - np.asarray(ref, float)[: len(names)]
    return float(np.linalg.norm(X, axis=1).max())


def recovery_time(t, y, y_goal: float, t_from: float, band: float) -> float:
    """Time (s) after ``t_from`` from which |y - y_goal| stays within ``band``: 0 if it never
    leaves the band after ``t_from``, ``inf`` if it is outside at the end of the record."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    j = _after_last_outside(np.where(t >= t_from, y - y_goal, 0.0), band)
    if j == 0:
        return 0.0
    return float(t[j] - t_from) if j < len(t) else np.inf


#: the end of a record read for an oscillation that is still going (s)
LATE_S = 2.0


def late_swing(t, e) -> tuple:
    """Over the last :data:`LATE_S` of the record: the peak of ``|e|`` and the mean period of
    ``e``'s swings (twice the mean spacing of its sign changes; ``nan`` for fewer than two)."""
    t, e = np.asarray(t, float), np.asarray(e, float)
    sel = t >= t[-1] - LATE_S if t.size else np.zeros(0, bool)
    if not sel.any():
        return np.nan, np.nan
    ts, es = t[sel], e[sel]
    flips = ts[1:][np.signbit(es[1:]) != np.signbit(es[:-1])]
    period = float(2 * np.diff(flips).mean()) if flips.size >= 3 else np.nan
    return float(np.abs(es).max()), period


@dataclass(frozen=True)
class Disturbance:
    """When an external wrench acts on a hold: it starts at ``t_on`` (s), and the recovery from
    it is timed from ``t_from`` (s; the end of a pulse, the start of a push)."""

    t_on: float
    t_from: float


def disturbance_metrics(df, pose_names, goal, when: Disturbance, bands, ok: bool = True) -> dict:
    """The response to an external wrench that starts at ``when.t_on`` while the object is held
    at ``goal``: per channel the peak deviation from the goal after ``t_on`` (``peak_dev_<p>``, m
    or rad) and the recovery time (``recovery_<p>_s``: from ``when.t_from`` until the channel
    stays within its band of ``bands``, :func:`recovery_time`); their
    maximum over the channels (``recovery_s``; ``inf`` for a run that did not finish); and what
    is left in the last :data:`LATE_S` of the record (``late_dev_<p>``: the peak deviation
    there, ``late_period_<p>_s``: the mean period of its swings about the goal, ``nan`` for
    fewer than two)."""
    t = df["t"].to_numpy()
    out = {}
    rec = []
    for i, p in enumerate(pose_names):
        y = df[p].to_numpy()
        sel = t >= when.t_on
        out[f"peak_dev_{p}"] = float(np.abs(y[sel] - goal[i]).max()) if sel.any() else np.nan
        out[f"late_dev_{p}"], out[f"late_period_{p}_s"] = late_swing(t, y - goal[i])
        r = recovery_time(t, y, goal[i], when.t_from, bands[i]) if ok else np.inf
        out[f"recovery_{p}_s"] = r
        rec.append(r)
    out["recovery_s"] = max(rec)
    return out
