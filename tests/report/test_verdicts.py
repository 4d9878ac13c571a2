"""Every verdict rule gets `not held` (or the weaker verdict its claim calls for) on data where
its claim is false, `held` where it is true in the paper's configuration, and `held only with
our change` where only a labelled change makes it true."""
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from dexlib.experiments.tuning import rule_verdicts
from dexlib.report import verdicts as vd

INF = np.inf


def test_vocabulary_is_closed():
    with pytest.raises(ValueError):
        vd.Verdict("yes", "r")
    with pytest.raises(ValueError):
        vd.Verdict(vd.ONLY, "r")              # must name the change
    assert vd.Verdict(vd.ONLY, "r", "smoothed step").text == "held only with our change (smoothed step)"


def test_hand_tolerance():
    assert vd.hand_tolerance(3.4287, 3.6097) == pytest.approx(0.0501, abs=1e-4)
    with pytest.raises(ValueError, match="cannot be measured"):
        vd.hand_tolerance(INF, 3.6)


def test_within():
    assert vd.within(0.91, 0.05, 0.90).verdict == vd.HELD
    assert vd.within(0.91, 0.05, 0.957).verdict == vd.HELD         # <= 0.91 * 1.05 + 2 ms
    assert vd.within(0.91, 0.05, 0.958).verdict == vd.NOT
    assert vd.within(0.91, 0.05, 1.26).verdict == vd.NOT
    assert vd.within(0.91, 0.05, INF).verdict == vd.NOT              # a failed run
    v = vd.within(0.91, 0.05, 1.26, {"per-channel Psi": 0.89})
    assert (v.verdict, v.change) == (vd.ONLY, "per-channel Psi")
    assert vd.within(0.91, 0.05, 1.26, {"per-channel Psi": 1.20}).verdict == vd.NOT


def test_within_is_two_sided_on_fig11():
    # Fig. 11: the paper's 1.6804 s; K_2d settles in 1.26 s, far faster: the number is not
    # reproduced, though the one-sided reading ("settles by 1.768 s") holds
    lo, hi = vd.time_band(1.6804, 0.0501)
    assert lo == pytest.approx(1.6804 * 0.9499 - 0.002) and hi == pytest.approx(1.6804 * 1.0501 + 0.002)
    assert vd.within(1.6804, 0.0501, 1.26).verdict == vd.NOT
    assert vd.within(1.6804, 0.0501, 1.60).verdict == vd.HELD
    assert vd.within(1.6804, 0.0501, lo - 1e-3).verdict == vd.NOT
    assert vd.at_most(hi, 1.26).verdict == vd.HELD
    assert vd.at_most(hi, INF).verdict == vd.NOT


def test_tolerance_decides():
    # Fig. 6 with per-channel Psi: 0.89 s against 0.91 s holds with the 5% hand tolerance only
    assert vd.tolerance_decides(0.91, 0.05, 1.26, {"per-channel Psi": 0.89})
    assert not vd.tolerance_decides(0.91, 0.05, 0.911)         # within the 2 ms resolution alone
    assert not vd.tolerance_decides(0.91, 0.05, 2.0)           # outside either way


def test_firm_contact():
    assert vd.firm_contact({"": 0, "c": 0}).verdict == vd.HELD
    v = vd.firm_contact({"": 15, "c": 0})
    assert (v.verdict, v.change) == (vd.ONLY, "c")
    assert vd.firm_contact({"": 15, "c": 3}).verdict == vd.NOT
    assert set(vd.FLAGS) == {"S", "T", "H"}


def test_slower():
    ok = {"": True, "c": True}
    assert vd.slower({"": 0.9, "c": 0.9}, {"": 1.7, "c": 1.7}, ok, "B").verdict == vd.HELD
    assert vd.slower({"": 0.9, "c": 0.9}, {"": 0.5, "c": 0.5}, ok, "B").verdict == vd.NOT
    # equal within the 2 ms resolution is not slower
    assert vd.slower({"": 0.9, "c": 0.9}, {"": 0.901, "c": 0.901}, ok, "B").verdict == vd.NOT
    # a baseline that fails at the nominal object proves nothing ...
    v = vd.slower({"": 1.26, "c": 0.89}, {"": INF, "c": 1.02}, {"": False, "c": True}, "B")
    assert (v.verdict, v.change) == (vd.ONLY, "c")
    # ... and if it fails there in every configuration the claim is not testable
    assert vd.slower({"": 1.26}, {"": INF}, {"": False}, "B").verdict == vd.UNTESTABLE


def test_faster_than_best():
    assert vd.faster_than_best({"": 1.26}, {"DOB": 5.0, "MIC": 3.4}, "ds").verdict == vd.HELD
    assert vd.faster_than_best({"": 1.26}, {"DOB": 5.0, "MIC": 0.9}, "ds").verdict == vd.NOT
    v = vd.faster_than_best({"": 1.26, "psi": 0.8}, {"DOB": 5.0, "MIC": 0.9}, "ds")
    assert (v.verdict, v.change) == (vd.ONLY, "psi")
    assert vd.faster_than_best({"": INF}, {"DOB": INF, "MIC": INF}, "ds").verdict == vd.NOT


def test_interval_matches():
    assert vd.interval_matches(1.62, 2, {"": (1.617, 1.630)}).verdict == vd.HELD
    assert vd.interval_matches(1.62, 2, {"": (1.16, 1.17)}).verdict == vd.NOT
    v = vd.interval_matches(1.62, 2, {"": (1.16, 1.17), "normalized": (1.617, 1.630)})
    assert (v.verdict, v.change) == (vd.ONLY, "normalized")
    assert vd.interval_matches(1.62, 2, {"": (1.626, 1.64)}).verdict == vd.NOT


def test_below():
    assert vd.below(1.0, {"": 0.93}, "mu").verdict == vd.HELD
    assert vd.below(1.0, {"": 16.3, "K_2d": 2.43, "dksyn": 1.05}, "mu").verdict == vd.NOT
    assert vd.below(1.0, {"": 16.3, "dksyn": 0.98}, "mu").verdict == vd.ONLY


def test_all_settle():
    assert vd.all_settle({"": 15}, 15, {"DOB": {"": 3}, "MIC": {"": 6}}).verdict == vd.HELD
    # every case, but not more than a baseline
    assert vd.all_settle({"": 15}, 15, {"DOB": {"": 15}}).verdict == vd.PARTLY
    assert vd.all_settle({"": 9, "ramp": 15}, 15, {"MIC": {"": 6, "ramp": 9}}).verdict == vd.ONLY
    assert vd.all_settle({"": 3}, 15).verdict == vd.NOT


def test_converges():
    assert vd.converges({"": 0.03}, 20.0, "F_y").verdict == vd.HELD
    assert vd.converges({"": 5.0}, 20.0, "F_y").verdict == vd.NOT   # only three quarters of the gap closed
    assert vd.converges({"": INF}, 20.0, "F_y").verdict == vd.NOT


def test_no_slip_and_structural():
    assert vd.no_slip(0.62, 0.0005, 0.0149).verdict == vd.HELD
    assert vd.no_slip(0.62, 0.002, 0.0149).verdict == vd.PARTLY
    assert vd.no_slip(1.2, 0.0, 0.0149).verdict == vd.NOT
    assert vd.structural(False).verdict == vd.HELD
    assert vd.structural(True).verdict == vd.NOT


def test_small_effect():
    band = np.array([5.5e-4, 5e-4, 4.4e-3])
    assert vd.small_effect([2e-5, 6e-6, 6e-5], band, 0.995).verdict == vd.HELD
    # a pure step has 99% of its energy below 12 Hz too: the share alone does not decide
    assert vd.small_effect([1e-3, 6e-6, 6e-5], band, 0.99).verdict == vd.PARTLY
    assert vd.small_effect([1e-3, 6e-6, 6e-5], band, 0.5).verdict == vd.NOT


def test_recovers():
    good = {"pulse": ("ok", 0.3), "push": ("ok", 0.8)}
    assert vd.recovers({"": good}).verdict == vd.HELD
    assert vd.recovers({"": {"pulse": ("ok", INF), "push": ("ok", 0.8)}}).verdict == vd.NOT
    assert vd.recovers({"": {"pulse": ("dropped", INF), "push": ("ok", 0.8)}, "psi": good}).verdict == vd.ONLY


def test_order_kept():
    assert vd.order_kept(29, 1.617, 1.617, 0.01, 13).verdict == vd.UNTESTABLE
    assert vd.order_kept(29, 1.2, 1.617, 0.01, 33).verdict == vd.NOT


def test_tuning_rules_fail_on_a_contradicting_sweep():
    def sweep(settle):
        rows = []
        for w, p, vals in (("W_perf", "omega_c", (1, 2, 3)), ("W_perf", "G_l", (1, 2, 3)), ("W_perf", "G_h", (1, 2, 3)),
                           ("W_u", "G_l", (1, 2, 3)), ("W_dis", "G_l", (1, 2, 3))):
            for k, v in enumerate(vals):
                rows.append(dict(weight=w, parameter=p, value=v, **{"settling [s]": settle[(w, p)][k],
                                                                    "max |u_X| [m/s^2]": [30, 20, 10][k]}))
        return pd.DataFrame(rows)
    as_paper = {("W_perf", "omega_c"): (0.5, 0.4, 0.3), ("W_perf", "G_l"): (0.3, 0.4, 0.5),
                ("W_perf", "G_h"): (0.5, 0.4, 0.3), ("W_u", "G_l"): (0.3, 0.4, 0.5), ("W_dis", "G_l"): (0.5, 0.4, 0.3)}
    v = rule_verdicts(sweep(as_paper)).set_index(["weight", "parameter", "measured"]).verdict
    assert v[("W_perf", "omega_c", "settling [s]")] == "held"
    assert v[("W_dis", "G_l", "max |u_X| [m/s^2]")] == "contradicted"   # the effort falls here
    flipped = dict(as_paper)
    flipped[("W_perf", "omega_c")] = (0.3, 0.4, 0.5)
    flipped[("W_perf", "G_l")] = (0.4, 0.4, 0.4)
    v = rule_verdicts(sweep(flipped)).set_index(["weight", "parameter", "measured"]).verdict
    assert v[("W_perf", "omega_c", "settling [s]")] == "contradicted"
    assert v[("W_perf", "G_l", "settling [s]")] == "no effect"
    failed = sweep(as_paper)
    failed = failed[failed["weight"] == "W_dis"].drop(columns="max |u_X| [m/s^2]")
    failed.loc[failed.index[1], "settling [s]"] = np.inf        # a MuJoCo run that hit the palm
    v = rule_verdicts(failed)
    assert list(v["measured"]) == ["settling [s]"]              # only the rule it measures
    assert list(v["verdict"]) == ["not testable"]
    assert vd.rule_directions(["held", "contradicted"]).verdict == vd.PARTLY
    assert vd.rule_directions(["contradicted", "no effect"]).verdict == vd.NOT


def test_worst_of_the_parts():
    a, b = vd.no_slip(0.6, 0.0005, 0.0149), vd.no_slip(0.9, 0.002, 0.0108)
    assert vd.worst([a, b]).verdict == vd.PARTLY
    assert vd.worst([a, vd.no_slip(1.1, 0.0, 0.01)]).verdict == vd.NOT
    assert vd.worst([a, a]).verdict == vd.HELD


def test_a_claim_on_the_normalized_k_names_the_normalization():
    """Where the dual-stage evidence runs K_2d (designed on our normalized outputs; the
    paper's weights as printed lose the object), "held" is not the paper's configuration."""
    from dexlib.report.reproduction import NORMALIZED, Claim, _with_normalization
    held = Claim("withstands 40% mass and 50% MoI uncertainty, more than DOB and MIC", "yes", "9/15", "",
                 vd.Verdict(vd.HELD, "rule"), on_k="K_2d")
    v = _with_normalization(held).verdict
    assert v.verdict == vd.ONLY and v.change == NORMALIZED
    only = Claim("rejects external disturbances u_dis", "yes", "", "", vd.Verdict(vd.ONLY, "rule", "psi"), on_k="K_2d")
    assert _with_normalization(only).verdict.change == f"{NORMALIZED}; psi"
    other = Claim("DOB converges slightly faster than MIC", "yes", "", "", vd.Verdict(vd.HELD, "rule"))
    assert _with_normalization(other).verdict.verdict == vd.HELD
    failed = replace(held, verdict=vd.Verdict(vd.NOT, "rule"))
    assert _with_normalization(failed).verdict.verdict == vd.NOT


def test_tally_counts_every_claim_once():
    from dexlib.report.reproduction import Claim, tally
    rows = [Claim("a", "", "", "", vd.Verdict(vd.HELD, "r")), Claim("b", "", "", "", vd.Verdict(vd.NOT, "r")),
            Claim("c", "", "", "", vd.Verdict(vd.NOT, "r"))]
    assert tally(rows) == "**3 claims of the paper, tested: 1 held as printed, 2 not held.**"


def test_score_table_codes_flags_and_the_ensemble_row():
    """The scan table names each change by its code (a change of no known kind gets a new
    code, none is dropped), shows each flag, and puts an ensemble claim's k/N on the row of
    the claim it re-tests, not on a row of its own."""
    from dexlib.report.reproduction import CHANGE_CODES, Claim, change_codes, score_table
    rows = [Claim("settles (Fig. 6)", "0.91 s", "dropped", "0.89 s",
                  vd.Verdict(vd.ONLY, "r", "performance outputs normalized by the nominal floor (K_2d); per-channel Psi "
                             "weighting in QP (19)"), flags="T", key="Fig. 6"),
            Claim("something new", "yes", "no", "yes", vd.Verdict(vd.ONLY, "r", "a change nobody named")),
            Claim("over the ensemble (Fig. 6)", "0.91 s", "", "",
                  vd.ensemble_verdict([True, False, False], "settles"), key="Fig. 6", ensemble=True)]
    per, legend = change_codes(rows)
    assert per[0] == ["C1", "C2"] and per[1] == [f"C{len(CHANGE_CODES) + 1}"] and per[2] == []
    assert legend[f"C{len(CHANGE_CODES) + 1}"] == "a change nobody named"
    lines = score_table(rows)
    body = [ln for ln in lines if ln.startswith("| [")]
    assert len(body) == 2                                  # the ensemble claim has no row of its own
    assert "1 of 3: not held" in body[0] and "[T]" in body[0] and "(C1, C2)" in body[0]
    assert "[T]" not in body[1]


def test_claims_flag_h_where_the_harness_stop_decides(monkeypatch):
    """Every claim is judged twice, without the saturation stop (the paper's simulation has
    none) and with it; where the verdicts differ the claim carries [H] and says what the stop
    would give; where they agree, no flag."""
    from dexlib.report import reproduction as rp

    def decided_by_stop(ev):
        return [rp.Claim("decided", "", "", "", vd.Verdict(vd.NOT if ev.stop else vd.HELD, "r"))]

    def same_either_way(ev):
        return [rp.Claim("same", "", "", "", vd.Verdict(vd.HELD, "r"))]
    monkeypatch.setattr(rp, "CLAIMS", [decided_by_stop, same_either_way])
    monkeypatch.setattr(rp.Evidence, "of", classmethod(lambda cls, data: cls(data, None, 0.05, "", "psi", "dks")))
    a, b = rp.claims({})
    assert a.verdict.verdict == vd.HELD and a.flags == "H" and "stop the verdict would be not held" in a.flag_note
    assert b.flags == "" and b.flag_note == ""


def test_a_design_held_nowhere_on_the_grid_still_gets_its_theta_claim():
    """``make redesign`` can give a K_2d that hits the palm in every cell of the robustness
    grid; the theta claim then says the grid shows nothing, instead of failing on an empty
    spread (it did, and stopped the report)."""
    from dexlib.report import reproduction as rp
    data = rp.load()
    g = data["robustness"].copy()
    mine = g["row"] == "dual_stage"
    g.loc[mine, "status"] = "hit_palm"
    g.loc[mine, [c for c in g.columns if c.startswith("settling")]] = np.nan
    data["robustness"] = g
    (c,) = rp.moi_on_theta(rp.Evidence.of(data))
    assert "no run of the grid settles theta" in c.note
    (held,) = rp.moi_on_theta(rp.Evidence.of(rp.load()))      # the committed grid: a spread
    assert "changes by at most" in held.note
