"""The report: verdict rules (:mod:`.verdicts`), the claims and REPRODUCTION.md
(:mod:`.reproduction`), and number formatting stable under nbval (:mod:`.fmt`).

The public API below is re-exported here; the modules stay importable as before (``from
dexlib.report import reproduction``).  Not re-exported: :func:`.fmt.fmt`, whose name is its
module's (``from dexlib.report.fmt import fmt``, as the notebooks write it, would still work,
but ``dexlib.report.fmt`` would no longer be the module), and the claim
:func:`.reproduction.firm_contact` (:func:`firm_contact` is the verdict rule).

The names are re-exported lazily (a module ``__getattr__``, PEP 562): importing the package
imports none of its modules, so that ``python -m`` of a module with a command line (the atlas,
the ensemble, the report) runs it once, as ``__main__``, not also as the package's import.
"""
from dexlib._lazy import exports

__all__ = [
    # verdicts
    "Verdict", "hand_tolerance", "time_band", "within", "at_most", "tolerance_decides", "firm_contact", "slower",
    "faster_than_best", "interval_matches", "below", "all_settle", "converges", "worst", "no_slip", "small_effect",
    "recovers", "order_kept", "structural", "rule_directions", "ensemble_verdict",
    # reproduction
    "load", "settling_limit", "ensemble_data",
]

#: where each re-exported name lives
_HOMES = {
    **dict.fromkeys(["ensemble_data", "load", "settling_limit"], "reproduction"),
    **dict.fromkeys(["Verdict", "all_settle", "at_most", "below", "converges", "ensemble_verdict", "faster_than_best", "firm_contact", "hand_tolerance", "interval_matches", "no_slip", "order_kept", "recovers", "rule_directions", "slower", "small_effect", "structural", "time_band", "tolerance_decides", "within", "worst"], "verdicts"),
}

__getattr__, __dir__ = exports(__name__, _HOMES, __all__)
