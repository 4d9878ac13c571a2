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

import itertools
import math
from collections import deque
from dataclasses import dataclass, fields, replace
from pathlib import Path

import mujoco
import numpy as np
import pandas as pd

from . import MODELS, hand as hand_mod
from .control import Measurement, StepReference, registry
from .dynamics import NominalModel
from .forceopt import ForceOptimizer, per_channel_weight
from .reference import PLANAR_GOAL, PLANAR_START
from .robust.atomic import atomic_write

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

    controller : a name in :mod:`dexlib.control.registry` (:func:`controller_names`):
        "dual_stage" (K_2d.npz / K_3d.npz), "dual_stage_dksyn" (K_2d_dksyn.npz: the
        ``dksyn``-defaults design, saved by the classical iteration, ``gain_search=False``),
        "dual_stage_hinf" (K_2d_hinf.npz: plain H-infinity on the same weights), "dual_stage_printed" (K_2d_printed.npz: D-K on the weights as
        printed), "robust_no_fl", "dob" (Sec. VI-B.1 as printed: printed law, gains and
        force units), "dob_accel" (the same in acceleration units, F = M_bar u + N_bar),
        "dob_stable" (the standard observer law, acceleration units), "dob_retuned" (as
        printed, gains from ``gains``), "mic" (Sec. VI-B.2 as printed), "mic_retuned" (gains
        from ``gains``)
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
    friction : the true friction coefficient of every contact with the object (MuJoCo's
        contact pairs; 1 in the models, Sec. VI-C); the controller keeps mu = 0.5774
    delay : measurement delay in control steps: the controller sees the object pose (and,
        for the full-state baselines, velocity) of ``delay`` steps before; joint encoders and
        the tactile contacts are read without delay
    impratio, contact_timeconst : MuJoCo's soft-contact model of the true world (0: the
        model's own, impratio 20 and a 4 ms time constant in ``solref`` of every contact pair
        with the object): how much the frictional directions give under a tangential load
        (the creep that :func:`contact_readings` counts as slip), for testing what causes slip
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
    friction: float = 1.0
    delay: int = 0
    impratio: float = 0.0
    contact_timeconst: float = 0.0

    def __post_init__(self):
        # canonical values (floats, tuples), so that equal scenarios are equal and get one run_id
        for name in ("mass_scale", "moi_scale", "duration", "ramp", "friction", "impratio", "contact_timeconst"):
            setattr(self, name, _finite(name, getattr(self, name)))
        for name in ("impratio", "contact_timeconst"):
            if getattr(self, name) < 0:
                raise ValueError(f"Scenario.{name} must be 0 (the model's) or positive, got {getattr(self, name)!r}")
        for name in ("mass_scale", "moi_scale", "duration", "friction"):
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
        for name in ("seed", "delay"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
                raise ValueError(f"Scenario.{name} must be a non-negative integer, got {v!r}")
            setattr(self, name, int(v))
        if self.controller not in controller_names():
            raise ValueError(f"Scenario.controller must be one of {controller_names()}, got {self.controller!r}")
        self.gains = _vector("gains", self.gains) if len(self.gains) else ()
        need = registry.get(self.controller).gain_groups * len(self.start)
        if not need and self.gains:
            raise ValueError(f"Scenario.gains is only for {tuple(k for k in controller_names() if registry.get(k).gain_groups)}, "
                             f"not {self.controller!r}")
        if need and len(self.gains) != need:
            raise ValueError(f"{self.controller} needs {need} gains ({registry.get(self.controller).gain_groups} per "
                             f"pose coordinate), got {len(self.gains)}")
        if need and min(self.gains) <= 0:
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
        """File name of the run: a readable prefix (controller, mass and MoI change in %, then a
        tag per field that differs from its default, :data:`ID_TAGS`) and a short hash of the
        fields (:meth:`digest`), so that two scenarios share an id exactly when they are equal."""
        s = f"{self.controller}_m{round(100 * (self.mass_scale - 1)):+d}_I{round(100 * (self.moi_scale - 1)):+d}"
        if self.model != DEFAULTS["model"]:
            s = f"{Path(self.model).stem}_{s}"
        changed = [f.name for f in fields(self) if _differs(self, f.name)]
        for name in [k for k in ID_TAGS if k in changed] + [k for k in changed if k not in ID_TAGS]:
            tag = ID_TAGS[name](self) if name in ID_TAGS else f"{name}{_short(getattr(self, name))}"
            s += f"_{tag}" if tag else ""
        return f"{s}_{self.digest()}"

    def digest(self) -> str:
        """8 hex digits of a hash of the fields' canonical values (floats exactly, by hex): every
        field of the first saved runs, and a later field (:data:`LATER_FIELDS`) only where it
        differs from its default, so that an id saved before that field existed still names
        the same run."""
        import hashlib
        import json

        def canon(v):
            if isinstance(v, float):
                return float(v).hex()
            if isinstance(v, tuple):
                return [canon(x) for x in v]
            return v
        d = {k: canon(v) for k, v in sorted(self.__dict__.items())
             if k not in LATER_FIELDS or _differs(self, k)}
        text = json.dumps(d, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:8]


def _differs(sc: Scenario, name: str) -> bool:
    return getattr(sc, name) != DEFAULTS[name]


def _short(v) -> str:
    if isinstance(v, tuple):
        return "-".join(f"{x:g}" for x in v)
    return f"{v:g}" if isinstance(v, float) else str(v)


#: The readable tag in run ids of a field that differs from its default, in this order (the
#: mass and MoI are always in the prefix, the model before it; a tag of "": the field is in
#: the hash only). A field not listed is written ``<name><value>`` after these.
ID_TAGS = {
    "controller": lambda sc: "", "mass_scale": lambda sc: "", "moi_scale": lambda sc: "",
    "model": lambda sc: "", "start": lambda sc: "", "goal": lambda sc: "", "seed": lambda sc: "",
    "noise": lambda sc: f"noise{sc.seed}",
    "ramp": lambda sc: f"ramp{sc.ramp:g}",
    "qp_weight": lambda sc: f"qp-{sc.qp_weight}",
    "gains": lambda sc: "tuned",
    "wrench": lambda sc: f"wrench{sc.wrench[1]:g}s",
    "duration": lambda sc: f"{sc.duration:g}s",
    "tag": lambda sc: sc.tag,
    "friction": lambda sc: f"mu{sc.friction:g}",
    "delay": lambda sc: f"delay{sc.delay}",
    "impratio": lambda sc: f"impratio{sc.impratio:g}",
    "contact_timeconst": lambda sc: f"tc{1e3 * sc.contact_timeconst:g}ms",
}
#: fields added after the first saved runs: hashed only where they differ from the default
LATER_FIELDS = ("friction", "delay", "impratio", "contact_timeconst")


def controller_names() -> tuple:
    """Every registered controller (:mod:`dexlib.control.registry`)."""
    return registry.names()


def pose_names(sc: Scenario) -> tuple:
    """The pose coordinates of the scenario's hand (planar: x, y, theta)."""
    return POSE_2D if len(sc.start) == 3 else POSE_3D


def grid(base: Scenario, axes: dict) -> list:
    """Every combination of ``axes`` ({field: values}) on the scenario ``base``, the last axis
    fastest.  Any field of :class:`Scenario` can be an axis; a controller that takes gains and
    has none gets its searched ones (``Spec.default_gains``).

    Raises
    ------
    ValueError
        When an axis is not a field of :class:`Scenario`, or has no values.
    """
    names = [f.name for f in fields(Scenario)]
    for k, v in axes.items():
        if k not in names:
            raise ValueError(f"grid axis {k!r} is not a field of Scenario ({', '.join(names)})")
        if len(v) == 0:
            raise ValueError(f"grid axis {k!r} has no values")
    out = []
    for combo in itertools.product(*axes.values()):
        kw = dict(zip(axes, combo))
        if "gains" not in kw and "controller" in kw and kw["controller"] != base.controller:
            kw["gains"] = registry.gains_for(kw["controller"])
        out.append(replace(base, **kw))
    return out


QP_WEIGHTS = ("paper", "per_channel")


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


#: every field's default, canonical (as ``Scenario()`` holds it)
DEFAULTS = dict(Scenario().__dict__)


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


def set_true_friction(h: hand_mod.Hand, mu: float) -> None:
    """Set the friction coefficient of every contact pair with the object (the simulated truth;
    the force optimizer keeps its design value)."""
    if not mu > 0:
        raise ValueError(f"friction coefficient must be positive, got {mu}")
    for i in _object_pairs(h):
        h.model.pair_friction[i, :2] = mu


def _object_pairs(h: hand_mod.Hand) -> list:
    """The contact pairs (indices into MuJoCo's ``pair_*``) with the object on one side."""
    m, (obj, _) = h.model, h.geom_lookup()
    return [i for i in range(m.npair) if m.pair_geom1[i] in obj or m.pair_geom2[i] in obj]


def set_contact_softness(h: hand_mod.Hand, impratio: float = 0.0, timeconst: float = 0.0) -> None:
    """The true world's soft contacts: MuJoCo's ``impratio`` and the time constant of ``solref``
    of every contact pair with the object (0 keeps the model's value).

    Raises
    ------
    ValueError
        For a time constant below two time steps (MuJoCo would silently raise it to that).
    """
    m = h.model
    if timeconst and timeconst < 2 * m.opt.timestep:
        raise ValueError(f"contact time constant {timeconst:g} s is below two time steps ({2 * m.opt.timestep:g} s), "
                         f"where MuJoCo clamps it")
    if impratio:
        m.opt.impratio = impratio
    if timeconst:
        for i in _object_pairs(h):
            m.pair_solref[i, 0] = timeconst


def make_controller(sc: Scenario, nominal: NominalModel, terms0, dt: float):
    """The controller a scenario names (:mod:`dexlib.control.registry`), built from the nominal
    model and its saved design."""
    ref = StepReference(np.asarray(sc.start, float), np.asarray(sc.goal, float), sc.ramp)
    n = len(sc.start)
    gains = np.asarray(sc.gains, float).reshape(-1, n)
    b = registry.Build(ref, dt, "2d" if nominal.hand.planar else "3d", terms0, gains)
    return registry.build(sc.controller, b)


def _twist(m, d, body, v: np.ndarray):
    """The body's angular and linear velocity (world frame, at its origin), as MuJoCo gives it
    (into the 6-vector ``v``), as two lists of floats."""
    mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, body, v, 0)
    v = v.tolist()
    return v[:3], v[3:]


def object_contact_forces(h: hand_mod.Hand, d: mujoco.MjData, table: hand_mod.ContactTable | None = None) -> dict:
    """Every contact with the object, read once a step: {its row in ``data.contact``: (sign,
    normal force, tangential force 1, tangential force 2)} in MuJoCo's contact frame (N), the
    sign +1 where the object is geom2 (the force acts on it), -1 where it is geom1.  ``table``:
    :func:`dexlib.hand.contact_table` of ``d``, read now if not given."""
    out = {}
    if d.ncon:
        m, c6 = h.model, np.zeros(6)
        obj, _ = h.geom_lookup()
        tab = hand_mod.contact_table(d) if table is None else table
        for i, (g1, g2) in enumerate(zip(tab.geom1, tab.geom2)):
            s = 1.0 if g2 in obj else (-1.0 if g1 in obj else 0.0)
            if s != 0.0:
                mujoco.mj_contactForce(m, d, i, c6)
                out[i] = (s, *c6[:3].tolist())
    return out


def object_wrench(h: hand_mod.Hand, d: mujoco.MjData, forces: dict | None = None,
                  table: hand_mod.ContactTable | None = None):
    """Net contact force (N) and moment about the object's centre of mass (N m) on the object,
    world frame, from MuJoCo's contact forces (``forces``: :func:`object_contact_forces`, and
    ``table``, both of the state now in ``d``, read now if not given; for analysis only, like
    Fig. 6c's sensor)."""
    tab = hand_mod.contact_table(d) if table is None and d.ncon else table
    forces = object_contact_forces(h, d, tab) if forces is None else forces
    Fx = Fy = Fz = Tx = Ty = Tz = 0.0
    if forces:
        cx, cy, cz = d.xipos[h.object_body].tolist()
        frames, poss = tab.frame, tab.pos
        # in Python floats: numpy's per-call cost dominates on 3-vectors
        for i, (s, a, b, c) in forces.items():
            r = frames[i]           # rows: normal, tangent 1, tangent 2
            fx = s * (r[0] * a + r[3] * b + r[6] * c)       # the force that acts on geom2
            fy = s * (r[1] * a + r[4] * b + r[7] * c)
            fz = s * (r[2] * a + r[5] * b + r[8] * c)
            px, py, pz = poss[i][0] - cx, poss[i][1] - cy, poss[i][2] - cz
            Fx, Fy, Fz = Fx + fx, Fy + fy, Fz + fz
            Tx, Ty, Tz = Tx + (py * fz - pz * fy), Ty + (pz * fx - px * fz), Tz + (px * fy - py * fx)
    return np.array([Fx, Fy, Fz]), np.array([Tx, Ty, Tz])


def _palm_contact(h, d, palm_geom, table: hand_mod.ContactTable | None = None) -> bool:
    if not d.ncon:
        return False
    obj, _ = h.geom_lookup()
    tab = hand_mod.contact_table(d) if table is None else table
    for g1, g2, dist in zip(tab.geom1, tab.geom2, tab.dist):
        if (g1 == palm_geom and g2 in obj) or (g2 == palm_geom and g1 in obj):
            if dist < 0:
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


class Sensing:
    """Sensing stage: the true state -> what the controller measures.  Pose noise (seeded by
    the scenario; one draw per step, only when ``noise`` is set) and a measurement delay of
    ``delay`` control steps on the object pose and velocity (before the first ``delay`` steps
    the controller sees the start)."""

    def __init__(self, sc: Scenario, h: hand_mod.Hand):
        nt = 2 if h.planar else 3
        self.rng = np.random.default_rng(sc.seed)
        self.std = np.concatenate([np.full(nt, sc.noise[0]), np.full(h.n_x - nt, sc.noise[1])])
        self.noisy = any(sc.noise)
        self.past = deque(maxlen=sc.delay + 1)

    def object_state(self, x_true: np.ndarray, xd_true: np.ndarray | None):
        """(pose, velocity) as measured this step."""
        x = x_true + self.rng.normal(size=len(x_true)) * self.std if self.noisy else x_true
        self.past.append((x, xd_true))
        return self.past[0]


class Actuation:
    """Actuation stage: the desired wrench F -> fingertip forces (QP (19)) -> joint torques in
    MuJoCo's ``ctrl``; and the scenario's external wrench on the object."""

    def __init__(self, sc: Scenario, h: hand_mod.Hand, terms0):
        m = h.model
        W = per_channel_weight(h.n_x) if sc.qp_weight == "per_channel" else None
        self.tau_lim = m.actuator_ctrlrange[:, 1].copy()
        self._at_limit = (self.tau_lim - 1e-9).tolist()
        self.opt = ForceOptimizer(h.n_x, len(h.fingers), h.n_q, tau_min=-self.tau_lim, tau_max=self.tau_lim, W=W)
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
    whether the run goes on, and ``status`` says why it stopped."""

    def __init__(self, dt: float, n_c: int, nt: int):
        self.dt, self.n_c, self.nt = dt, n_c, nt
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
        return self.stop("saturated") if self.sat * self.dt >= SATURATED_S else True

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
    that names them otherwise is refused."""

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


def contact_readings(h: hand_mod.Hand, d: mujoco.MjData, contacts, slip: np.ndarray, dt: float,
                     forces: dict | None = None):
    """Per fingertip: normal force (N), friction use |f_t| / f_n, and ``slip`` (m) advanced by
    this step's tangential velocity of the tip's material point relative to the object's at
    the contact (so rolling is not slip).  ``forces``: :func:`object_contact_forces` of the
    state now in ``d``, read now if not given.  For analysis only, like Fig. 6c's sensor."""
    m = h.model
    forces = object_contact_forces(h, d) if forces is None else forces
    n_c = len(h.fingers)
    fn, cone = np.zeros(n_c), np.zeros(n_c)
    # in Python floats: numpy's per-call cost dominates on 3-vectors
    v6 = np.zeros(6)
    wo, vo = _twist(m, d, h.object_body, v6)       # the same for every contact
    xpos = d.xpos.tolist()
    po = xpos[h.object_body]
    for c in contacts:
        kk = h.fingers.index(c.finger)
        _, f0, f1, f2 = forces[c.index]            # contacts were read this step
        fn[kk] = f0
        cone[kk] = math.hypot(f1, f2) / f0 if f0 > 0 else 0.0
        tip = h.tip_bodies[kk]
        wt, vt = _twist(m, d, tip, v6)
        p = c.pos.tolist()
        v_rel = [a - b for a, b in zip(_point_velocity(wt, vt, xpos[tip], p),
                                       _point_velocity(wo, vo, po, p))]
        n = c.frame[:, 0].tolist()
        n3 = (n[0], n[1], 0.0) if h.planar else n
        vn = v_rel[0] * n3[0] + v_rel[1] * n3[1] + v_rel[2] * n3[2]
        slip[kk] += math.sqrt(sum((v - vn * u) ** 2 for v, u in zip(v_rel, n3))) * dt
    return fn, cone


def _point_velocity(w, v, origin, p):
    """World velocity (a tuple) of the material point at ``p`` of a body turning at ``w`` and moving
    at ``v`` at ``origin`` (lists of floats): v + w x (p - origin)."""
    rx, ry, rz = p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]
    return (v[0] + w[1] * rz - w[2] * ry, v[1] + w[2] * rx - w[0] * rz, v[2] + w[0] * ry - w[1] * rx)


def run(sc: Scenario, progress=None) -> Run:
    """Simulate one scenario; never raises on a failing run (see the module docstring).

    The loop is its stages: :class:`Sensing`, the controller, :class:`Actuation`, a
    :class:`Recorder` and a :class:`Watchdog`.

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
    nom = NominalModel(hand_mod.load(MODELS / sc.model))
    set_true_object(h, sc.mass_scale, sc.moi_scale)
    if sc.friction != DEFAULTS["friction"]:
        set_true_friction(h, sc.friction)
    set_contact_softness(h, sc.impratio, sc.contact_timeconst)
    m, d = h.model, h.reset()
    dt = m.opt.timestep
    n_x, n_c, n_q = h.n_x, len(h.fingers), h.n_q
    nt = 2 if h.planar else 3          # translation channels
    pose, wrench = (POSE_2D, WRENCH_2D) if h.planar else (POSE_3D, WRENCH_3D)
    # column names, made once: the recorder takes each with its value
    C_T, C_REF = ("t",), tuple(f"{p}_ref" for p in pose)
    C_FM = tuple(w.replace("_", "m_", 1) for w in wrench)
    C_NT, C_NB = tuple(f"N_true_{p}" for p in pose), tuple(f"N_bar_{p}" for p in pose)
    C_TAU, C_Q = tuple(f"tau_{k + 1}" for k in range(n_q)), tuple(f"q_{k + 1}" for k in range(n_q))
    C_FN, C_CONE = tuple(f"fn_{k + 1}" for k in range(n_c)), tuple(f"cone_{k + 1}" for k in range(n_c))
    C_SLIP, C_END = tuple(f"slip_{k + 1}" for k in range(n_c)), ("palm_gap", "saturated")

    contacts = h.contacts(d)
    hq = h.hand_qpos_ix
    terms = nom.terms(d.qpos[hq], h.object_pose(d), contacts)
    ctrl = make_controller(sc, nom, terms, dt)
    ctrl.reset(h.object_pose(d))
    sensing, act = Sensing(sc, h), Actuation(sc, h, terms)
    dog = Watchdog(dt, n_c, nt)
    dN = np.zeros(n_x)                  # true minus nominal composite gravity
    dN[:nt] = -(m.body_mass[h.object_body] - nom.m_o) * m.opt.gravity[:nt]
    palm = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "palm")
    fromto = np.zeros(6)
    n_steps = int(round(sc.duration / dt)) + 1
    rec = Recorder(n_steps)
    qp_status = []
    slip = np.zeros(n_c)
    for k in range(n_steps):
        t = k * dt
        x_true = h.object_pose(d)
        table = hand_mod.contact_table(d) if d.ncon else None      # read once, shared this step
        contacts = h.contacts(d, require_all=False, table=table)
        r, _, _ = ctrl.reference(t)
        if not dog.sensed(len(contacts), x_true, r, _palm_contact(h, d, palm, table)):
            break
        x_meas, xd_meas = sensing.object_state(x_true, h.object_velocity(d) if ctrl.needs_velocity else None)
        # A fingertip briefly off the object (for less than LOST_CONTACT_S) reads nothing on its
        # tactile sensor: the controller keeps the last grasp terms until it touches again.
        if len(contacts) == n_c:
            try:
                terms = nom.terms(d.qpos[hq], x_meas, contacts)
            except ValueError:
                dog.stop("singular")
                break
        F = ctrl.step(t, Measurement(t, x_meas, d.qpos[hq].copy(), contacts, xd_meas), terms)
        if not dog.commanded(F, terms):
            break
        status, is_sat = act.torques(F, terms, d)
        qp_status.append(status)

        # -- log (the measured quantities are the simulator's, for analysis only) --------
        forces = object_contact_forces(h, d, table)
        Fw, Tw = object_wrench(h, d, forces, table)
        Fm = np.concatenate([Fw[:2], Tw[2:]]) if h.planar else np.concatenate([Fw, Tw])
        fn, cone = contact_readings(h, d, contacts, slip, dt, forces)
        rec.record(k, [(C_T, t), (pose, x_true), (C_REF, r), (wrench, F), (C_FM, Fm), (C_NT, terms.N + dN),
                       (C_NB, terms.N), (C_TAU, d.ctrl), (C_Q, d.qpos[hq]), (C_FN, fn), (C_CONE, cone),
                       (C_SLIP, slip),
                       (C_END, (mujoco.mj_geomDistance(m, d, palm, h.object_geoms[0], 0.1, fromto), is_sat))])
        if not dog.actuated(status, is_sat):
            break
        act.external(t, h, d)
        mujoco.mj_step(m, d)
        if not dog.stepped(d.qpos):
            break
        if progress is not None:
            progress.update(1)
    df = rec.frame()
    if "saturated" in df:
        df["saturated"] = df["saturated"].astype(bool)
    df["qp_status"] = qp_status[:rec.n]
    return Run(sc, df, dog.status)


def save_run(r: Run, directory: str | Path = RUNS_DIR) -> Path:
    """``figures/data/runs/<run_id>.csv`` (atomically)."""
    return atomic_write(Path(directory) / f"{r.scenario.run_id}.csv",
                        lambda p: r.df.to_csv(p, index=False, float_format="%.7g"))
