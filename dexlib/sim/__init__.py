"""Closed-loop simulation in MuJoCo at 2 ms (Sec. VI): scenario -> run -> DataFrame.

- :mod:`.scenario`  :class:`Scenario` (plain data, validated), run ids, grids of scenarios, and
  :data:`WORLD_FIELDS`, the true world's axes (a new axis is a field and one entry there).
- :mod:`.world`     the simulated truth: the object's mass and MoI, friction, contact softness.
- :mod:`.sensing`   pose noise and delay, contact forces, the object's wrench, fingertip readings.
- :mod:`.loop`      the stages of a step, :func:`run` and :func:`save_run`.
- :mod:`.metrics`   settling time, overshoot, drift: pure functions of a run.
- :mod:`.summary`   one run, one row: the summary-row schema the run tables share.
"""
from . import metrics
from .loop import (
                   DROP_DISTANCE,
                   LOST_CONTACT_S,
                   QP_FAILURES,
                   SATURATED_S,
                   Actuation,
                   Recorder,
                   Run,
                   Watchdog,
                   check_scenario,
                   make_controller,
                   run,
                   save_run,
)
from .scenario import (
                   DEFAULTS,
                   ID_TAGS,
                   POSE_2D,
                   POSE_3D,
                   QP_WEIGHTS,
                   WORLD_FIELDS,
                   WRENCH_2D,
                   WRENCH_3D,
                   Scenario,
                   WorldField,
                   apply_world,
                   controller_names,
                   grid,
                   pose_names,
                   row_key,
)
from .sensing import Sensing, contact_readings, object_contact_forces, object_wrench
from .summary import (
    DISTURBANCES,
    disturbance_kind,
    scenario_columns,
    settling_band,
    step_metrics,
    summarize,
    summarize_scenario,
)
from .world import set_contact_softness, set_true_friction, set_true_object

__all__ = ["metrics", "DROP_DISTANCE", "LOST_CONTACT_S", "QP_FAILURES", "SATURATED_S", "Actuation",
           "Recorder", "Run", "Watchdog", "check_scenario", "make_controller", "run", "save_run",
           "summarize", "summarize_scenario", "step_metrics", "scenario_columns", "settling_band", "disturbance_kind",
           "DISTURBANCES", "DEFAULTS", "ID_TAGS", "POSE_2D", "POSE_3D", "QP_WEIGHTS", "WRENCH_2D",
           "WRENCH_3D", "WORLD_FIELDS", "WorldField", "apply_world", "Scenario", "controller_names", "grid", "pose_names", "row_key", "Sensing",
           "contact_readings", "object_contact_forces", "object_wrench", "set_contact_softness",
           "set_true_friction", "set_true_object"]
