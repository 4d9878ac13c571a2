"""Closed loop in MuJoCo: a run that must settle, a long hold, and runs that must fail cleanly."""
import numpy as np
import pytest

from dexlib import sim
from dexlib.sim import metrics, sensing


@pytest.fixture(scope="module")
def paper_run():
    return sim.run(sim.Scenario("dual_stage", 0.8, 1.5, duration=2.5))


def test_per_channel_weighting_unbinds_theta(paper_run):
    """With QP (19) as printed theta binds (its moment residual is given up under saturation);
    with the per-channel weighting theta settles well before y."""
    m_paper = metrics.run_metrics(paper_run.df, sim.POSE_2D, paper_run.scenario.start, paper_run.scenario.goal)
    r = sim.run(sim.Scenario("dual_stage", 0.8, 1.5, duration=2.5, qp_weight="per_channel"))
    m = metrics.run_metrics(r.df, sim.POSE_2D, r.scenario.start, r.scenario.goal)
    assert m_paper["settling_theta_s"] > m_paper["settling_y_s"]
    assert m["settling_theta_s"] < 0.5 * m["settling_y_s"]
    assert m["settling_time_s"] < m_paper["settling_time_s"]


def test_dual_stage_settles_without_slip(paper_run):
    r = paper_run
    assert r.status == "ok"
    m = metrics.run_metrics(r.df, sim.POSE_2D, r.scenario.start, r.scenario.goal)
    assert m["settling_time_s"] < 1.3
    assert all(abs(m[f"sse_{p}"]) < 1e-4 for p in ("x", "y")) and abs(m["sse_theta"]) < 1e-3
    assert m["slip_max_m"] < 2e-3
    assert m["cone_max"] < 1.0            # inside the true friction cone (mu = 1)
    assert m["qp_not_optimal"] == 0


def test_desired_force_converges_to_true_gravity(paper_run):
    """Fig. 6b: F_y -> the true composite gravity, although the controller's object is 25%
    heavier than the true one (nominal 0.5 kg, true 0.4 kg)."""
    df = paper_run.df
    gap = abs(df["F_y"].iloc[-1] - df["N_true_y"].iloc[-1])
    nominal_gap = 0.1 * 9.81
    assert gap < 0.01 * nominal_gap


def test_ten_second_hold():
    """The nominal object held for 10 s in closed loop (no joint springs): drift < 0.5 mm."""
    start = sim.Scenario().start
    r = sim.run(sim.Scenario("dual_stage", 1.0, 1.0, goal=start, duration=10.0))
    assert r.status == "ok"
    assert metrics.max_drift(r.df, ("x", "y"), start) < 5e-4


def test_heavy_object_fails_cleanly():
    """An object 3x heavier than nominal is lost; the run ends with a status and keeps its
    data up to that point."""
    r = sim.run(sim.Scenario("dual_stage", 3.0, 1.0, duration=2.0))
    assert r.status in ("dropped", "hit_palm", "saturated")
    assert 0 < len(r.df) < 1000
    assert np.all(np.isfinite(r.df[["x", "y", "theta"]].to_numpy()))
    row = sim.summarize(r)
    assert row["status"] == r.status and row["settling_time_s"] == np.inf


def test_true_object_lives_only_in_the_simulation():
    """The controller's N_bar is the nominal one (the keyframe's composite gravity, 0.5 kg);
    the simulated object is 40% lighter, which the logged true gravity shows."""
    from dexlib.model import hand
    from dexlib.model.dynamics import composite_dynamics
    h = hand.load(hand.PLANAR_HAND)
    N_nom = composite_dynamics(h, h.reset()).N
    r = sim.run(sim.Scenario("mic", 0.6, 1.5, duration=0.01))
    assert r.df["N_true_y"].iloc[0] == pytest.approx(N_nom[1] - 0.2 * 9.81, rel=1e-6)
    assert h.model.body_mass[h.object_body] == 0.5


def test_same_scenario_same_numbers():
    a = sim.run(sim.Scenario("dual_stage", 0.8, 1.5, noise=(1e-4, 1e-3), seed=3, duration=0.3))
    b = sim.run(sim.Scenario("dual_stage", 0.8, 1.5, noise=(1e-4, 1e-3), seed=3, duration=0.3))
    assert a.df.drop(columns="qp_status").equals(b.df.drop(columns="qp_status"))


def test_dual_stage_gets_no_velocity(monkeypatch):
    """The paper's claim, enforced: the simulation hands the dual-stage controller no object
    velocity (Measurement.xd_o is None), and the baselines get it."""
    from dexlib.control import MIC, DualStage
    seen = {}
    for cls in (DualStage, MIC):
        orig = cls.step

        def spy(self, t, meas, terms, orig=orig, cls=cls):
            seen.setdefault(cls.__name__, set()).add(meas.xd_o is None)
            return orig(self, t, meas, terms)
        monkeypatch.setattr(cls, "step", spy)
    sim.run(sim.Scenario("dual_stage", duration=0.02))
    sim.run(sim.Scenario("mic", duration=0.02))
    assert seen == {"DualStage": {True}, "MIC": {False}}


def test_one_contact_table_a_step_reads_what_each_reader_reads_alone():
    """The loop reads MuJoCo's contact arrays once a step and shares them; each reader given
    that table returns exactly what it returns reading the arrays itself (3D hand: more
    contacts, and a frame with two tangents)."""
    import mujoco

    from dexlib.model import hand as hand_mod
    for path in (hand_mod.PLANAR_HAND, hand_mod.HAND_3D):
        h = hand_mod.load(path)
        d = h.reset()
        for _ in range(20):
            mujoco.mj_step(h.model, d)
        tab = hand_mod.contact_table(d)
        a, b = h.contacts(d), h.contacts(d, table=tab)
        assert [(c.finger, c.index, c.dist) for c in a] == [(c.finger, c.index, c.dist) for c in b]
        assert all(np.array_equal(x.pos, y.pos) and np.array_equal(x.frame, y.frame) for x, y in zip(a, b))
        forces = sim.object_contact_forces(h, d, tab)
        assert forces == sim.object_contact_forces(h, d) and len(forces) >= len(a)
        for w, v in zip(sim.object_wrench(h, d), sim.object_wrench(h, d, forces, tab)):
            assert np.array_equal(w, v) and np.any(w != 0)
        s1, s2 = np.zeros(len(h.fingers)), np.zeros(len(h.fingers))
        r1 = sim.contact_readings(h, d, a, s1, 0.002)
        r2 = sim.contact_readings(h, d, b, s2, 0.002, forces)
        assert all(np.array_equal(u, v) for u, v in zip(r1 + (s1,), r2 + (s2,))) and np.all(r1[0] > 0)
        palm = mujoco.mj_name2id(h.model, mujoco.mjtObj.mjOBJ_GEOM, "palm")
        assert sensing._palm_contact(h, d, palm) == sensing._palm_contact(h, d, palm, tab)
