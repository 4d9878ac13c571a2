"""Experiments over many runs: the comparison of Sec. VI (:mod:`.comparison`), the baselines'
gain search (:mod:`.baselines`), the weight-tuning sweeps (:mod:`.tuning`), the design
ensemble (:mod:`.ensemble`) and the robustness atlas (:mod:`.atlas`), all executed by one
runner (:mod:`.runner`).

The public API below is re-exported here; the modules stay importable as before (``from
dexlib.experiments import comparison as cmp``).  Where two modules define the same name, one
is re-exported at most: :func:`sweep` is the atlas's (:func:`.tuning.sweep`, the nominal designs of one weight
parameter, is not); no module's ``main`` (its command line) is.

The names are re-exported lazily (a module ``__getattr__``, PEP 562): importing the package
imports none of its modules, so that ``python -m`` of a module with a command line (the atlas,
the ensemble, the report) runs it once, as ``__main__``, not also as the package's import.
"""
from dexlib._lazy import exports

#: each module's public names, re-exported here
_NAMES = {
    "runner": ["Execution", "execute", "Store", "MemoryStore", "CsvStore", "PartStore",
        "run_scenarios", "SimTask", "run_design"],
    "comparison": ["row_order", "scenario", "no_stop_scenarios", "disturbance_scenarios",
        "theta_task_scenarios", "beyond_box_scenarios", "printed_weights_scenarios", "slip_scenarios",
        "slip_summary", "RunManyOptions", "run_many", "run_set", "grid_scenarios", "settled", "robustness_table",
        "robustness_counts", "case_scenarios", "paper_table", "disturbances_shown", "d_lti_effect",
        "describe_3d_run"],
    "atlas": ["SweepOptions", "certified_box", "plan", "summary_row", "load", "sweep", "share_table", "status_counts",
        "slice_table"],
    "ensemble": ["file_stem", "settles", "headline", "predictors"],
    "baselines": ["search"],
    "tuning": ["nominal_design", "sweep_table", "robust_sweep", "mujoco_table", "rule_verdicts"],
}
__all__, __getattr__, __dir__ = exports(__name__, _NAMES)
