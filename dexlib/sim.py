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

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
import pandas as pd

from . import MODELS, hand as hand_mod
from .hand import cross3
from .control import DOB, MIC, DualStage, Measurement, RobustNoFL, StepReference
from .dynamics import NominalModel
from .forceopt import ForceOptimizer, per_channel_weight
from .reference import PLANAR_GOAL, PLANAR_START
from .robust.atomic import atomic_write

CONTROLLERS_DIR = MODELS / "controllers"
RUNS_DIR = MODELS.parent / "figures" / "data" / "runs"

POSE_2D = ("x", "y", "theta")
WRENCH_2D = ("F_x", "F_y", "M_z")
POSE_3D = ("x", "y", "z", "rx", "ry", "rz")
WRENCH_3D = ("F_x", "F_y", "F_z", "M_x", "M_y", "M_z")

#: A run ends as ``dropped`` when a fingertip has been off the object this long (s) ...
LOST_CONTACT_S = 0.02
#: ... or the object is this far (m) from the reference.
DROP_DISTANCE = 0.03
#: A run ends as ``saturated`` when a torque has been at its limit at every step this long (s).
SATURATED_S = 1.0
#: A run ends as ``qp_failed`` after this many consecutive non-optimal QP solves.
QP_FAILURES = 10


@dataclass
class Scenario:
    """One closed-loop run, as plain data.

    controller : one of :data:`CONTROLLER_NAMES`: "dual_stage" (K_2d.npz / K_3d.npz),
        "dual_stage_dksyn" (K_2d_dksyn.npz: the ``dksyn``-defaults design), "robust_no_fl",
        "dob" (Sec. VI-B.1 as printed: printed law, gains and force units), "dob_accel" (the
        same in acceleration units, F = M_bar u + N_bar), "dob_stable" (the standard observer
        law, acceleration units), "dob_retuned" (as printed, gains from ``gains``), "mic"
        (Sec. VI-B.2 as printed), "mic_retuned" (gains from ``gains``)
    mass_scale, moi_scale : true object mass and MoI as multiples of the nominal ones
        (0.8 and 1.5: the paper's -20% mass, +50% MoI)
    noise : standard deviations of the pose noise, (m, rad)
    seed : seed of the noise
    duration : s
    ramp : 0 for the paper's step; T > 0 for a minimum-jerk move over T seconds
    qp_weight : "paper" (QP (19) as printed: alpha_3 on every entry of Psi) or "per_channel"
        (ours: the moment residual priced at a 25 mm lever)
    start, goal : object poses (m, rad); Sec. VI-D by default
    gains : the retuned baselines' gains, flat: DOB (k1, k2, Q) = 3 + 3 + 6 numbers, MIC (K^d,
        B^d, I^d) = 3 + 3 + 3 (planar); empty for every other controller
    wrench : an external wrench on the object's centre of mass, world frame: (t_0, duration,
        then one value per pose coordinate: F_x, F_y, M_z on the planar hand; N, N m), applied
        for t_0 <= t < t_0 + duration; empty for none
    """

    controller: str = "dual_stage"
    mass_scale: float = 0.8
    moi_scale: float = 1.5
    noise: tuple = (0.0, 0.0)
    seed: int = 0
    duration: float = 6.0
    ramp: float = 0.0
    qp_weight: str = "paper"
    start: tuple = tuple(PLANAR_START)
    goal: tuple = tuple(PLANAR_GOAL)
    model: str = "planar_hand.xml"
    tag: str = ""
    gains: tuple = ()
    wrench: tuple = ()

    def __post_init__(self):
        # canonical values (floats, tuples), so that equal scenarios are equal and get one run_id
        for name in ("mass_scale", "moi_scale", "duration", "ramp"):
            setattr(self, name, _finite(name, getattr(self, name)))
        for name in ("mass_scale", "moi_scale", "duration"):
            if not getattr(self, name) > 0:
                raise ValueError(f"Scenario.{name} must be positive, got {getattr(self, name)!r}")
        if self.ramp < 0:
            raise ValueError(f"Scenario.ramp must be 0 (the paper's step) or a positive duration in s, got {self.ramp!r}")
        self.noise = _vector("noise", self.noise, 2)
        if min(self.noise) < 0:
            raise ValueError(f"Scenario.noise must be two non-negative standard deviations (m, rad), got {self.noise!r}")
        self.start, self.goal = _vector("start", self.start), _vector("goal", self.goal)
        if len(self.start) != len(self.goal):
            raise ValueError(f"Scenario.goal must have as many values as Scenario.start ({len(self.start)}), "
                             f"got {len(self.goal)}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise ValueError(f"Scenario.seed must be a non-negative integer, got {self.seed!r}")
        self.seed = int(self.seed)
        if self.controller not in CONTROLLER_NAMES:
            raise ValueError(f"Scenario.controller must be one of {CONTROLLER_NAMES}, got {self.controller!r}")
        self.gains = _vector("gains", self.gains) if len(self.gains) else ()
        need = GAIN_COUNTS.get(self.controller)
        if need is None and self.gains:
            raise ValueError(f"Scenario.gains is only for {tuple(GAIN_COUNTS)}, not {self.controller!r}")
        if need is not None and len(self.gains) != need * len(self.start) // 3:
            raise ValueError(f"{self.controller} needs {need * len(self.start) // 3} gains (per pose coordinate: "
                             f"{'k1, k2, Q (two)' if need == 4 else 'K^d, B^d, I^d'}), got {len(self.gains)}")
        if need is not None and min(self.gains) <= 0:
            raise ValueError(f"Scenario.gains must be positive, got {self.gains!r}")
        self.wrench = _vector("wrench", self.wrench) if len(self.wrench) else ()
        if self.wrench and (len(self.wrench) != 2 + len(self.start) or self.wrench[0] < 0 or self.wrench[1] <= 0):
            raise ValueError(f"Scenario.wrench must be (t_0 >= 0, duration > 0, then {len(self.start)} wrench "
                             f"values), got {self.wrench!r}")
        if self.qp_weight not in QP_WEIGHTS:
            raise ValueError(f"Scenario.qp_weight must be one of {QP_WEIGHTS}, got {self.qp_weight!r}")
        for name in ("controller", "model", "tag"):
            if not isinstance(getattr(self, name), str):
                raise ValueError(f"Scenario.{name} must be a string, got {getattr(self, name)!r}")

    @property
    def run_id(self) -> str:
        """File name of the run: a readable prefix (controller, mass and MoI change in %, and
        what else differs from the paper's case) and a short hash of every field, so that two
        scenarios share an id exactly when they are equal."""
        s = f"{self.controller}_m{round(100 * (self.mass_scale - 1)):+d}_I{round(100 * (self.moi_scale - 1)):+d}"
        if self.model != "planar_hand.xml":
            s = f"{Path(self.model).stem}_{s}"
        if any(self.noise):
            s += f"_noise{self.seed}"
        if self.ramp > 0:
            s += f"_ramp{self.ramp:g}"
        if self.qp_weight != "paper":
            s += f"_qp-{self.qp_weight}"
        if self.gains:
            s += "_tuned"
        if self.wrench:
            s += f"_wrench{self.wrench[1]:g}s"
        if self.duration != 6.0:
            s += f"_{self.duration:g}s"
        s += f"_{self.tag}" if self.tag else ""
        return f"{s}_{self.digest()}"

    def digest(self) -> str:
        """8 hex digits of a hash of every field's canonical value (floats exactly, by hex)."""
        import hashlib
        import json

        def canon(v):
            if isinstance(v, float):
                return float(v).hex()
            if isinstance(v, tuple):
                return [canon(x) for x in v]
            return v
        text = json.dumps({k: canon(v) for k, v in sorted(self.__dict__.items())}, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:8]


QP_WEIGHTS = ("paper", "per_channel")
CONTROLLER_NAMES = ("dual_stage", "dual_stage_dksyn", "robust_no_fl", "dob", "dob_accel", "dob_stable",
                    "dob_retuned", "mic", "mic_retuned")
#: how many gains per three pose coordinates the retuned baselines take
GAIN_COUNTS = {"dob_retuned": 12, "mic_retuned": 9}


def _finite(name, v) -> float:
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ValueError(f"Scenario.{name} must be a finite number, got {v!r}") from None
    if not np.isfinite(x):
        raise ValueError(f"Scenario.{name} must be a finite number, got {v!r}")
    return x + 0.0      # -0.0 and 0.0 are the same scenario


def _vector(name, v, n=None) -> tuple:
    try:
        x = np.asarray(v, float)
    except (TypeError, ValueError):
        raise ValueError(f"Scenario.{name} must be a sequence of finite numbers, got {v!r}") from None
    if x.ndim != 1 or x.size == 0 or (n is not None and len(x) != n) or not np.all(np.isfinite(x)):
        what = f"{n} finite numbers" if n is not None else "a sequence of finite numbers"
        raise ValueError(f"Scenario.{name} must be {what}, got {v!r}")
    return tuple(float(e) + 0.0 for e in x)


@dataclass
class Run:
    """A finished run: its data, how it ended, and the scenario."""

    scenario: Scenario
    df: pd.DataFrame
    status: str


def set_true_object(h: hand_mod.Hand, mass_scale: float, moi_scale: float) -> None:
    """Change the object's mass and inertia in the MuJoCo model (the simulated truth)."""
    if not (mass_scale > 0 and moi_scale > 0):
        raise ValueError(f"mass and MoI scales must be positive, got {mass_scale}, {moi_scale}")
    m, b = h.model, h.object_body
    m.body_mass[b] *= mass_scale
    m.body_inertia[b] *= moi_scale
    mujoco.mj_setConst(m, h.data)


def make_controller(sc: Scenario, nominal: NominalModel, terms0, dt: float):
    """The controller a scenario names, built from the nominal model and the saved designs."""
    ref = StepReference(np.asarray(sc.start, float), np.asarray(sc.goal, float), sc.ramp)
    suffix = "2d" if nominal.hand.planar else "3d"
    n = len(sc.start)
    g = np.asarray(sc.gains, float)
    if sc.controller == "dual_stage":
        return DualStage(CONTROLLERS_DIR / f"K_{suffix}.npz", ref, dt)
    if sc.controller == "dual_stage_dksyn":
        return DualStage(CONTROLLERS_DIR / f"K_{suffix}_dksyn.npz", ref, dt)
    if sc.controller == "robust_no_fl":
        return RobustNoFL(CONTROLLERS_DIR / f"K_{suffix}_nofl.npz", ref, terms0.N, dt)
    if sc.controller == "dob":
        return DOB(ref, dt=dt)
    if sc.controller == "dob_accel":
        return DOB(ref, dt=dt, units="acceleration")
    if sc.controller == "dob_stable":
        return DOB(ref, law="stable", dt=dt, units="acceleration")
    if sc.controller == "dob_retuned":
        return DOB(ref, g[:n], g[n:2 * n], g[2 * n:], dt=dt)
    if sc.controller == "mic":
        return MIC(ref, dt=dt)
    if sc.controller == "mic_retuned":
        return MIC(ref, g[:n], g[n:2 * n], g[2 * n:], dt=dt)
    raise ValueError(f"unknown controller {sc.controller!r}")


def _body_velocity(m, d, body, p) -> np.ndarray:
    """World velocity of the material point of ``body`` at world point ``p``."""
    v = np.zeros(6)
    mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, body, v, 0)
    return v[3:] + cross3(v[:3], p - d.xpos[body])


def object_wrench(h: hand_mod.Hand, d: mujoco.MjData):
    """Net contact force (N) and moment about the object's centre of mass (N m) on the object,
    world frame, from MuJoCo's contact forces (for analysis only, like Fig. 6c's sensor)."""
    m = h.model
    F, T = np.zeros(3), np.zeros(3)
    c6 = np.zeros(6)
    com = d.xipos[h.object_body]
    obj = h.object_geoms
    for i in range(d.ncon):
        c = d.contact[i]
        s = 1.0 if c.geom2 in obj else (-1.0 if c.geom1 in obj else 0.0)
        if s == 0.0:
            continue
        mujoco.mj_contactForce(m, d, i, c6)
        f = s * (c.frame.reshape(3, 3).T @ c6[:3])     # the force that acts on geom2
        F += f
        T += cross3(c.pos - com, f)
    return F, T


def _palm_contact(h, d, palm_geom) -> bool:
    obj = h.object_geoms
    for i in range(d.ncon):
        c = d.contact[i]
        if (c.geom1 == palm_geom and c.geom2 in obj) or (c.geom2 == palm_geom and c.geom1 in obj):
            if c.dist < 0:
                return True
    return False


def check_scenario(sc: Scenario, h: hand_mod.Hand) -> None:
    """Refuse, before simulating, a scenario that cannot run on the hand ``h``.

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
    dt = h.model.opt.timestep
    if sc.duration < dt:
        raise ValueError(f"Scenario.duration must be at least one control step ({dt:g} s), got {sc.duration:g}")
    nt = 2 if h.planar else 3
    step = np.asarray(sc.goal) - np.asarray(sc.start)
    if sc.ramp == 0 and np.linalg.norm(step[:nt]) > DROP_DISTANCE:
        raise ValueError(f"the step from start to goal is {1e3 * np.linalg.norm(step[:nt]):.0f} mm: "
                         f"farther than DROP_DISTANCE ({1e3 * DROP_DISTANCE:.0f} mm), so the run would "
                         f"end 'dropped' before it starts; use a ramp or a nearer goal")
    from .dynamics import anchor_contacts
    from .trajectory import track_anchors
    d = mujoco.MjData(h.model)
    h.reset(data=d)
    anchors = anchor_contacts(h, d, h.contacts(d))
    h.set_object_pose(np.asarray(sc.goal, float), d)
    try:
        track_anchors(h, d, anchors)
    except RuntimeError as e:
        raise ValueError(f"the goal {tuple(round(v, 4) for v in sc.goal)} is out of the hand's reach "
                         f"with the grasp held ({e})") from None


def run(sc: Scenario, progress=None) -> Run:
    """Simulate one scenario; never raises on a failing run (see the module docstring).

    Raises
    ------
    ValueError
        Before simulating, for a scenario that cannot run on its hand (:func:`check_scenario`).

    Returns
    -------
    Run
        ``df`` columns: t, the pose and reference (``x, y, theta``, ``x_ref``, ...; m, rad),
        the desired wrench (``F_x, F_y, M_z``), the measured wrench on the object (``Fm_x,
        Fm_y, Mm_z``), the true and the nominal composite gravity (``N_true_*``, ``N_bar_*``), joint torques
        (``tau_1..``) and angles (``q_1..``), per fingertip the normal force (``fn_k``, N), friction use |f_t| / f_n
        (``cone_k``, against the true mu = 1) and the accumulated slip (``slip_k``, m: the
        integral of the tangential velocity of the tip's material point relative to the
        object's at the contact, so rolling is not slip), the gap between the object and the
        palm (``palm_gap``, m, capped at 0.1), whether a torque is at its limit
        (``saturated``) and the QP's ``qp_status``.
    """
    h = hand_mod.load(MODELS / sc.model)
    check_scenario(sc, h)
    nom = NominalModel(hand_mod.load(MODELS / sc.model))
    set_true_object(h, sc.mass_scale, sc.moi_scale)
    m, d = h.model, h.reset()
    dt = m.opt.timestep
    n_x, n_c, n_q = h.n_x, len(h.fingers), h.n_q
    pose_names, wrench_names = (POSE_2D, WRENCH_2D) if h.planar else (POSE_3D, WRENCH_3D)
    W = per_channel_weight(n_x) if sc.qp_weight == "per_channel" else None
    tau_lim = m.actuator_ctrlrange[:, 1].copy()
    opt = ForceOptimizer(n_x, n_c, n_q, tau_min=-tau_lim, tau_max=tau_lim, W=W)
    contacts = h.contacts(d)
    terms = nom.terms(d.qpos[h.hand_qpos], h.object_pose(d), contacts)
    ctrl = make_controller(sc, nom, terms, dt)
    ctrl.reset(h.object_pose(d))
    f_prev = np.linalg.solve(terms.J_h.T, d.ctrl)
    nt = 2 if h.planar else 3          # translation channels
    dN = np.zeros(n_x)                  # true minus nominal composite gravity
    dN[:nt] = -(m.body_mass[h.object_body] - nom.m_o) * m.opt.gravity[:nt]
    rng = np.random.default_rng(sc.seed)
    noise_std = np.concatenate([np.full(nt, sc.noise[0]), np.full(n_x - nt, sc.noise[1])])
    palm = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "palm")
    fromto = np.zeros(6)

    W_ext = np.zeros(6)                 # xfrc_applied: force (3), then torque (3), world frame
    if sc.wrench:
        w = np.asarray(sc.wrench[2:], float)
        if h.planar:
            W_ext[[0, 1, 5]] = w
        else:
            W_ext[:] = w
    n_steps = int(round(sc.duration / dt)) + 1
    cols = (["t"] + list(pose_names) + [f"{p}_ref" for p in pose_names] + list(wrench_names)
            + [w.replace("_", "m_", 1) for w in wrench_names]
            + [f"N_true_{p}" for p in pose_names] + [f"N_bar_{p}" for p in pose_names]
            + [f"tau_{k + 1}" for k in range(n_q)]
            + [f"q_{k + 1}" for k in range(n_q)]
            + [f"fn_{k + 1}" for k in range(n_c)] + [f"cone_{k + 1}" for k in range(n_c)]
            + [f"slip_{k + 1}" for k in range(n_c)] + ["palm_gap", "saturated"])
    log = np.full((n_steps, len(cols)), np.nan)
    qp_status = []
    slip = np.zeros(n_c)
    lost = sat = qp_bad = 0
    status = "ok"
    c6 = np.zeros(6)
    n_done = 0
    for k in range(n_steps):
        t = k * dt
        x_true = h.object_pose(d)
        contacts = h.contacts(d, require_all=False)
        if len(contacts) < n_c:
            lost += 1
            if lost * dt >= LOST_CONTACT_S:
                status = "dropped"
                break
        else:
            lost = 0
        r, _, _ = ctrl.reference(t)
        if np.linalg.norm((x_true - r)[:nt]) > DROP_DISTANCE:
            status = "dropped"
            break
        if _palm_contact(h, d, palm):
            status = "hit_palm"
            break
        x_meas = x_true + rng.normal(size=n_x) * noise_std if any(sc.noise) else x_true
        # A fingertip briefly off the object (for less than LOST_CONTACT_S) reads nothing on its
        # tactile sensor: the controller keeps the last grasp terms until it touches again.
        if len(contacts) == n_c:
            try:
                terms = nom.terms(d.qpos[h.hand_qpos], x_meas, contacts)
            except ValueError:
                status = "singular"
                break
        meas = Measurement(t, x_meas, d.qpos[h.hand_qpos].copy(), contacts,
                           h.object_velocity(d) if ctrl.needs_velocity else None)
        F = ctrl.step(t, meas, terms)
        if not (np.all(np.isfinite(F)) and np.all(np.isfinite(terms.G)) and np.all(np.isfinite(terms.J_h))):
            status = "nan"
            break
        res = opt.solve(F, terms.G, terms.J_h, f_prev)
        qp_status.append(res.status)
        qp_bad = qp_bad + 1 if res.status != "optimal" else 0
        if res.status == "optimal":     # else the last torques stay; qp_status says why
            f_prev = res.f
            d.ctrl[:] = res.tau
        is_sat = bool(np.any(np.abs(d.ctrl) >= tau_lim - 1e-9))
        sat = sat + 1 if is_sat else 0

        # -- log (the measured quantities are the simulator's, for analysis only) --------
        Fw, Tw = object_wrench(h, d)
        Fm = np.concatenate([Fw[:2], Tw[2:]]) if h.planar else np.concatenate([Fw, Tw])
        fn, cone = np.zeros(n_c), np.zeros(n_c)
        for c in contacts:
            kk = h.fingers.index(c.finger)
            mujoco.mj_contactForce(m, d, c.index, c6)      # contacts were read this step
            fn[kk] = c6[0]
            cone[kk] = np.hypot(c6[1], c6[2]) / c6[0] if c6[0] > 0 else 0.0
            v_rel = _body_velocity(m, d, h.tip_bodies[kk], c.pos) - \
                _body_velocity(m, d, h.object_body, c.pos)
            n = c.frame[:, 0]
            n3 = np.array([n[0], n[1], 0.0]) if h.planar else n
            slip[kk] += np.linalg.norm(v_rel - (v_rel @ n3) * n3) * dt
        log[k] = np.concatenate([[t], x_true, r, F, Fm, terms.N + dN, terms.N, d.ctrl,
                                 d.qpos[h.hand_qpos], fn, cone, slip,
                                 [mujoco.mj_geomDistance(m, d, palm, h.object_geoms[0], 0.1, fromto), is_sat]])
        n_done = k + 1
        if qp_bad >= QP_FAILURES:
            status = "qp_failed"
            break
        if sat * dt >= SATURATED_S:
            status = "saturated"
            break
        if sc.wrench:
            on = sc.wrench[0] <= t < sc.wrench[0] + sc.wrench[1]      # over the step from t to t + dt
            d.xfrc_applied[h.object_body] = W_ext if on else 0.0
        mujoco.mj_step(m, d)
        if not np.all(np.isfinite(d.qpos)):
            status = "nan"
            break
        if progress is not None:
            progress.update(1)
    df = pd.DataFrame(log[:n_done], columns=cols)
    df["saturated"] = df["saturated"].astype(bool)
    df["qp_status"] = qp_status[:n_done]
    return Run(sc, df, status)


def save_run(r: Run, directory: str | Path = RUNS_DIR) -> Path:
    """``figures/data/runs/<run_id>.csv`` (atomically)."""
    return atomic_write(Path(directory) / f"{r.scenario.run_id}.csv",
                        lambda p: r.df.to_csv(p, index=False, float_format="%.7g"))
