"""A closed-loop run as plain data: :class:`Scenario`, its validation, its run id, and grids of
scenarios."""
from __future__ import annotations

import hashlib
import itertools
import json
from collections.abc import Callable
from dataclasses import dataclass, fields, replace
from pathlib import Path

import numpy as np

from dexlib.control import registry
from dexlib.model.hand import Hand
from dexlib.model.reference import PLANAR_GOAL, PLANAR_START

from . import world

POSE_2D = ("x", "y", "theta")
WRENCH_2D = ("F_x", "F_y", "M_z")
POSE_3D = ("x", "y", "z", "rx", "ry", "rz")
WRENCH_3D = ("F_x", "F_y", "F_z", "M_x", "M_y", "M_z")

@dataclass
class Scenario:
    """One closed-loop run, as plain data.

    Attributes
    ----------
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
    model : the hand's MuJoCo model, a file of :data:`dexlib.paths.MODELS`
        ("planar_hand.xml"; "hand3d.xml" for the 3D hand, with 6 pose coordinates)
    tag : a label of ours, in the run id only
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
    saturation_stop : whether the run ends as ``saturated`` once a joint torque has been at its
        limit for :data:`dexlib.sim.loop.SATURATED_S` (True; the harness's watchdog, not the
        paper's); False lets the run go on to ``duration``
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
    saturation_stop: bool = True

    def __post_init__(self):
        # canonical values (floats, tuples), so that equal scenarios are equal and get one run_id
        for w in WORLD_FIELDS:
            setattr(self, w.name, w.check(w.name, getattr(self, w.name)))
        for name in ("duration", "ramp"):
            setattr(self, name, _finite(name, getattr(self, name)))
        if not self.duration > 0:
            raise ValueError(f"Scenario.duration must be positive, got {self.duration!r}")
        if self.ramp < 0:
            raise ValueError(f"Scenario.ramp must be 0 (the paper's step) or a positive duration in s, got {self.ramp!r}")
        self.noise = _vector("noise", self.noise, 2)
        if min(self.noise) < 0:
            raise ValueError(f"Scenario.noise must be two non-negative standard deviations (m, rad), got {self.noise!r}")
        self.start, self.goal = _vector("start", self.start), _vector("goal", self.goal)
        if len(self.start) != len(self.goal):
            raise ValueError(f"Scenario.goal must have as many values as Scenario.start ({len(self.start)}), "
                             f"got {len(self.goal)}")
        self.seed = _count("seed", self.seed)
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
        if not isinstance(self.saturation_stop, (bool, np.bool_)):
            raise ValueError(f"Scenario.saturation_stop must be True or False, got {self.saturation_stop!r}")
        self.saturation_stop = bool(self.saturation_stop)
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
        field, except that a field of :data:`HASHED_IF_SET` counts only where it differs from
        its default, so that adding such a field keeps every stored run's id."""

        def canon(v):
            if isinstance(v, float):
                return float(v).hex()
            if isinstance(v, tuple):
                return [canon(x) for x in v]
            return v
        d = {k: canon(v) for k, v in sorted(self.__dict__.items())
             if k not in HASHED_IF_SET or _differs(self, k)}
        text = json.dumps(d, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:8]


def _differs(sc: Scenario, name: str) -> bool:
    return getattr(sc, name) != DEFAULTS[name]


def _short(v) -> str:
    if isinstance(v, tuple):
        return "-".join(f"{x:g}" for x in v)
    return f"{v:g}" if isinstance(v, float) else str(v)


def _positive(name, v) -> float:
    x = _finite(name, v)
    if not x > 0:
        raise ValueError(f"Scenario.{name} must be positive, got {x!r}")
    return x


def _model_or_positive(name, v) -> float:
    x = _finite(name, v)
    if x < 0:
        raise ValueError(f"Scenario.{name} must be 0 (the model's) or positive, got {x!r}")
    return x


def _count(name, v) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
        raise ValueError(f"Scenario.{name} must be a non-negative integer, got {v!r}")
    return int(v)


@dataclass(frozen=True)
class WorldField:
    """One axis of the simulated truth: a :class:`Scenario` field that the controller does not
    know.

    Attributes
    ----------
    name : str
        The :class:`Scenario` field.
    check : callable
        ``check(name, value)`` -> the canonical value, or ValueError naming the field.
    tag : callable
        ``tag(value)`` -> the run id's tag where the value differs from its default ("": the
        value is in the hash only, as the mass and MoI are in the id's prefix).
    apply : callable or None
        ``apply(hand, value)``: the edit of the true MuJoCo model; None for a field that acts
        elsewhere (``delay``: :class:`~dexlib.sim.sensing.Sensing`).
    model_value : object
        The value that leaves the model as it is (``apply`` is not called); None: always applied.
    hashed_if_set : bool
        Hashed only where it differs from its default (:data:`HASHED_IF_SET`): a field added
        after runs were stored keeps their ids.
    """

    name: str
    check: Callable
    tag: Callable
    apply: Callable | None
    model_value: object = None
    hashed_if_set: bool = True


#: The true world's axes, in the order of their run-id tags.  A new axis is a field of
#: :class:`Scenario` and one entry here: its check, its tag, and its edit of the model.
WORLD_FIELDS = (
    WorldField("mass_scale", _positive, lambda v: "", world.scale_true_mass, hashed_if_set=False),
    WorldField("moi_scale", _positive, lambda v: "", world.scale_true_inertia, hashed_if_set=False),
    WorldField("friction", _positive, lambda v: f"mu{v:g}", world.set_true_friction, model_value=1.0),
    WorldField("delay", _count, lambda v: f"delay{v}", None),
    WorldField("impratio", _model_or_positive, lambda v: f"impratio{v:g}", world.set_true_impratio,
               model_value=0.0),
    WorldField("contact_timeconst", _model_or_positive, lambda v: f"tc{1e3 * v:g}ms",
               world.set_contact_timeconst, model_value=0.0),
)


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
    **{w.name: (lambda sc, w=w: w.tag(getattr(sc, w.name))) for w in WORLD_FIELDS},
    "saturation_stop": lambda sc: "nostop",
}
#: Fields hashed only where they differ from their default (:meth:`Scenario.digest`): at its
#: default such a field leaves the run id as it is without the field.
HASHED_IF_SET = tuple(w.name for w in WORLD_FIELDS if w.hashed_if_set) + ("saturation_stop",)


def apply_world(h: Hand, sc: Scenario) -> None:
    """Edit the MuJoCo model ``h`` into the scenario's true world, field by field of
    :data:`WORLD_FIELDS` (the controller keeps the nominal object).

    Parameters
    ----------
    h : dexlib.model.hand.Hand
        A freshly loaded hand, edited in place.
    sc : Scenario
        The run whose world it becomes.
    """
    for w in WORLD_FIELDS:
        v = getattr(sc, w.name)
        if w.apply is not None and v != w.model_value:
            w.apply(h, v)


def controller_names() -> tuple:
    """Every registered controller (:mod:`dexlib.control.registry`).

    Returns
    -------
    tuple of str
        Their names, in registration order.
    """
    return registry.names()


def pose_names(sc: Scenario) -> tuple:
    """The pose coordinates of the scenario's hand (planar: x, y, theta).

    Parameters
    ----------
    sc : Scenario
        The run.

    Returns
    -------
    tuple of str
        :data:`POSE_2D` or :data:`POSE_3D`.
    """
    return POSE_2D if len(sc.start) == 3 else POSE_3D


def grid(base: Scenario, axes: dict) -> list:
    """Every combination of ``axes`` ({field: values}) on the scenario ``base``, the last axis
    fastest.  Any field of :class:`Scenario` can be an axis; a controller that takes gains and
    has none gets its searched ones (``Spec.default_gains``).

    Parameters
    ----------
    base : Scenario
        The fields that do not vary.
    axes : dict
        {field name: sequence of values}.

    Returns
    -------
    list of Scenario
        One per combination.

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
    if isinstance(v, (str, bytes)):       # float("6") would pass; a string is a mistake here
        raise ValueError(f"Scenario.{name} must be a finite number, got the string {v!r}")
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ValueError(f"Scenario.{name} must be a finite number, got {v!r}") from None
    if not np.isfinite(x):
        raise ValueError(f"Scenario.{name} must be a finite number, got {v!r}")
    return x + 0.0      # -0.0 and 0.0 are the same scenario


def _vector(name, v, n=None) -> tuple:
    if isinstance(v, (str, bytes)) or any(isinstance(e, (str, bytes)) for e in np.ravel(np.asarray(v, object))):
        raise ValueError(f"Scenario.{name} must be a sequence of finite numbers, got {v!r}")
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


def row_key(sc: Scenario) -> str:
    """The comparison's row of a scenario: its controller, with ``+psi`` where QP (19) weighs Psi
    per channel (:data:`dexlib.experiments.comparison.ROWS`).

    Parameters
    ----------
    sc : Scenario
        The run.

    Returns
    -------
    str
        The row's key.
    """
    return sc.controller + ("+psi" if sc.qp_weight == "per_channel" else "")
