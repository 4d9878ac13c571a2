"""Closed-loop simulation in MuJoCo at 2 ms (Sec. VI): scenario -> run -> DataFrame.

The only module that touches MuJoCo's state during a run.  It owns the true object (its mass
and moment of inertia changed in the MuJoCo model, never in the controller, which keeps the
nominal 0.5 kg object), the sensors, the logging and the failure statuses.  Every 2 ms::

    meas  = Measurement(t, pose (+ noise), q, contacts[, velocity: only to the controllers
                        that declare needs_velocity, the full-state baselines])
    terms = nominal.terms(q, pose, contacts)            # J_h, G, M_bar, N_bar (nominal object)
    F     = controller.step(t, meas, terms)             # dexlib.control.*
    f     = ForceOptimizer.solve(F, G, J_h, f_prev)     # QP (19)
    tau   = J_h^T f  -> MuJoCo ctrl -> mj_step

A scenario that cannot run on its hand is refused before simulating (:func:`check_scenario`,
``ValueError``); once started, a run never raises: it ends early with a ``status`` that says why
(``dropped``, ``hit_palm``, ``saturated``, ``nan``, ``qp_failed``, ``singular``) and keeps its
data up to that point.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
import pandas as pd

from dexlib.control import Measurement, StepReference, registry
from dexlib.control.forceopt import ForceOptimizer, QPSettings, per_channel_weight
from dexlib.io.atomic import atomic_write
from dexlib.model import hand as hand_mod
from dexlib.model.dynamics import NominalModel, anchor_contacts
from dexlib.model.trajectory import track_anchors
from dexlib.paths import MODELS, output

from .scenario import POSE_2D, POSE_3D, WRENCH_2D, WRENCH_3D, Scenario, apply_world
from .sensing import Sensing, _palm_contact, contact_readings, object_contact_forces, object_wrench
from .world import check_timeconst

#: A run ends as ``dropped`` when a fingertip has been off the object this long (s) ...
LOST_CONTACT_S = 0.02
#: ... or the object is this far (m) from the reference.
DROP_DISTANCE = 0.03
#: A run ends as ``saturated`` when a torque has been at its limit at every step this long (s).
SATURATED_S = 1.0
#: A run ends as ``qp_failed`` after this many consecutive non-optimal QP solves.
QP_FAILURES = 10


@dataclass
class Run:
    """A finished run: its data, how it ended, and the scenario.

    Attributes
    ----------
    scenario : Scenario
        What was run.
    df : pandas.DataFrame
        One row per 2 ms step (the columns of :func:`run`).
    status : str
        How it ended: "ok", or the watchdog's reason (the statuses of :mod:`dexlib.sim.loop`).
    """

    scenario: Scenario
    df: pd.DataFrame
    status: str


def make_controller(sc: Scenario, nominal: NominalModel, terms0, dt: float):
    """The controller a scenario names (:mod:`dexlib.control.registry`), built from the nominal
    model and its saved design.

    Parameters
    ----------
    sc : Scenario
        The run (its controller, start, goal, ramp and gains).
    nominal : dexlib.model.dynamics.NominalModel
        The controller's model of the hand and the nominal object.
    terms0 : dexlib.model.dynamics.GraspTerms
        The nominal terms at the start.
    dt : float
        The control step, s.

    Returns
    -------
    dexlib.control.Controller
        Reset to the start, ready for its first step.
    """
    ref = StepReference(np.asarray(sc.start, float), np.asarray(sc.goal, float), sc.ramp)
    n = len(sc.start)
    gains = np.asarray(sc.gains, float).reshape(-1, n)
    b = registry.Build(ref, dt, "2d" if nominal.hand.planar else "3d", terms0, gains)
    return registry.build(sc.controller, b)


def check_scenario(sc: Scenario, h: hand_mod.Hand) -> None:
    """Refuse, before simulating, a scenario that cannot run on the hand ``h``.

    Parameters
    ----------
    sc : Scenario
        The run.
    h : dexlib.model.hand.Hand
        The hand it would run on (not changed).

    Raises
    ------
    ValueError
        When start or goal do not have the hand's pose dimension, the duration is shorter
        than one control step, the paper's step would be farther than ``DROP_DISTANCE`` (the
        run would end ``dropped`` at its first step), or the fingers cannot reach the goal
        with the grasp held (inverse kinematics of the anchored contacts).
    """
    names = POSE_2D if h.planar else POSE_3D
    for what in ("start", "goal"):
        if len(getattr(sc, what)) != h.n_x:
            raise ValueError(f"Scenario.{what} has {len(getattr(sc, what))} values, but {sc.model} "
                             f"has the {h.n_x} pose coordinates {names}")
    check_timeconst(h, sc.contact_timeconst)
    dt = h.model.opt.timestep
    if sc.duration < dt:
        raise ValueError(f"Scenario.duration must be at least one control step ({dt:g} s), got {sc.duration:g}")
    nt = 2 if h.planar else 3
    step = np.asarray(sc.goal) - np.asarray(sc.start)
    if sc.ramp == 0 and np.linalg.norm(step[:nt]) > DROP_DISTANCE:
        raise ValueError(f"the step from start to goal is {1e3 * np.linalg.norm(step[:nt]):.0f} mm: "
                         f"farther than DROP_DISTANCE ({1e3 * DROP_DISTANCE:.0f} mm), so the run would "
                         f"end 'dropped' before it starts; use a ramp or a nearer goal")
    d = mujoco.MjData(h.model)
    h.reset(data=d)
    anchors = anchor_contacts(h, d, h.contacts(d))
    h.set_object_pose(np.asarray(sc.goal, float), d)
    try:
        track_anchors(h, d, anchors)
    except RuntimeError as e:
        raise ValueError(f"the goal {tuple(round(v, 4) for v in sc.goal)} is out of the hand's reach "
                         f"with the grasp held ({e})") from None


class Actuation:
    """Actuation stage: the desired wrench F -> fingertip forces (QP (19)) -> joint torques in
    MuJoCo's ``ctrl``; and the scenario's external wrench on the object.

    Parameters
    ----------
    sc : Scenario
        The run (its ``qp_weight`` and ``wrench``).
    h : dexlib.model.hand.Hand
        The true hand.
    terms0 : dexlib.model.dynamics.GraspTerms
        The nominal terms at the start (the QP's sizes and first warm start).
    """

    def __init__(self, sc: Scenario, h: hand_mod.Hand, terms0):
        m = h.model
        W = per_channel_weight(h.n_x) if sc.qp_weight == "per_channel" else None
        self.tau_lim = m.actuator_ctrlrange[:, 1].copy()
        self._at_limit = (self.tau_lim - 1e-9).tolist()
        self.opt = ForceOptimizer(h.n_x, len(h.fingers), h.n_q, QPSettings(tau_min=-self.tau_lim, tau_max=self.tau_lim, W=W))
        self.f_prev = np.linalg.solve(terms0.J_h.T, h.data.ctrl)
        self.wrench = sc.wrench
        self.W_ext = np.zeros(6)        # xfrc_applied: force (3), then torque (3), world frame
        if sc.wrench:
            w = np.asarray(sc.wrench[2:], float)
            if h.planar:
                self.W_ext[[0, 1, 5]] = w
            else:
                self.W_ext[:] = w

    def torques(self, F, terms, d: mujoco.MjData):
        """Solve QP (19); on success write the torques (else the last ones stay: the QP's status
        says why).  Returns (QP status, whether a torque is at its limit)."""
        # the watchdog has checked F and the grasp terms (finite, the hand's shapes)
        f, tau, status = self.opt.solve_checked_inputs(np.asarray(F, float), terms.G, terms.J_h, self.f_prev)
        if status == "optimal":
            self.f_prev = f
            d.ctrl[:] = tau
        return status, any(abs(v) >= lim for v, lim in zip(d.ctrl.tolist(), self._at_limit))

    def external(self, t: float, h: hand_mod.Hand, d: mujoco.MjData) -> None:
        """The external wrench over the step from t to t + dt."""
        if self.wrench:
            on = self.wrench[0] <= t < self.wrench[0] + self.wrench[1]
            d.xfrc_applied[h.object_body] = self.W_ext if on else 0.0


class Watchdog:
    """Decides how a run ends (the statuses of the module docstring): each check returns
    whether the run goes on, and ``status`` says why it stopped.

    Parameters
    ----------
    dt : float
        The control step, s.
    n_c : int
        The number of fingertips.
    nt : int
        The number of translation channels (2 planar, 3 in 3D).
    saturation_stop : bool
        Whether a torque held at its limit for :data:`SATURATED_S` ends the run.
    """

    def __init__(self, dt: float, n_c: int, nt: int, saturation_stop: bool = True):
        self.dt, self.n_c, self.nt, self.saturation_stop = dt, n_c, nt, saturation_stop
        self.lost = self.sat = self.qp_bad = 0
        self.status = "ok"
        self._terms, self._terms_finite = None, False     # the last grasp terms checked

    def stop(self, status: str) -> bool:
        """End the run with ``status``; returns False (the run does not go on)."""
        self.status = status
        return False

    def sensed(self, n_contacts: int, x_true, r, palm_hit: bool) -> bool:
        """Before control: a fingertip off too long, the object too far, the palm hit."""
        if n_contacts < self.n_c:
            self.lost += 1
            if self.lost * self.dt >= LOST_CONTACT_S:
                return self.stop("dropped")
        else:
            self.lost = 0
        e = (x_true[:self.nt] - r[:self.nt]).tolist()
        if math.sqrt(sum(v * v for v in e)) > DROP_DISTANCE:      # numpy's norm, bit for bit in 2D
            return self.stop("dropped")
        return self.stop("hit_palm") if palm_hit else True

    def commanded(self, F, terms) -> bool:
        """A wrench or grasp terms that are not finite (the terms checked once, when they are
        new: the loop keeps them while a fingertip is off the object)."""
        if terms is not self._terms:
            self._terms, self._terms_finite = terms, _all_finite(terms.G, terms.J_h)
        return True if self._terms_finite and _all_finite(F) else self.stop("nan")

    def actuated(self, qp_status: str, saturated: bool) -> bool:
        """After the step is logged: too many failed QPs in a row, or a torque held at its limit."""
        self.qp_bad = self.qp_bad + 1 if qp_status != "optimal" else 0
        self.sat = self.sat + 1 if saturated else 0
        if self.qp_bad >= QP_FAILURES:
            return self.stop("qp_failed")
        if self.saturation_stop and self.sat * self.dt >= SATURATED_S:
            return self.stop("saturated")
        return True

    def stepped(self, qpos) -> bool:
        """After MuJoCo's step: a state that is not finite."""
        return True if _all_finite(qpos) else self.stop("nan")


def _all_finite(*arrays) -> bool:
    """Whether every entry is finite: one sum per array (a NaN or an infinity makes it
    non-finite; so would finite entries near 1e308, far beyond any state of these hands),
    in Python floats (numpy's sum costs more than the few entries)."""
    return all(math.isfinite(sum(a.ravel().tolist())) for a in arrays)


class Recorder:
    """The run's log: each step's values are given with their column names, together
    (``record(k, [(names, values), ...])``); the first step fixes the columns, a later step
    that names them otherwise is refused.

    Parameters
    ----------
    n_steps : int
        The rows to hold (the run's steps).
    """

    def __init__(self, n_steps: int):
        self.n_steps = n_steps
        self.names = None
        self.log = None
        self.n = 0

    def record(self, k: int, groups) -> None:
        if self.names is None:
            self.names = [names for names, _ in groups]
            widths = [len(names) for names in self.names]
            edges = np.concatenate([[0], np.cumsum(widths)])
            self.slices = [slice(a, b) for a, b in zip(edges[:-1], edges[1:])]
            self.log = np.full((self.n_steps, edges[-1]), np.nan)
        if len(groups) != len(self.names):
            raise ValueError("Recorder.record: the columns differ from the first step's")
        row = self.log[k]
        for (names, v), expected, sl in zip(groups, self.names, self.slices):
            if names is not expected and names != expected:
                raise ValueError("Recorder.record: the columns differ from the first step's")
            row[sl] = v
        self.n = k + 1

    def frame(self) -> pd.DataFrame:
        cols = [c for names in (self.names or []) for c in names]
        return pd.DataFrame(self.log[:self.n] if self.log is not None else np.zeros((0, 0)), columns=cols)


@dataclass(frozen=True)
class _Columns:
    """The log's column names, grouped as each step records its values (made once a run)."""

    t: tuple
    pose: tuple
    ref: tuple
    wrench: tuple
    measured: tuple
    n_true: tuple
    n_bar: tuple
    tau: tuple
    q: tuple
    fn: tuple
    cone: tuple
    slip: tuple
    end: tuple


def _columns(h: hand_mod.Hand) -> _Columns:
    """The column names of a run on the hand ``h``."""
    pose, wrench = (POSE_2D, WRENCH_2D) if h.planar else (POSE_3D, WRENCH_3D)
    fingers, joints = range(1, len(h.fingers) + 1), range(1, h.n_q + 1)
    return _Columns(
        t=("t",), pose=pose, ref=tuple(f"{p}_ref" for p in pose), wrench=wrench,
        measured=tuple(w.replace("_", "m_", 1) for w in wrench),
        n_true=tuple(f"N_true_{p}" for p in pose), n_bar=tuple(f"N_bar_{p}" for p in pose),
        tau=tuple(f"tau_{k}" for k in joints), q=tuple(f"q_{k}" for k in joints),
        fn=tuple(f"fn_{k}" for k in fingers), cone=tuple(f"cone_{k}" for k in fingers),
        slip=tuple(f"slip_{k}" for k in fingers), end=("palm_gap", "saturated"))


class _Loop:
    """One run in progress: the true hand and the nominal model, the stages (controller,
    :class:`Sensing`, :class:`Actuation`, :class:`Watchdog`, :class:`Recorder`), and what a
    step hands the next (the grasp terms, the slip, the QP statuses)."""

    def __init__(self, sc: Scenario, h: hand_mod.Hand):
        self.sc = sc
        self.nom = NominalModel(hand_mod.load(MODELS / sc.model))
        apply_world(h, sc)
        self.h, self.m, self.d = h, h.model, h.reset()
        self.dt = self.m.opt.timestep
        self.n_c, self.hq = len(h.fingers), h.hand_qpos_ix
        nt = 2 if h.planar else 3          # translation channels
        self.cols = _columns(h)
        d = self.d
        contacts = h.contacts(d)
        self.terms = self.nom.terms(d.qpos[self.hq], h.object_pose(d), contacts)
        self.ctrl = make_controller(sc, self.nom, self.terms, self.dt)
        self.ctrl.reset(h.object_pose(d))
        self.sensing, self.act = Sensing(sc, h), Actuation(sc, h, self.terms)
        self.dog = Watchdog(self.dt, self.n_c, nt, sc.saturation_stop)
        self.dN = np.zeros(h.n_x)                  # true minus nominal composite gravity
        self.dN[:nt] = -(self.m.body_mass[h.object_body] - self.nom.m_o) * self.m.opt.gravity[:nt]
        self.palm = mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_GEOM, "palm")
        self.fromto = np.zeros(6)
        self.n_steps = int(round(sc.duration / self.dt)) + 1
        self.rec = Recorder(self.n_steps)
        self.qp_status = []
        self.slip = np.zeros(self.n_c)

    def step(self, k: int) -> bool:
        """Step ``k``: sense, control, actuate, log, then MuJoCo's step; whether the run goes on."""
        h, d, t = self.h, self.d, k * self.dt
        x_true = h.object_pose(d)
        table = hand_mod.contact_table(d) if d.ncon else None      # read once, shared this step
        contacts = h.contacts(d, require_all=False, table=table)
        r, _, _ = self.ctrl.reference(t)
        if not self.dog.sensed(len(contacts), x_true, r, _palm_contact(h, d, self.palm, table)):
            return False
        x_meas, xd_meas = self.sensing.object_state(x_true, h.object_velocity(d) if self.ctrl.needs_velocity else None)
        # A fingertip briefly off the object (for less than LOST_CONTACT_S) reads nothing on its
        # tactile sensor: the controller keeps the last grasp terms until it touches again.
        if len(contacts) == self.n_c:
            try:
                self.terms = self.nom.terms(d.qpos[self.hq], x_meas, contacts)
            except ValueError:
                return self.dog.stop("singular")
        F = self.ctrl.step(t, Measurement(t, x_meas, d.qpos[self.hq].copy(), contacts, xd_meas), self.terms)
        if not self.dog.commanded(F, self.terms):
            return False
        status, is_sat = self.act.torques(F, self.terms, d)
        self.qp_status.append(status)
        self._log(k, (t, x_true, r, F), contacts, table, is_sat)
        if not self.dog.actuated(status, is_sat):
            return False
        self.act.external(t, h, d)
        mujoco.mj_step(self.m, d)
        return self.dog.stepped(d.qpos)

    def _log(self, k: int, values, contacts, table, is_sat: bool) -> None:
        """Record step ``k``: ``values`` (t, true pose, reference, desired wrench) and what the
        simulator measures (for analysis only)."""
        h, d, c = self.h, self.d, self.cols
        t, x_true, r, F = values
        forces = object_contact_forces(h, d, table)
        Fw, Tw = object_wrench(h, d, forces, table)
        Fm = np.concatenate([Fw[:2], Tw[2:]]) if h.planar else np.concatenate([Fw, Tw])
        fn, cone = contact_readings(h, d, contacts, self.slip, self.dt, forces)
        gap = mujoco.mj_geomDistance(self.m, d, self.palm, h.object_geoms[0], 0.1, self.fromto)
        self.rec.record(k, [(c.t, t), (c.pose, x_true), (c.ref, r), (c.wrench, F), (c.measured, Fm),
                            (c.n_true, self.terms.N + self.dN), (c.n_bar, self.terms.N), (c.tau, d.ctrl),
                            (c.q, d.qpos[self.hq]), (c.fn, fn), (c.cone, cone), (c.slip, self.slip),
                            (c.end, (gap, is_sat))])

    def result(self) -> Run:
        """The run as it ended: the log as a DataFrame and the watchdog's status."""
        df = self.rec.frame()
        if "saturated" in df:
            df["saturated"] = df["saturated"].astype(bool)
        df["qp_status"] = self.qp_status[:self.rec.n]
        return Run(self.sc, df, self.dog.status)


def run(sc: Scenario, progress=None) -> Run:
    """Simulate one scenario; never raises on a failing run (see the module docstring).

    The loop is its stages: :class:`Sensing`, the controller, :class:`Actuation`, a
    :class:`Recorder` and a :class:`Watchdog`.

    Parameters
    ----------
    sc : Scenario
        The run, as plain data.
    progress : tqdm-like, optional
        Anything with ``update(n)`` (a ``tqdm`` bar of ``total=round(sc.duration / 0.002)``):
        advanced by one every 2 ms step simulated.  None (the default) shows nothing.

    Raises
    ------
    ValueError
        Before simulating, for a scenario that cannot run on its hand (:func:`check_scenario`).

    Returns
    -------
    Run
        ``df`` columns: t, the pose and reference (``x, y, theta``, ``x_ref``, ...; m, rad),
        the desired wrench (``F_x, F_y, M_z``), the measured wrench on the object (``Fm_x,
        Fm_y, Mm_z``), the true and the nominal composite gravity (``N_true_*``, ``N_bar_*``),
        joint torques (``tau_1..``) and angles (``q_1..``), per fingertip the normal force
        (``fn_k``, N), friction use |f_t| / f_n (``cone_k``, against the true ``friction``)
        and the accumulated slip (``slip_k``, m, :func:`contact_readings`), the gap between the
        object and the palm (``palm_gap``, m, capped at 0.1), whether a torque is at its limit
        (``saturated``) and the QP's ``qp_status``.
    """
    h = hand_mod.load(MODELS / sc.model)
    check_scenario(sc, h)
    loop = _Loop(sc, h)
    for k in range(loop.n_steps):
        if not loop.step(k):
            break
        if progress is not None:
            progress.update(1)
    return loop.result()


def save_run(r: Run, directory: str | Path | None = None) -> Path:
    """Write a run's CSV, ``<directory>/<run_id>.csv``, atomically.

    Parameters
    ----------
    r : Run
        The run.
    directory : str or Path, optional
        Where it goes; by default ``paths.output("data", "runs")`` (``figures/data/runs``
        under ``make``).

    Returns
    -------
    Path
        The CSV.
    """
    directory = output("data", "runs") if directory is None else Path(directory)
    return atomic_write(directory / f"{r.scenario.run_id}.csv",
                        lambda p: r.df.to_csv(p, index=False, float_format="%.7g"))
