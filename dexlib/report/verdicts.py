"""The rules that turn measured numbers into a verdict on a claim of the paper (one home; used
by :mod:`dexlib.report.reproduction`, tested in ``tests/test_verdicts.py`` on data where each claim is
false).

Vocabulary (:data:`VERDICTS`): ``held``; ``held only with our change (<which>)``; ``partly``;
``not held``; ``not testable as posed``.  Every rule takes plain numbers and returns a
:class:`Verdict`, whose ``rule`` says what was tested with which tolerance and why.

The paper's configuration as printed is always tested first; a labelled change of ours can
only ever give ``held only with our change``, never ``held``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dexlib.sim.metrics import SETTLING_THRESHOLD

HELD, ONLY, PARTLY, NOT, UNTESTABLE = ("held", "held only with our change", "partly", "not held",
                                       "not testable as posed")
VERDICTS = (HELD, ONLY, PARTLY, NOT, UNTESTABLE)
#: resolution of every settling time: the 2 ms control step
RESOLUTION_S = 0.002


@dataclass
class Verdict:
    """A verdict on a claim of the paper and the rule that gave it.

    Attributes
    ----------
    verdict : str
        One of :data:`VERDICTS`.
    rule : str
        What was tested, with its tolerance and why.
    change : str
        The change of ours that the verdict needs: given exactly when ``verdict`` is ``held
        only with our change``, else "".
    text : str
        The verdict as the report prints it, the change in parentheses after ``held only with
        our change`` (read-only).

    Raises
    ------
    ValueError
        For a verdict outside :data:`VERDICTS`, or a change given with another verdict than
        ``held only with our change`` (or missing with it).
    """

    verdict: str         #: one of VERDICTS
    rule: str            #: what was tested, with its tolerance and why
    change: str = ""     #: the change of ours that the verdict needs (for ONLY)

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict must be one of {VERDICTS}, got {self.verdict!r}")
        if (self.verdict == ONLY) != bool(self.change):
            raise ValueError("'held only with our change' names the change, and only it does")

    @property
    def text(self) -> str:
        return f"{ONLY} ({self.change})" if self.verdict == ONLY else self.verdict


def _finite(v) -> bool:
    return v is not None and bool(np.isfinite(float(v)))


def first_that_holds(test, paper, changed: dict, rule: str, otherwise: str = NOT) -> Verdict:
    """``test(value) -> bool`` on the paper's configuration, then on each labelled change in
    order (``changed``: change -> value); ``otherwise`` when none passes."""
    if test(paper):
        return Verdict(HELD, rule)
    for change, v in changed.items():
        if test(v):
            return Verdict(ONLY, rule, change)
    return Verdict(otherwise, rule)


def by_config(test, values: dict, rule: str) -> Verdict:
    """:func:`first_that_holds` on one dict of values per configuration, the paper's first."""
    (_, paper), *changed = values.items()
    return first_that_holds(test, paper, dict(changed), rule)


def hand_tolerance(ours_s: float, paper_s: float) -> float:
    """The relative difference between our hand and the paper's, measured on a controller whose
    every gain is printed and none designed by us (MIC as printed, the paper's case): the
    tolerance of an absolute settling-time claim.

    Parameters
    ----------
    ours_s : float
        That controller's settling time on our hand (s; ``inf`` or NaN when it does not
        settle).
    paper_s : float
        The paper's settling time for it (s).

    Returns
    -------
    float
        ``|ours_s / paper_s - 1|``.

    Raises
    ------
    ValueError
        When that controller does not settle here (no measure of the difference in hands).
    """
    if not (_finite(ours_s) and paper_s > 0):
        raise ValueError("the reference controller does not settle: the difference in hands cannot be measured")
    return abs(ours_s / paper_s - 1.0)


def time_band(paper_s: float, tol: float) -> tuple:
    """The settling times (s) that :func:`within` counts as ``paper_s``: ``paper_s`` (1 -+
    ``tol``) widened by the 2 ms resolution on each side.

    Parameters
    ----------
    paper_s : float
        The paper's settling time (s).
    tol : float
        The relative tolerance (:func:`hand_tolerance`).

    Returns
    -------
    tuple of float
        (lowest, highest), s, both included.
    """
    return paper_s * (1 - tol) - RESOLUTION_S, paper_s * (1 + tol) + RESOLUTION_S


def within(paper_s: float, tol: float, ours_paper_config: float, changed: dict | None = None) -> Verdict:
    """A measured settling time "``paper_s``", two-sided: held when ours lies in
    :func:`time_band` (``paper_s`` within ``tol``, :func:`hand_tolerance`, and the 2 ms
    resolution).  A run much faster than the paper does not reproduce its number either; the
    rule says which side a value falls on.

    Parameters
    ----------
    paper_s : float
        The paper's settling time (s).
    tol : float
        The relative tolerance (:func:`hand_tolerance`).
    ours_paper_config : float
        Our settling time in the paper's configuration as printed (s; ``inf`` or None for a
        run that fails or never settles).
    changed : dict of str to float, optional
        Our settling time under each labelled change of ours, tried in order when the
        paper's configuration does not hold.

    Returns
    -------
    dexlib.report.verdicts.Verdict
        ``held``, ``held only with our change`` (the first change that holds) or ``not held``.
    """
    lo, hi = time_band(paper_s, tol)
    rule = (f"settling time in {paper_s:g} s x (1 -+ {tol:.3f}) -+ 2 ms = [{lo:.3f}, {hi:.3f}] s, two-sided; the "
            f"tolerance is the difference in hands, measured on MIC as printed (|ours / paper - 1|)")
    return first_that_holds(lambda v: _finite(v) and lo <= float(v) <= hi, ours_paper_config, changed or {}, rule)


def at_most(limit_s: float, ours_paper_config: float, changed: dict | None = None, what: str = "settling time"
            ) -> Verdict:
    """The one-sided reading of a time claim ("settles by ``limit_s``"), reported beside
    :func:`within`: held when ours is at most ``limit_s``.

    Parameters
    ----------
    limit_s : float
        The paper's time (s).
    ours_paper_config : float
        Our time in the paper's configuration (s; ``inf`` or None for a run that fails).
    changed : dict of str to float, optional
        Our time under each labelled change of ours, tried in order.
    what : str
        What the time is, for the rule.

    Returns
    -------
    dexlib.report.verdicts.Verdict
        ``held``, ``held only with our change`` or ``not held``.
    """
    return first_that_holds(lambda v: _finite(v) and float(v) <= limit_s, ours_paper_config, changed or {},
                            f"{what} <= {limit_s:.3f} s")


#: The flags of a verdict that a reader should weigh: S, the rule holds by construction of
#: the harness or the controller (it cannot fail here); T, a tolerance decides it (without
#: the tolerance the verdict differs); H, the harness decides it (a watchdog, a status).
FLAGS = {"S": "structural: holds by construction here, so it tests little",
         "T": "decided by a tolerance: without it the verdict differs",
         "H": "decided by the harness: a watchdog or a run status settles it"}


def tolerance_decides(paper_s: float, tol: float, ours_paper_config: float, changed: dict | None = None) -> bool:
    """Whether :func:`within` with the tolerance ``tol`` and without it (the 2 ms resolution
    alone) give different verdicts (flag T).

    Parameters
    ----------
    paper_s, tol, ours_paper_config : float
        As :func:`within`'s.
    changed : dict of str to float, optional
        As :func:`within`'s.

    Returns
    -------
    bool
        True when the verdict or its change differ.
    """
    a = within(paper_s, tol, ours_paper_config, changed)
    b = within(paper_s, 0.0, ours_paper_config, changed)
    return (a.verdict, a.change) != (b.verdict, b.change)


def firm_contact(lost_steps: dict) -> Verdict:
    """Design goal 3, firm contact: per configuration (paper's first; values: the steps with a
    fingertip off the object, over every run of the claim), no fingertip leaves the object.

    Parameters
    ----------
    lost_steps : dict of str to int
        Configuration -> the control steps with a fingertip off the object (None: not
        measured), the paper's configuration first.

    Returns
    -------
    dexlib.report.verdicts.Verdict
        ``held`` when no step is lost in the paper's configuration, ``held only with our
        change`` when none is lost under a change, else ``not held``.
    """
    return by_config(lambda n: n is not None and int(n) == 0, lost_steps,
                     "every fingertip touches the object at every control step of every run")


def slower(fast: dict, slow: dict, slow_nominal_ok: dict, what: str, reference: str = "the reference") -> Verdict:
    """A claim "``what`` is slower than the reference": per configuration (keys: "" for the
    paper's, then labelled changes; values: settling times in s, ``inf`` for failed runs), the
    baseline must settle at the nominal object (``slow_nominal_ok``: a baseline that fails
    without any uncertainty proves nothing) and be slower by more than the 2 ms resolution.

    Parameters
    ----------
    fast : dict of str to float
        The reference's settling times per configuration (s).
    slow : dict of str to float
        The baseline's settling times per configuration (s); its keys are the configurations
        tested.
    slow_nominal_ok : dict of str to bool
        Whether the baseline settles at the nominal object, per configuration.
    what : str
        The baseline, for the rule.
    reference : str
        The reference, for the rule.

    Returns
    -------
    dexlib.report.verdicts.Verdict
        ``not testable as posed`` when the baseline fails at the nominal object in every
        configuration; else ``held``, ``held only with our change`` or ``not held``.
    """
    rule = (f"{what} and {reference} settle at the nominal object, {reference} settles on the paper's case, and "
            f"{what} is slower there by more than the 2 ms resolution (or fails)")
    testable = {k: bool(slow_nominal_ok.get(k)) for k in slow}
    ok = {k: testable[k] and (not _finite(slow[k]) or float(slow[k]) > float(fast[k]) + RESOLUTION_S)
          and _finite(fast[k]) for k in slow}
    if ok.get(""):
        return Verdict(HELD, rule)
    for k in slow:
        if k and ok[k]:
            return Verdict(ONLY, rule, k)
    if not any(testable.values()):
        return Verdict(UNTESTABLE, rule + f"; {what} fails at the nominal object in every configuration")
    return Verdict(NOT, rule)


def faster_than_best(ours: dict, best_others: dict, rule_what: str) -> Verdict:
    """A claim "ours converges faster than each other method": ours (per configuration, the
    paper's first) against the best (smallest) settling time of each other family's rows.

    Parameters
    ----------
    ours : dict of str to float
        Our settling times per configuration (s): "" for the paper's, then labelled changes.
    best_others : dict of str to float
        Each other method -> its best settling time (s; ``inf`` when every row fails).
    rule_what : str
        What is compared, for the rule.

    Returns
    -------
    dexlib.report.verdicts.Verdict
        ``held`` when ours is faster than the best of them by more than 2 ms, ``held only with
        our change`` or ``not held``.
    """
    best = min((float(v) for v in best_others.values() if _finite(v)), default=np.inf)
    names = ", ".join(f"{k} {v:.2f} s" if _finite(v) else f"{k} fails" for k, v in best_others.items())
    rule = f"{rule_what} faster than the best row of each other method by more than 2 ms ({names})"
    return first_that_holds(lambda v: _finite(v) and float(v) + RESOLUTION_S < best,
                            ours[""], {k: v for k, v in ours.items() if k}, rule)


def interval_matches(printed: float, decimals: int, brackets: dict) -> Verdict:
    """A printed number (``decimals`` after the point) against certified brackets [lower,
    upper] per configuration: held when the bracket meets the printed value's rounding
    interval.

    Parameters
    ----------
    printed : float
        The paper's number.
    decimals : int
        Its digits after the point.
    brackets : dict of str to tuple of float
        Configuration -> (lower, upper), the paper's first (None: not computed).

    Returns
    -------
    dexlib.report.verdicts.Verdict
        ``held``, ``held only with our change`` or ``not held``.
    """
    h = 0.5 * 10.0 ** -decimals
    rule = (f"the certified bracket [lower, upper] meets [{printed - h:.{decimals + 1}f}, {printed + h:.{decimals + 1}f}], "
            f"the rounding interval of the printed {printed:.{decimals}f}")
    return by_config(lambda b: b is not None and b[0] <= printed + h and b[1] >= printed - h, brackets, rule)


def below(limit: float, values: dict, what: str) -> Verdict:
    """A claim "``what`` < ``limit``" per configuration (the paper's first).

    Parameters
    ----------
    limit : float
        The paper's bound.
    values : dict of str to float
        Configuration -> our value, the paper's first.
    what : str
        The quantity, for the rule.

    Returns
    -------
    dexlib.report.verdicts.Verdict
        ``held``, ``held only with our change`` or ``not held``.
    """
    return by_config(lambda v: _finite(v) and float(v) < limit, values, f"{what} < {limit:g}")


def all_settle(counts: dict, n_cases: int, others: dict | None = None) -> Verdict:
    """A robustness claim over a grid: per configuration (paper's first) the number of cases
    settled within the record must be all ``n_cases`` and, with ``others`` (the best row of
    each other method, settled counts in the same configuration), more than each of them.
    ``partly`` when ours settles every case but does not beat another method, or settles at
    least half.

    Parameters
    ----------
    counts : dict of str to int
        Configuration -> the cases ours settles, the paper's first.
    n_cases : int
        The cases of the grid.
    others : dict of str to dict, optional
        Each other method -> its settled counts per configuration.

    Returns
    -------
    dexlib.report.verdicts.Verdict
        ``held``, ``held only with our change``, ``partly`` or ``not held``.
    """
    others = others or {}

    def test(k):
        c = counts[k]
        return c == n_cases and all(c > o.get(k, 0) for o in others.values())
    rule = f"every one of the {n_cases} cases settles within the record" + (
        " and more cases than the best row of " + " and of ".join(others) +
        "; partly when ours settles every case without beating another method, or at least half of them"
        if others else "; partly when at least half of them do")
    keys = list(counts)
    if test(keys[0]):
        return Verdict(HELD, rule)
    for k in keys[1:]:
        if test(k):
            return Verdict(ONLY, rule, k)
    if max(counts.values()) >= n_cases / 2:
        return Verdict(PARTLY, rule)
    return Verdict(NOT, rule)


def converges(gap_pct: dict, mismatch_pct: float, what: str) -> Verdict:
    """A claim "``what`` converges to the true gravity": the final gap below 5% (footnote 1's
    threshold) of the nominal-to-true mismatch, per configuration (paper's first).

    Parameters
    ----------
    gap_pct : dict of str to float
        Configuration -> the final gap between the estimate and the true gravity, % (None or
        NaN for a run that fails).
    mismatch_pct : float
        The nominal-to-true mismatch, %.
    what : str
        The estimate, for the rule.

    Returns
    -------
    dexlib.report.verdicts.Verdict
        ``held``, ``held only with our change`` or ``not held``.
    """
    lim = SETTLING_THRESHOLD * mismatch_pct
    return by_config(lambda v: _finite(v) and float(v) <= lim, gap_pct,
                     f"the run finishes and its final |F - N_true| <= 5% of the {mismatch_pct:.1f}% nominal-to-true "
                     f"gap = {lim:.2f}%")


def worst(verdicts) -> Verdict:
    """The weakest of several verdicts on parts of one claim (held > partly > not held), with
    their rules joined.

    Parameters
    ----------
    verdicts : iterable of dexlib.report.verdicts.Verdict
        The parts' verdicts (at least one); any other verdict counts as weaker than ``not
        held``.

    Returns
    -------
    dexlib.report.verdicts.Verdict
        The weakest one's verdict and change (the first, on a tie), the distinct rules
        joined by ``"; "``.
    """
    order = {HELD: 0, PARTLY: 1, NOT: 2}
    v = list(verdicts)
    w = max(v, key=lambda x: order.get(x.verdict, 3))
    rules = "; ".join(dict.fromkeys(x.rule for x in v))
    return Verdict(w.verdict, rules, w.change)


def no_slip(cone_max: float, slip_m: float, path_m: float) -> Verdict:
    """"No slip": the contact forces inside the true cone (friction use < 1), and the
    accumulated slip per tip below 5% of the object's path; ``partly`` when only the cone
    holds.

    Parameters
    ----------
    cone_max : float
        The largest friction use over the run (1: on the true cone).
    slip_m : float
        The largest accumulated slip per fingertip (m).
    path_m : float
        The object's path (m).

    Returns
    -------
    dexlib.report.verdicts.Verdict
        ``held``, ``partly`` or ``not held`` (forces outside the cone).
    """
    rule = "friction use < 1 of the true cone, and slip per tip <= 5% of the object's path (per hand)"
    if not cone_max < 1:
        return Verdict(NOT, rule)
    return Verdict(HELD if slip_m <= SETTLING_THRESHOLD * path_m else PARTLY, rule)


def small_effect(peak_error, band, share: float, min_share: float = 0.9) -> Verdict:
    """d_LTI "mainly below 12 Hz, suppressed by the robust controller": at least ``min_share``
    of its energy below 12 Hz, and the pose error it causes in the closed loop inside the 5%
    band of each channel's step; ``partly`` when only one holds.

    Parameters
    ----------
    peak_error : array_like
        The closed loop's peak pose error per channel (m, rad; :func:`dexlib.experiments.comparison.d_lti_effect`).
    band : array_like
        The 5% band of each channel's step (m, rad).
    share : float
        d_LTI's share of energy below 12 Hz.
    min_share : float
        The share the claim needs.

    Returns
    -------
    dexlib.report.verdicts.Verdict
        ``held`` when both hold, ``partly`` when one does, else ``not held``.
    """
    rule = (f"share of energy below 12 Hz >= {min_share:g}, and the closed-loop pose error d_LTI causes <= 5% of each "
            f"channel's step")
    a = share >= min_share
    b = bool(np.all(np.asarray(peak_error, float) <= np.asarray(band, float)))
    return Verdict(HELD if a and b else PARTLY if a or b else NOT, rule)


def recovers(results: dict) -> Verdict:
    """Disturbance rejection (design goal 2): per configuration (paper's first) and
    disturbance, the run finishes and the pose returns into the 5% band; values
    {disturbance: (status, recovery time)}.

    Parameters
    ----------
    results : dict of str to dict
        Configuration -> {disturbance: (status, recovery time in s)} (None: not run), the
        paper's first.

    Returns
    -------
    dexlib.report.verdicts.Verdict
        ``held``, ``held only with our change`` or ``not held``.
    """
    return by_config(lambda r: r is not None and all(s == "ok" and _finite(t) for s, t in r.values()), results,
                     "every disturbance run finishes and returns into the 5% band of the paper's step")


def order_kept(order: int, margin_at_order: float, margin_full: float, gap: float, smallest: int) -> Verdict:
    """The printed controller order: an input of our reduction, not a result, so the claim is
    not testable as posed unless the controller of that order loses the margin (then not
    held); ``smallest`` is reported beside it.

    Parameters
    ----------
    order : int
        The printed order.
    margin_at_order, margin_full : float
        The robust stability margin of the controller reduced to ``order`` and of the full one.
    gap : float
        The certificate's relative gap: a margin below ``margin_full / (1 + gap)`` is lost.
    smallest : int
        The smallest order tried that keeps the margin.

    Returns
    -------
    dexlib.report.verdicts.Verdict
        ``not held`` when the margin is lost, else ``not testable as posed``.
    """
    rule = (f"order {order} is our choice (the paper's number, used as the input of the reduction); smallest of the "
            f"orders tried that keeps the margin within the certificate's gap: {smallest}")
    if margin_at_order < margin_full / (1 + gap):
        return Verdict(NOT, rule)
    return Verdict(UNTESTABLE, rule)


def structural(needs_velocity: bool) -> Verdict:
    """"No velocity measurement": the controller class does not ask the simulation for it.

    Parameters
    ----------
    needs_velocity : bool
        The controller class's ``needs_velocity``.

    Returns
    -------
    dexlib.report.verdicts.Verdict
        ``held`` when it is False, else ``not held``.
    """
    return Verdict(NOT if needs_velocity else HELD, "the controller's needs_velocity is False, so the simulation hands "
                   "it no velocity")


def rule_directions(verdicts) -> Verdict:
    """The tuning rules of Sec. IV-B as a whole: held when every rule's direction is seen in
    the sweep, partly when some are, not held when none is.

    Parameters
    ----------
    verdicts : iterable of str
        Each rule's verdict (:func:`dexlib.experiments.tuning.rule_verdicts`' ``verdict``
        column): ``"held"`` or another.

    Returns
    -------
    dexlib.report.verdicts.Verdict
        ``held``, ``partly`` or ``not held``.
    """
    v = list(verdicts)
    n = sum(x == "held" for x in v)
    return Verdict(HELD if n == len(v) else NOT if n == 0 else PARTLY,
                   "each rule's direction seen in the sweep by more than the 2 ms resolution")


#: The share of designs that must hold a claim for the ensemble to hold it: the goal of 90%.
HELD_SHARE = 0.9


def ensemble_verdict(held, what: str, share: float = HELD_SHARE) -> Verdict:
    """``held`` when at least ``share`` of the designs hold the claim (``held``: one bool per
    design), ``not held`` otherwise; the rule says k of N.

    Parameters
    ----------
    held : array_like of bool
        Per design, whether it holds the claim.
    what : str
        The claim, for the rule.
    share : float
        The share of designs needed (:data:`HELD_SHARE`, 90%, by default).

    Returns
    -------
    dexlib.report.verdicts.Verdict
        ``held`` or ``not held``; ``not testable as posed`` for an empty ensemble.
    """
    held = np.asarray(held, bool)
    if held.size == 0:
        return Verdict(UNTESTABLE, f"{what}: no designs in the ensemble")
    k, n = int(held.sum()), held.size
    rule = (f"{what}: held for {k} of {n} designs (the ensemble holds a claim when at least "
            f"{100 * share:.0f}% of its designs do)")
    return Verdict(HELD if k >= share * n else NOT, rule)
