"""Issue 16: the same answer on a slow machine, no silent wrong result, named errors.

Every probe of the issue is a test here: each of them gave a wrong answer, a bare numpy /
SLICOT exception or a hang on the code before this change."""
import time

import control as ct
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from known_margins import CASES

from dexlib import sim
from dexlib.control import forceopt
from dexlib.model import reference
from dexlib.paths import MODELS
from dexlib.robust import budget, dksyn, hinfsyn, mussv, robstab
from dexlib.robust.budget import ComputationTimeout
from dexlib.robust.certify import certified_upper
from dexlib.robust.hinf import AssumptionError


# -- budgets in work, not seconds ---------------------------------------------------------
def _fingerprint(r):
    return (r.lower, r.upper, r.certified, r.intervals, r.boxes, r.critical_frequency,
            None if r.delta is None else r.delta.tobytes())


@pytest.mark.parametrize("name", ["resonance", "repeated"])
def test_robstab_same_answer_on_a_ten_times_slower_clock(name, monkeypatch):
    """A machine ten times slower (the clock faked to run 10x fast) gives the bit-identical
    bracket, intervals and boxes: no result depends on wall time."""
    M, blk, _ = CASES[name]()
    idle = robstab(M, blk, timeout=600)
    real, t0 = time.perf_counter, time.perf_counter()
    # every clock the code could read: the guard's and the standard library's
    monkeypatch.setattr(time, "perf_counter", lambda: t0 + 10 * (real() - t0))
    monkeypatch.setattr(time, "monotonic", lambda: t0 + 10 * (real() - t0))
    monkeypatch.setattr(time, "time", lambda: t0 + 10 * (real() - t0))
    slow = robstab(M, blk, timeout=600)
    monkeypatch.undo()
    assert _fingerprint(slow) == _fingerprint(idle)


def test_hang_guard_raises_instead_of_weakening():
    """A hang guard that runs out raises a named TimeoutError, never returns a weaker
    answer; and it is honoured within 10% of its limit."""
    # the saved 3D design's loop: too many states for the guardians, so the cover and the
    # branch and bound run (18-30 s on 2 cores, against a limit of 2 s)
    from dexlib.paths import MODELS
    from dexlib.robust import load_controller
    from dexlib.synthesis.design import uncertainty_loop
    f = load_controller(MODELS / "controllers" / "K_3d.npz")
    M = uncertainty_loop(f["P"], f["K"], {k: f[k] for k in ("nw", "nd", "nu", "nz", "ne", "ny")})
    blk = f["blk"]
    limit = 2.0
    t0 = time.perf_counter()
    with pytest.raises(ComputationTimeout, match="robstab did not finish within its 2 s"):
        robstab(M, blk, timeout=limit)
    assert time.perf_counter() - t0 <= 1.1 * limit + 0.2


def test_hang_guard_on_a_fake_clock_is_deterministic(monkeypatch):
    """With a clock that advances 1 s per reading, a 3 s guard stops the cover after the same
    number of readings every time, whatever the machine: the guard is read at fixed points
    of the work."""
    M, blk, _ = CASES["resonance"]()
    used = []
    for _ in range(2):
        ticks = iter(range(10 ** 9))
        monkeypatch.setattr(budget, "clock", lambda: float(next(ticks)))
        with pytest.raises(ComputationTimeout):
            certified_upper(M, blk, beta0=0.5, timeout=3)
        used.append(next(ticks))
    assert used[0] == used[1]


def test_deadline_refuses_a_nonpositive_limit():
    with pytest.raises(ValueError, match="timeout must be a positive number"):
        budget.Deadline(0, "x")


# -- run ids ---------------------------------------------------------------------------------
_floats = st.sampled_from([0.5, 0.8, 0.8 + 1e-9, 1.0, 1.5, 1.004, 1.005])
_scenarios = st.builds(
    sim.Scenario,
    controller=st.sampled_from(["dual_stage", "dob", "mic"]),
    mass_scale=_floats, moi_scale=_floats,
    noise=st.sampled_from([(0.0, 0.0), (1e-4, 0.0017), (3e-3, 0.05), (0, 0)]),
    seed=st.integers(0, 2),
    duration=st.sampled_from([6.0, 3.0, 6]),
    ramp=st.sampled_from([0.0, 0.5]),
    qp_weight=st.sampled_from(["per_channel", "paper"]),
    goal=st.sampled_from([tuple(reference.PLANAR_GOAL), (0.150, -0.010, 0.0), (0.149, -0.010, 0.0873)]),
    tag=st.sampled_from(["", "a"]))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_scenarios, _scenarios)
def test_run_ids_equal_exactly_when_scenarios_are(a, b):
    assert (a.run_id == b.run_id) == (a == b)


def test_run_ids_of_the_issue_differ():
    """Noise level and small mass changes were left out of the id: the cache then handed
    back another run's result."""
    assert sim.Scenario(noise=(1e-4, 0.0017)).run_id != sim.Scenario(noise=(3e-3, 0.05)).run_id
    assert sim.Scenario(mass_scale=0.8).run_id != sim.Scenario(mass_scale=0.804).run_id
    assert sim.Scenario(goal=(0.15, -0.01, 0.0)).run_id != sim.Scenario().run_id
    assert sim.Scenario(noise=(0, 0)).run_id == sim.Scenario(noise=(0.0, 0.0)).run_id


# -- no silent wrong result ----------------------------------------------------------------
def test_static_M_margin_is_two():
    """M = 0.5 I, two real scalars: det(I - M Delta) = 0 first at |delta| = 2 (a 0x0 state
    matrix was read as an ill-posed loop: 0 <= k <= 0, certified)."""
    r = robstab(ct.ss([], [], [], 0.5 * np.eye(2)), [[-1, 0], [-1, 0]])
    assert r.certified
    assert r.lower <= 2.0 <= r.upper * (1 + 1e-8)
    assert r.upper == pytest.approx(2.0, rel=1e-6) and r.lower >= 1.95


def test_no_coupling_has_no_finite_destabilizing_delta():
    M = ct.ss([[-1.0]], [[0.0]], [[0.0]], [[0.0]])
    r = robstab(M, [[-1, 0]])
    assert r.upper == np.inf and r.certified and r.lower > 1e6


def _qp(n_x=3):
    G = np.array([[1.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 1.0], [0.02, 0.01, 0.02, -0.01]])
    J = np.array([[0.1, 0.05], [0.0, 0.1], [0.0, 0.0], [0.0, 0.0]])
    J = np.hstack([np.vstack([J[:2], np.zeros((2, 2))]), np.vstack([np.zeros((2, 2)), J[:2]])])
    return np.array([0.0, 2.0, 0.0]), G, J


@pytest.mark.parametrize("which", ["F", "G", "J_h", "f_prev"])
def test_qp_refuses_nonfinite_input(which):
    F, G, J = _qp()
    args = dict(F=F, G=G, J_h=J, f_prev=np.zeros(4))
    args[which] = np.array(args[which], float)
    args[which].flat[0] = np.nan
    with pytest.raises(ValueError, match=f"{which} must be finite"):
        forceopt.solve(**args)


def test_qp_refuses_a_nan_torque_limit():
    F, G, J = _qp()
    with pytest.raises(ValueError, match="torque limits must be numbers"):
        forceopt.solve(F, G, J, settings=forceopt.QPSettings(tau_max=np.nan))


_fl = st.one_of(st.floats(-1e3, 1e3, allow_nan=False), st.sampled_from([np.nan, np.inf, -np.inf, 0.0]))


@settings(max_examples=200, deadline=None)
@given(st.lists(_fl, min_size=3, max_size=3), st.lists(_fl, min_size=4, max_size=4),
       st.floats(-2, 2), st.floats(0.0, 1.0))
def test_qp_fuzz_named_error_or_finite_answer(F, f_prev, gscale, tau):
    """Any input: a named ValueError, or a finite f, never 'optimal' with NaN."""
    _, G, J = _qp()
    try:
        r = forceopt.solve(np.array(F), G * (1 + gscale), J, np.array(f_prev), forceopt.QPSettings(tau_min=-tau, tau_max=tau))
    except ValueError as e:
        assert "must" in str(e)
        return
    if r.status == "optimal":
        assert np.all(np.isfinite(r.f)) and np.all(np.isfinite(r.tau))


def test_mussv_refuses_an_unstable_system_unless_pointwise():
    G = ct.ss(ct.tf([1.0], [1.0, -1.0]))
    with pytest.raises(ValueError, match="unstable"):
        mussv(G, [[1, 0]])
    r = mussv(G, [[1, 0]], np.array([0.0, 1.0]), pointwise=True)
    assert r.upper[0] == pytest.approx(1.0, rel=1e-6)     # |1 / (j0 - 1)| = 1


@pytest.mark.parametrize("omega, match", [(np.array([]), "non-empty"), (np.array([np.nan]), "finite"),
                                          (np.array([-1.0]), ">= 0")])
def test_mussv_refuses_a_bad_grid(omega, match):
    with pytest.raises(ValueError, match=match):
        mussv(ct.ss(ct.tf([1.0], [1.0, 1.0])), [[1, 0]], omega)


def test_mussv_refuses_nan():
    with pytest.raises(ValueError, match="must be finite"):
        mussv(np.array([[np.nan]]), [[1, 0]])


@pytest.mark.parametrize("Ms", ["tf", "dss"])
def test_discrete_time_systems_are_refused_not_misread(Ms):
    """A discrete system's margin lives on the unit circle; a continuous-time answer is
    wrong (0.30 'certified' where the true margin is 0.7), so it is refused by name."""
    G = ct.tf(1, [1, 0.3], dt=0.1) if Ms == "tf" else ct.ss(ct.tf(1, [1, -0.5], dt=0.1))
    for call in (lambda: robstab(G, [[1, 0]]), lambda: mussv(G, [[1, 0]])):
        with pytest.raises(ValueError, match="discrete-time"):
            call()


def test_transfer_functions_are_accepted():
    r = robstab(ct.tf([1.0], [1.0, 1.0]), [[1, 0]])
    assert r.lower <= 1.0 <= r.upper * (1 + 1e-6)


def _plant():
    """x' = -x + w + u, z = [x; 0.1 u], y = x + w (a standard two-block problem)."""
    return ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]], [[0.0, 0.0], [0.0, 0.1], [1.0, 0.0]])


@pytest.mark.parametrize("kw, match", [(dict(ncon=0), "ncon must be an integer >= 1"),
                                       (dict(gamma0=-1.0), "gamma0 must be a positive number"),
                                       (dict(gamma0=np.nan), "gamma0 must be a positive number")])
def test_hinfsyn_named_errors(kw, match):
    args = dict(nmeas=1, ncon=1) | kw
    with pytest.raises(ValueError, match=match):
        hinfsyn(_plant(), **args)


def test_hinfsyn_refuses_a_static_plant():
    with pytest.raises(ValueError, match="static"):
        hinfsyn(ct.ss([], [], [], np.eye(3)), 1, 1)


def test_hinfsyn_unchecked_with_D12_zero_fails_fast():
    """check=False used to hand SB10AD a plant it cannot take, and retried for minutes."""
    P = _plant()
    P = ct.ss(P.A, P.B, P.C, np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]]))
    t0 = time.perf_counter()
    with pytest.raises(AssumptionError, match="D12"):
        hinfsyn(P, 1, 1, check=False)
    assert time.perf_counter() - t0 < 5


def test_hinfsyn_has_one_guard_for_all_its_calls(monkeypatch):
    """Every SB10AD attempt draws on the same guard: two calls that each take 0.4 s exceed
    a 0.6 s guard together."""
    import slycot

    def slow(*a, **k):
        time.sleep(0.4)
        raise ValueError("not admissible")   # makes hinfsyn retry at a larger gamma
    monkeypatch.setattr(slycot, "sb10ad", slow)
    with pytest.raises(ComputationTimeout):
        hinfsyn(_plant(), 1, 1, timeout=0.6)


def test_dksyn_refuses_an_ambiguous_blk():
    """A performance block of the wrong size reads as an uncertainty block and silently
    re-partitions P: refused unless perf_block says which reading is meant."""
    from dexlib.robust.examples import distillation_column
    P = distillation_column()     # w 2, d 2, u 2 / z 2, e 4, y 2
    with pytest.raises(ValueError, match="ambiguous"):
        dksyn(P, 2, 2, [[1, 1], [1, 2]], max_iter=1, progress=False, verbose=False)
    with pytest.raises(ValueError, match="not P's performance block"):
        dksyn(P, 2, 2, [[1, 1], [1, 1], [2, 3]], perf_block=True, max_iter=1, progress=False, verbose=False)


@pytest.mark.parametrize("kw, match", [(dict(max_iter=-1), "max_iter"), (dict(window=0), "window"),
                                       (dict(tol=np.nan), "tol")])
def test_dksyn_named_errors(kw, match):
    from dexlib.robust.examples import distillation_column
    with pytest.raises(ValueError, match=match):
        dksyn(distillation_column(), 2, 2, [[1, 1], [1, 1]], progress=False, verbose=False, **kw)


# -- scenarios -------------------------------------------------------------------------------
@pytest.mark.parametrize("kw, match", [
    (dict(mass_scale=np.inf), "mass_scale must be a finite number"),
    (dict(mass_scale=0.0), "mass_scale must be positive"),
    (dict(duration=-1), "duration must be positive"),
    (dict(duration=np.nan), "duration must be a finite number"),
    (dict(noise=(1e-3,)), "noise must be 2 finite numbers"),
    (dict(noise=(-1e-3, 0.0)), "non-negative"),
    (dict(goal=(0.15, -0.01)), "as many values as Scenario.start"),
    (dict(ramp=-0.5), "ramp"),
    (dict(seed=1.5), "seed"),
    (dict(qp_weight="uniform"), "qp_weight must be one of"),
])
def test_scenario_named_errors(kw, match):
    with pytest.raises(ValueError, match=match):
        sim.Scenario(**kw)


@settings(max_examples=150, deadline=None)
@given(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-5, 5), st.text(max_size=3),
                 st.none(), st.lists(st.floats(), max_size=3)))
def test_scenario_fuzz_named_error_or_valid(v):
    for field in ("mass_scale", "duration", "ramp", "noise", "goal"):
        try:
            sc = sim.Scenario(**{field: v})
        except ValueError as e:
            assert f"Scenario.{field}" in str(e)
            continue
        assert np.all(np.isfinite(np.r_[sc.mass_scale, sc.duration, sc.ramp, sc.noise, sc.goal]))


@pytest.mark.parametrize("kw, match", [
    (dict(duration=0.001), "at least one control step"),
    (dict(goal=(1.15, -0.01, 0.087)), "farther than DROP_DISTANCE"),
    (dict(model="hand3d.xml"), "has the 6 pose coordinates"),
])
def test_run_refuses_before_simulating(kw, match):
    with pytest.raises(ValueError, match=match):
        sim.run(sim.Scenario(**kw))


def test_run_refuses_an_unreachable_goal():
    with pytest.raises(ValueError, match="out of the hand's reach"):
        sim.run(sim.Scenario(goal=(0.139, 0.30, 0.0), ramp=1.0))


def test_failed_qp_logs_the_torque_actually_applied(monkeypatch):
    """After the QP fails, the last good torques stay on the motors, and the log shows them
    (it used to log the failed solution, 3.6e21 N m, as the command)."""
    real = forceopt.ForceOptimizer.solve_checked_inputs      # the control loop's path
    count = {"n": 0}

    def failing(self, F, G, J_h, f_prev):
        count["n"] += 1
        f, tau, status = real(self, F, G, J_h, f_prev)
        if count["n"] > 20:
            f, tau, status = f * 1e22, tau * 1e22, "iteration_limit"
        return f, tau, status
    monkeypatch.setattr(forceopt.ForceOptimizer, "solve_checked_inputs", failing)
    r = sim.run(sim.Scenario(duration=0.2))
    assert r.status == "qp_failed"
    tau = r.df[[c for c in r.df.columns if c.startswith("tau_")]].to_numpy()
    assert np.abs(tau).max() <= 0.5 + 1e-9
    np.testing.assert_array_equal(tau[-1], tau[19])     # held since the last optimal solve


def test_summarize_reads_the_pose_from_the_run(tmp_path):
    """Another planar model file (any name) is summarized by its own columns."""
    xml = tmp_path / "my_planar.xml"
    xml.write_text((MODELS / "planar_hand.xml").read_text())
    r = sim.run(sim.Scenario(model=str(xml), duration=0.02))
    row = sim.summarize(r)
    assert row["status"] == r.status and "theta" in r.df.columns


# -- files -------------------------------------------------------------------------------------
def test_controller_file_missing_a_key(tmp_path):
    from dexlib.robust import load_controller
    f = dict(np.load(MODELS / "controllers" / "K_2d.npz"))
    del f["K_C"]
    np.savez(tmp_path / "broken.npz", **f)
    with pytest.raises(ValueError, match=r"lacks \['K_C'\]"):
        load_controller(tmp_path / "broken.npz")


def test_controller_of_the_other_hand_is_refused():
    from dexlib.control import DualStage, StepReference
    ref = StepReference(reference.PLANAR_START, reference.PLANAR_GOAL, 0.0)
    with pytest.raises(ValueError, match="designed for the other hand"):
        DualStage(MODELS / "controllers" / "K_3d.npz", ref)


def test_hand_with_one_fingertip_is_refused(tmp_path):
    from dexlib.model import hand
    xml = (MODELS / "planar_hand.xml").read_text().replace('<geom name="tip_f2"', '<geom name="pad_f2"')
    xml = xml.replace('geom1="tip_f2"', 'geom1="pad_f2"')
    (tmp_path / "one_tip.xml").write_text(xml)
    with pytest.raises(ValueError, match="fingertip"):
        hand.load(tmp_path / "one_tip.xml")


def test_mussv_peak_is_an_upper_bound_at_every_grid_point():
    """Issue 18, item 2: the LMI refinement at the fast bound's argmax must not discard the
    larger bounds elsewhere.  M = [[b, n], [0, b]] for a repeated complex scalar: mu = |b|
    (textbook: mu of a triangular matrix for a repeated scalar is its spectral radius), while
    the scalar-D bound sees |n|, 100 at w = 0.  The true peak is |b(j1)| = 2.5 at 1 rad/s; the
    old code refined only w = 0 and returned 2.47 there."""
    b = ct.tf([0.5], [1, 0.2, 1])
    n = ct.tf([10.0], [1, 0.1])
    M = ct.ss(ct.tf([[b.num[0][0], n.num[0][0]], [[0], b.num[0][0]]],
                    [[b.den[0][0], n.den[0][0]], [[1], b.den[0][0]]]))
    r = mussv(M, [[2, 0]], np.array([0.0, 0.5, 1.0, 2.0]), lower=False)
    assert r.peak_upper >= 2.5 * (1 - 1e-6)
    assert r.peak_upper == pytest.approx(r.upper.max())
    assert r.peak_omega == 1.0


def test_hinfsyn_unpacks_like_python_control():
    """Issue 18, item 6: ``K, CL, gam, rcond = hinfsyn(...)`` as with ``control.hinfsyn``;
    the closed loop is F_l(P, K) and gam its norm."""
    from dexlib.robust import hinfnorm
    K, CL, gam, rcond = hinfsyn(_plant(), 1, 1)
    assert K.ninputs == 1 and K.noutputs == 1
    assert gam == pytest.approx(hinfnorm(CL)[0], rel=1e-6)
    assert len(rcond) == 4


_entries = st.one_of(st.floats(-10, 10, allow_nan=False), st.sampled_from([np.nan, np.inf, 0.0, 1e6]))


@settings(max_examples=60, deadline=None)
@pytest.mark.slow
@given(st.lists(_entries, min_size=4, max_size=4), st.lists(_entries, min_size=4, max_size=4),
       st.sampled_from([[[1, 0], [1, 0]], [[-1, 0], [-1, 0]], [[2, 0]], [[-2, 0]], [[2, 2]], [[1, 1], [-1, 0]]]),
       st.booleans())
def test_mussv_fuzz_named_error_or_finite_answer(re, im, blk, as_system):
    """Any 2 x 2 matrix (or a first-order system with that D) and structure: a named
    ValueError, or finite bounds with lower <= upper; never a bare numpy exception."""
    M = (np.array(re) + 1j * np.array(im)).reshape(2, 2)
    try:
        if as_system:
            r = mussv(ct.ss(-np.eye(2), np.eye(2), np.eye(2), M.real), blk, np.array([0.0, 1.0]))
        else:
            r = mussv(M.real if any(b[0] < 0 for b in blk) else M, blk)
    except ValueError as e:
        assert "must be" in str(e) or "unstable" in str(e)
        return
    assert np.isfinite(r.peak_upper) and np.isfinite(r.peak_lower)
    assert r.peak_lower <= r.peak_upper * (1 + 1e-6) + 1e-12


def test_named_error_for_a_1d_mussv_input():
    """A 1-D array is not a matrix: named, not an IndexError."""
    with pytest.raises(ValueError, match="2-D matrix"):
        mussv(np.array([1.0, 2.0]), [[1, 1]])
