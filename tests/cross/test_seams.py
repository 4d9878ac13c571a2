"""The seams of the simulation (issue 17): the controller registry, the loop's stages, the
true-world fields of a scenario and the grid over any of them."""
import dataclasses

import numpy as np
import pandas as pd
import pytest

from dexlib import sim
from dexlib.control import DualStage, registry
from dexlib.experiments import comparison
from dexlib.paths import DATA, MODELS


@pytest.mark.parametrize("run_id", ["dual_stage_m-20_I+50_b7390164",
                                    "mic_retuned_m+0_I+0_tuned_wrench5.5s_ef579231"])
def test_saved_runs_reproduce_to_the_csv_digits(run_id):
    """The staged loop (sensing, control, actuation, recorder, watchdog) gives the numbers of
    the saved runs, written as they were (``%.7g``), for every column."""
    sc = next(s for s in comparison.case_scenarios(["dual_stage"]) + comparison.disturbance_scenarios(["mic_retuned"])
              if s.run_id == run_id)
    r = sim.run(sc)
    saved = pd.read_csv(DATA / "runs" / f"{run_id}.csv")
    fresh = pd.read_csv(pd.io.common.StringIO(r.df.to_csv(index=False, float_format="%.7g")))
    assert list(fresh.columns) == list(saved.columns)
    pd.testing.assert_frame_equal(fresh, saved, check_exact=True)


class _Recording(DualStage):
    """The dual-stage controller, keeping every measurement it is handed."""

    seen: list = []

    def step(self, t, meas, terms):
        type(self).seen.append(meas.x_o.copy())
        return super().step(t, meas, terms)


@pytest.fixture
def recording():
    registry.register("recording_test", lambda b: _Recording(b.design(), b.reference, b.dt),
                      family="dual_stage", label="recording (test)", paper=False)
    _Recording.seen = []
    yield _Recording
    registry.unregister("recording_test")


def test_registry_is_the_only_list_of_controllers(recording):
    """A controller registered here is accepted by Scenario, built by sim.run, and shows up in a
    grid and in its table, with no other edit."""
    assert "recording_test" in sim.controller_names()
    scs = sim.grid(sim.Scenario(duration=0.02), {"controller": ["dual_stage", "recording_test"],
                                                 "mass_scale": [0.8, 1.2]})
    assert [s.controller for s in scs] == ["dual_stage"] * 2 + ["recording_test"] * 2
    assert len({s.run_id for s in scs}) == 4 and all(s.run_id.startswith(s.controller) for s in scs)
    rows = comparison.run_many(scs, save_runs=False, progress=False)
    assert len(recording.seen) == 2 * 11          # 11 steps of 0.02 s, two runs
    from dexlib.experiments import atlas
    tab = atlas.share_table(rows, boxes={"all": (0.0, 10.0, 0.0, 10.0)})
    assert "recording_test" in tab.index


def test_measurement_delay_is_whole_control_steps(recording):
    """With ``delay`` = 3 the controller sees at step k the pose of step k - 3 (the start before)."""
    r = sim.run(dataclasses.replace(sim.Scenario("recording_test", duration=0.05), delay=3))
    seen = np.array(recording.seen)
    true = r.df[list(sim.POSE_2D)].to_numpy()
    assert len(seen) == len(true) == 26
    np.testing.assert_array_equal(seen[3:], true[:-3])
    np.testing.assert_array_equal(seen[:3], np.repeat(true[:1], 3, axis=0))


def test_true_friction_lives_only_in_mujoco():
    from dexlib.control.forceopt import MU_DESIGN
    from dexlib.model import hand
    h = hand.load(MODELS / "planar_hand.xml")
    sim.set_true_friction(h, 0.3)
    obj = set(h.object_geoms)
    rows = [i for i in range(h.model.npair) if h.model.pair_geom1[i] in obj or h.model.pair_geom2[i] in obj]
    assert len(rows) == 3 and np.all(h.model.pair_friction[rows, :2] == 0.3)
    assert MU_DESIGN == 0.5774
    # holding needs |f_t| / f_n = 0.49 (models/planar_hand.xml): at mu = 0.3 the tips slide
    held = sim.run(sim.Scenario(duration=0.3, mass_scale=1.0, moi_scale=1.0, goal=sim.Scenario().start))
    slid = sim.run(sim.Scenario(duration=0.3, mass_scale=1.0, moi_scale=1.0, goal=sim.Scenario().start,
                                friction=0.3))
    assert held.status == "ok" and held.df["slip_1"].iloc[-1] < 1e-4
    assert slid.status == "dropped" or slid.df["slip_1"].iloc[-1] > 10 * max(held.df["slip_1"].iloc[-1], 1e-6)


def test_grid_over_any_field_with_no_other_edit():
    """``tag`` and ``seed`` are used by no atlas axis: a grid over them still gives distinct,
    readable ids, and the table reads its axes from the data."""
    scs = sim.grid(sim.Scenario(duration=0.01), {"seed": [1, 2], "tag": ["a", "b"], "delay": [0, 2]})
    assert len(scs) == 8 and len({s.run_id for s in scs}) == 8
    assert all(f"_{s.tag}" in s.run_id for s in scs)
    assert all(("_delay2" in s.run_id) == (s.delay == 2) for s in scs)
    rows = pd.DataFrame({"seed": [s.seed for s in scs], "delay": [s.delay for s in scs], "v": range(8)})
    from dexlib.experiments import atlas
    t = atlas.pivot(rows, "seed", "delay", "v")
    assert list(t.index) == [1, 2] and list(t.columns) == [0, 2]
    with pytest.raises(ValueError, match="not a field of Scenario"):
        sim.grid(sim.Scenario(), {"mass": [1.0]})


def test_ids_saved_before_the_new_fields_name_the_same_runs():
    """The later fields (friction, delay) at their defaults change no id: the saved files keep
    their names; set, they change it."""
    assert sim.Scenario("dual_stage", 0.8, 1.5).run_id == "dual_stage_m-20_I+50_b7390164"
    a = sim.Scenario(friction=0.7)
    assert a.run_id.startswith("dual_stage_m-20_I+50_mu0.7_") and a.digest() != sim.Scenario().digest()
    with pytest.raises(ValueError, match="friction must be positive"):
        sim.Scenario(friction=0.0)
    with pytest.raises(ValueError, match="delay must be a non-negative integer"):
        sim.Scenario(delay=1.5)
    with pytest.raises(ValueError, match="unknown controller|must be one of"):
        sim.Scenario("nope")


def test_a_temporary_controller_is_gone_after_its_block():
    factory = lambda b: DualStage(b.design(), b.reference, b.dt)     # noqa: E731
    with registry.temporary("probe_test", factory, family="dual_stage", label="probe") as spec:
        assert spec.name in registry.names()
        with pytest.raises(ValueError, match="already registered"):
            with registry.temporary("probe_test", factory, family="dual_stage", label="again"):
                pass
        assert registry.get("probe_test").label == "probe"           # the refusal replaced nothing
    assert "probe_test" not in registry.names()
    with pytest.raises(ValueError, match="already registered"):
        with registry.temporary("dual_stage", factory, family="dual_stage", label="x"):
            pass
    assert registry.get("dual_stage").label == "dual-stage"


def test_register_takes_specs_fields_and_refuses_a_wrong_one_by_name():
    factory = lambda b: DualStage(b.design(), b.reference, b.dt)     # noqa: E731
    with pytest.raises(TypeError, match=r"register\('probe_test'\): unexpected keyword argument 'famly'; "
                                         r"missing family \(the fields of Spec are: family, label,"):
        registry.register("probe_test", factory, famly="dual_stage", label="probe")
    with pytest.raises(TypeError, match=r"register\('probe_test'\): missing label \("):
        registry.register("probe_test", factory, family="dual_stage")
    assert "probe_test" not in registry.names()
    with registry.temporary("probe_test", factory, family="dual_stage", label="probe", gain_groups=2.0,
                            paper=0) as spec:
        assert (spec.gain_groups, spec.paper) == (2, False) and type(spec.gain_groups) is int


def test_soft_contact_fields_reach_mujoco():
    """impratio and the contact time constant are the true world's: a softer friction
    (impratio 1) creeps more than a stiffer one (100) on the same hold; a time constant MuJoCo
    would clamp is refused by name."""
    hold = dict(goal=tuple(sim.Scenario().start), duration=0.4, mass_scale=1.0, moi_scale=1.0)
    soft, stiff = (sim.run(sim.Scenario(impratio=ir, **hold)) for ir in (1.0, 100.0))
    slip = lambda r: r.df.filter(like="slip_").iloc[-1].max()      # noqa: E731
    assert soft.status == stiff.status == "ok"
    assert slip(soft) > 3 * slip(stiff)
    assert sim.Scenario(impratio=1.0).run_id != sim.Scenario().run_id
    with pytest.raises(ValueError, match="two time steps"):
        sim.run(sim.Scenario(contact_timeconst=0.001, duration=0.01))
