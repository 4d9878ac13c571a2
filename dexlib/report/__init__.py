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

#: each module's public names, re-exported here
_NAMES = {
    "verdicts": ["Verdict", "hand_tolerance", "time_band", "within", "at_most", "tolerance_decides",
        "firm_contact", "slower", "faster_than_best", "interval_matches", "below", "all_settle",
        "converges", "worst", "no_slip", "small_effect", "recovers", "order_kept", "structural",
        "rule_directions", "ensemble_verdict"],
    "reproduction": ["load", "settling_limit", "ensemble_data"],
}
__all__, __getattr__, __dir__ = exports(__name__, _NAMES)
