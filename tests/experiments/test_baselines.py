"""The DOB's two readings of its units (pole analysis against an independent simulation of the
law), the external wrench of a scenario, the disturbance metrics on a signal with a known
answer, and the retuned baselines' gains."""
import numpy as np
import pytest

from dexlib import sim
from dexlib.control import DOB, Measurement, StepReference
from dexlib.control.dob import K1, DOBGains, channel_loop, pole_table
from dexlib.experiments import comparison as cmp
from dexlib.experiments.baselines import PRINTED, gains_of
from dexlib.sim import metrics

M_DIAG = np.array([0.6008, 0.5209, 2.2137e-4])     # M_bar at the grasp (kg, kg, kg m^2)


class _Terms:
    def __init__(self, m):
        self.M, self.N = np.diag(m), np.zeros(len(m))


@pytest.mark.parametrize("units", ["force", "acceleration"])
def test_sampled_channel_loop_is_the_dob_law(units):
    """channel_loop(dt) against DOB.step driving a double integrator held over each step (the
    exact sampled plant), from the same initial error: the same states."""
    m = np.array([0.6, 0.5, 0.3])           # a heavy 'theta', so both readings stay bounded
    dt, n = 0.002, 200
    ref = StepReference(np.zeros(3), np.zeros(3))
    dob = DOB(ref, dt=dt, units=units)
    x, v = np.array([1e-3, -2e-3, 0.01]), np.zeros(3)
    Ad = [channel_loop(m[i], DOBGains().channel(i), units, "printed", dt) for i in range(3)]
    z = [np.array([x[i], v[i], 0.0]) for i in range(3)]
    for k in range(n):
        F = dob.step(k * dt, Measurement(k * dt, x.copy(), None, [], v.copy()), _Terms(m))
        a = F / m
        x, v = x + dt * v + 0.5 * dt ** 2 * a, v + dt * a
        z = [A @ zi for A, zi in zip(Ad, z)]
        for i in range(3):
            assert np.allclose([x[i], v[i], dob.w0[i]], z[i], rtol=1e-9, atol=1e-12)


def test_continuous_loop_is_the_limit_of_the_sampled_one():
    for units in ("force", "acceleration"):
        Ac = channel_loop(0.6, DOBGains([95.0], [95.0], [51000.0, 51000.0]), units)
        dt = 1e-7
        Ad = channel_loop(0.6, DOBGains([95.0], [95.0], [51000.0, 51000.0]), units, dt=dt)
        assert np.allclose((Ad - np.eye(3)) / dt, Ac, rtol=1e-4, atol=1e-2)


def test_printed_dob_on_our_hand_both_readings():
    """As printed (force units) theta is stable in continuous time but its fast pole (near
    -k_1 / M_theta) is beyond what a 2 ms loop can hold; read as accelerations, the printed
    theta observer is unstable even in continuous time; x and y are stable either way."""
    rows = {(r["units"], r["channel"]): r for r in pole_table(M_DIAG)}
    th_f, th_a = rows[("force", "theta")], rows[("acceleration", "theta")]
    assert th_f["stable_continuous"] and not th_f["stable_at_dt"]
    assert th_f["fastest_1_per_s"] < -K1[2] / M_DIAG[2]
    assert not th_a["stable_continuous"]
    for u in ("force", "acceleration"):
        for c in ("x", "y"):
            assert rows[(u, c)]["stable_continuous"] and rows[(u, c)]["stable_at_dt"]


def test_channel_loop_refuses_bad_input():
    with pytest.raises(ValueError, match="units"):
        channel_loop(0.5, DOBGains([1.0], [1.0], [1.0, 1.0]), units="newton")
    with pytest.raises(ValueError, match="positive"):
        channel_loop(0.0, DOBGains([1.0], [1.0], [1.0, 1.0]))


def test_recovery_time_known_answer():
    t = np.arange(0.0, 3.0, 0.002)
    A, tau, band, t0 = 2e-3, 0.2, 1e-4, 0.5
    y = np.where(t < t0, 0.0, A * np.exp(-(t - t0) / tau))
    exact = tau * np.log(A / band)
    assert metrics.recovery_time(t, y, 0.0, t0, band) == pytest.approx(exact, abs=0.0021)
    assert metrics.recovery_time(t, np.full_like(t, 1.0), 0.0, t0, band) == np.inf
    assert metrics.recovery_time(t, np.zeros_like(t), 0.0, t0, band) == 0.0
    import pandas as pd
    df = pd.DataFrame(dict(t=t, x=y, y=-y, theta=0 * y))
    out = metrics.disturbance_metrics(df, ("x", "y", "theta"), (0, 0, 0), metrics.Disturbance(t0, t0),
                                      (band, band, band))
    assert out["peak_dev_x"] == pytest.approx(A) and out["peak_dev_y"] == pytest.approx(A)
    assert out["recovery_s"] == pytest.approx(exact, abs=0.0021) and out["recovery_theta_s"] == 0.0


def test_wrench_acts_only_when_and_how_it_should():
    """Bit-identical to the undisturbed run before t_0; pushed down (F_y = -1 N) the object
    sinks below where the undisturbed run holds it."""
    base = dict(mass_scale=1.0, moi_scale=1.0, goal=tuple(sim.Scenario().start), duration=0.4)
    a = sim.run(sim.Scenario(**base)).df
    b = sim.run(sim.Scenario(**base, wrench=(0.2, 0.2, 0.0, -1.0, 0.0))).df
    before = a.t <= 0.2
    assert np.array_equal(a.loc[before, ["x", "y", "theta"]].to_numpy(), b.loc[before, ["x", "y", "theta"]].to_numpy())
    assert (b.y - a.y)[a.t > 0.3].max() < -1e-5


def test_scenario_refuses_bad_gains_and_wrenches():
    with pytest.raises(ValueError, match="needs 12 gains"):
        sim.Scenario("dob_retuned", gains=(1.0,) * 9)
    with pytest.raises(ValueError, match="only for"):
        sim.Scenario("mic", gains=(1.0,) * 9)
    with pytest.raises(ValueError, match="positive"):
        sim.Scenario("mic_retuned", gains=(1.0,) * 8 + (-1.0,))
    with pytest.raises(ValueError, match="wrench"):
        sim.Scenario(wrench=(0.5, 0.1, 1.0))
    with pytest.raises(ValueError, match="controller"):
        sim.Scenario("pid")


def test_gains_of_scales_the_printed_gains_by_groups():
    g = np.array(gains_of("dob_retuned", [1, 0, 0, 0, 0, -1]))
    p = PRINTED["dob_retuned"]
    assert np.allclose(g[:2], 10 * p[:2]) and g[2] == p[2]
    assert np.allclose(g[[8, 11]], p[[8, 11]] / 10) and np.allclose(g[[6, 7, 9, 10]], p[[6, 7, 9, 10]])
    assert np.allclose(gains_of("mic_retuned", np.zeros(6)), PRINTED["mic_retuned"])


def test_rows_name_their_change():
    """The paper's configuration rows carry no change; every other row names its change."""
    for key, (label, change) in cmp.ROWS.items():
        sc_free = key in ("dual_stage", "robust_no_fl", "dob", "mic")
        assert (change == "") == sc_free, key
