"""The ensemble's rules (dexlib.experiments.ensemble, and its claims in dexlib.report.reproduction): a claim over
the designs holds only when enough of them hold it, and the headline design is picked by a
rule that reads no MuJoCo result."""
import os

import control as ct
import numpy as np
import pandas as pd
import pytest

from dexlib.experiments import ensemble as en
from dexlib.report import reproduction as rp
from dexlib.report import verdicts as vd


def _table(fig06, pre, rp_mu=None):
    """A synthetic ensemble: per design the Fig. 6 settling time without and with the
    prefilter (inf: the run failed)."""
    n = len(fig06)
    rows = []
    for i, (a, b) in enumerate(zip(fig06, pre)):
        r = {"name": f"d{i}", "rp_mu": (rp_mu or list(np.linspace(1.2, 1.0, n)))[i], "certified": True,
             "margin_lower": 1.5, "margin_upper": 1.52, "nominal_perf": 18.0, "prefilter_s": 0.4}
        for case, t in (("fig06", a), ("fig06+prefilter", b), ("fig11", a), ("fig11+prefilter", b)):
            r[f"{case} status"] = "ok" if np.isfinite(t) else "hit_palm"
            r[f"{case} settling_s"] = t
        for p in ("x", "y", "theta"):
            r[f"linear overshoot {p} [%]"] = 50.0
        rows.append(r)
    return pd.DataFrame(rows)


def test_the_ensemble_holds_a_claim_only_at_90_percent():
    assert vd.ensemble_verdict([True] * 9 + [False], "x").verdict == vd.HELD
    v = vd.ensemble_verdict([True] * 8 + [False] * 2, "x")
    assert v.verdict == vd.NOT and "8 of 10" in v.rule
    assert vd.ensemble_verdict([], "x").verdict == vd.UNTESTABLE


def test_settles_needs_an_ok_run_within_the_limit():
    t = _table([0.9, 0.95, 1.2, np.inf], [0.9] * 4)
    assert en.settles(t, "fig06", 0.958).tolist() == [True, True, False, False]


def test_a_settling_claim_over_an_ensemble_where_too_few_hold_is_not_held():
    """One saved design that settles is not the method: 3 of 12 settle, the prefilter saves 9."""
    saved = pd.Series(dict(status="ok", settling_time_s=0.9, settling_x_s=0.5, settling_y_s=0.9,
                           settling_theta_s=0.2, t_end_s=6.0))
    c = rp.ensemble_claim(_table([0.9] * 3 + [np.inf] * 9, [0.9] * 9 + [np.inf] * 3), "Fig. 6", 0.91, 0.05, saved)
    assert c.verdict.verdict == vd.NOT and "3 of 12" in c.verdict.rule
    c = rp.ensemble_claim(_table([0.9] * 3 + [np.inf] * 9, [0.9] * 11 + [np.inf]), "Fig. 6", 0.91, 0.05, saved)
    assert c.verdict.verdict == vd.ONLY and "prefilter" in c.verdict.change
    c = rp.ensemble_claim(_table([0.9] * 12, [np.inf] * 12), "Fig. 6", 0.91, 0.05, saved)
    assert c.verdict.verdict == vd.HELD


def test_the_headline_design_is_the_lowest_rp_mu_among_certified_designs():
    t = _table([np.inf, 0.9, 0.9], [0.9] * 3, rp_mu=[1.0, 1.1, 1.2])
    assert en.headline(t)["name"] == "d0"            # whatever MuJoCo says of it
    t.loc[0, "certified"] = False
    assert en.headline(t)["name"] == "d1"
    t["certified"] = False
    with pytest.raises(ValueError, match="certified"):
        en.headline(t)


def test_perturbed_plant_is_a_seeded_relative_change():
    P = ct.ss([[-1.0, 2.0], [0.0, -3.0]], [[1.0], [0.5]], [[1.0, 0.0]], [[0.0]])
    a, b = en.perturbed(P, 1e-12, 1), en.perturbed(P, 1e-12, 1)
    assert np.array_equal(a.A, b.A) and not np.array_equal(a.A, en.perturbed(P, 1e-12, 2).A)
    rel = np.abs(a.A - P.A)[P.A != 0] / np.abs(P.A[P.A != 0])
    assert 0 < rel.max() < 1e-10 and np.all(a.A[P.A == 0] == 0)


def test_prefilter_rule_meets_its_overshoot_limit_on_the_saved_design():
    """The design-time rule on K_2d: the chosen ramp keeps the nominal linear loop's overshoot
    within the limit, and the step before it in the list does not (or it is the first)."""
    from dexlib import sim
    from dexlib.model import lft
    from dexlib.paths import MODELS
    from dexlib.robust import load_controller
    plant = lft.load_plant(MODELS / "controllers" / "plant_2d.npz")
    K = load_controller(MODELS / "controllers" / "K_2d.npz")["K"]
    step = np.asarray(sim.Scenario().goal) - np.asarray(sim.Scenario().start)
    T = en.prefilter_ramp(plant, K, step)
    assert en.linear_overshoot(plant, K, step, T) <= en.PREFILTER_OVERSHOOT
    i = en.PREFILTER_T.index(T)
    assert i == 0 or en.linear_overshoot(plant, K, step, en.PREFILTER_T[i - 1]) > en.PREFILTER_OVERSHOOT
    # the paper's step itself overshoots by far more (59% in x)
    assert max(en.linear_metrics(plant, K, step)[f"linear overshoot {p} [%]"] for p in ("x", "y")) > 40


def test_file_stem():
    assert en.file_stem("P x (1 + 1e-12 n), seed 1") == "P_x_1_1e_12_n_seed_1"


def test_rerun_table_agrees_with_the_comparison_runs(tmp_path):
    """The ensemble's per-channel Psi run of a saved design is the comparison's run of the same
    design (K_2d, dual_stage+psi at Fig. 6's case in settling_times.csv): two runners, one
    answer; and the table is written where it is told, nowhere else."""
    from dexlib.experiments import comparison
    from dexlib.paths import DATA, MODELS
    out = tmp_path / "psi.csv"
    t = en.rerun_table(pd.DataFrame({"name": ["K_2d"]}), MODELS / "controllers", out, en.PSI_RUNS)
    st = pd.read_csv(DATA / "settling_times.csv").set_index("run_id")
    ref = st.loc[comparison.scenario("dual_stage+psi", 0.8, 1.5).run_id]
    assert t.loc[0, "fig06+psi status"] == ref["status"] == "ok"
    assert t.loc[0, "fig06+psi settling_s"] == pytest.approx(ref["settling_time_s"], abs=1e-9)
    assert pd.read_csv(out).equals(t)


def test_blas_threads_sets_the_environment_a_spawned_process_reads_and_restores_it(monkeypatch):
    monkeypatch.setenv("OMP_NUM_THREADS", "7")
    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    with en._blas_threads(1):
        assert os.environ["OMP_NUM_THREADS"] == os.environ["OPENBLAS_NUM_THREADS"] == "1"
    assert os.environ["OMP_NUM_THREADS"] == "7" and "OPENBLAS_NUM_THREADS" not in os.environ
    with en._blas_threads(0):                      # 0: the pipeline's own, untouched
        assert os.environ["OMP_NUM_THREADS"] == "7"


def test_every_ensemble_names_its_thread_count_member():
    # the BLAS thread count is one of the roundings that move D-K here; each ensemble has it
    for settings in (en.PLANAR, en.THREE_D):
        assert any(s.blas_threads == 1 for s in settings)
        assert len({s.name for s in settings}) == len(settings)
