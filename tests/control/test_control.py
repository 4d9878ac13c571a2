"""The controllers: the DOB's Riccati solutions, the discretized K, MIC's law, metrics."""
import numpy as np
import pytest

from dexlib.control import DOB, MIC, Measurement, StepReference, dob_gains
from dexlib.control.dob import error_dynamics, solve_nare
from dexlib.model import lft
from dexlib.model.dynamics import GraspTerms
from dexlib.paths import MODELS
from dexlib.robust import load_controller
from dexlib.robust.lti import discretize
from dexlib.sim import metrics
from dexlib.synthesis import design


def test_dob_riccati_solutions_vanish_the_residual():
    from dexlib.control.dob import Q_DOB
    chans = dob_gains()
    for i, c in enumerate(chans):
        assert np.allclose(c.A.T @ c.P + c.P @ c.A, -np.diag([Q_DOB[i], Q_DOB[3 + i]]))
        assert min(np.linalg.eigvalsh(c.P)) > 0
        for K, res in zip(c.solutions, c.residuals):
            B = np.array([0.0, 1.0])
            assert np.abs(K @ c.A + (K @ B) * K + B @ c.P).max() < 1e-8 * max(1, np.abs(c.P).max())
            assert res < 1e-6
    # the count of real solutions: the cubic -b^3 + k1 b^2 - (k2 + P22) b + P21 = 0
    for c, k1, k2 in zip(chans, 95 * np.array([1, 1, 0.008]), 95 * np.array([1, 1, 0.01])):
        roots = np.roots([-1.0, k1, -(k2 + c.P[1, 1]), c.P[1, 0]])
        n_real = int(np.sum(np.abs(roots.imag) < 1e-9))
        assert len(c.solutions) == n_real
        assert sorted(K[1] for K in c.solutions) == pytest.approx(sorted(roots[np.abs(roots.imag) < 1e-9].real))


def test_dob_theta_channel_as_printed_is_unstable_standard_is_stable():
    """Finding of this reproduction: in theta the NARE has one real solution, and with the
    printed observer law the error dynamics are unstable; the standard law is stable."""
    x, _, th = dob_gains()
    assert len(x.solutions) == 3 and len(th.solutions) == 1
    assert th.solutions[0] == pytest.approx([-4.70, 0.559], abs=5e-3)
    assert np.linalg.eigvals(error_dynamics(th.A, th.solutions[0], "printed")).real.max() > 0.1
    assert np.linalg.eigvals(error_dynamics(th.A, th.solutions[0], "stable")).real.max() < 0
    for K in x.solutions:
        assert np.linalg.eigvals(error_dynamics(x.A, K, "printed")).real.max() < 0


def test_nare_known_answer():
    """A scalar-gain case solved by hand: k1 = 3, k2 = 2, P chosen so that K_o = [a, b] with
    b = 1: -b^3 + 3 b^2 - (2 + P22) b + P21 = 0 and a = k1 b - b^2 - P22."""
    A = np.array([[0.0, 1.0], [-2.0, -3.0]])
    P = np.array([[4.0, 1.0], [1.0, 1.0]])   # P21 = 1, P22 = 1: -1 + 3 - 3 + 1 = 0 at b = 1
    sols = solve_nare(A, P)
    assert any(np.allclose(K, [3 * 1 - 1 - 1, 1.0]) for K in sols)


def test_dob_rejects_a_constant_disturbance_in_x():
    """DOB on x_ddot = u + w with a constant w (no hand): the standard law drives e -> 0."""
    ref = StepReference(np.zeros(3), np.zeros(3))
    dob = DOB(ref, law="stable")
    terms = GraspTerms(J_h=None, G=None, M=np.eye(3), N=np.zeros(3), x_o=None)
    x, v, w, dt = np.zeros(3), np.zeros(3), np.array([0.5, -0.3, 0.0]), 0.002
    for k in range(int(8 / dt)):
        F = dob.step(k * dt, Measurement(k * dt, x.copy(), None, [], v.copy()), terms)
        v += (F + w) * dt
        x += v * dt
    assert np.abs(x[:2]).max() < 1e-3


def test_mic_law_is_the_printed_impedance():
    ref = StepReference(np.zeros(3), np.array([0.01, 0.0, 0.0]))
    mic = MIC(ref)
    terms = GraspTerms(J_h=None, G=None, M=np.eye(3), N=np.array([0.0, 5.0, 0.0]), x_o=None)
    F = mic.step(0.0, Measurement(0.0, np.zeros(3), None, [], np.array([0.1, 0, 0])), terms)
    assert F == pytest.approx([-5 * 0.1 + 50 * 0.01, 5.0, 0.0])


def test_discretized_K_keeps_the_sampled_loop_stable():
    """The 2 ms loop with K_2d discretized (Tustin, ZOH) is stable, also with a step of
    delay, nominally and at the vertices of the design box."""
    plant = lft.load_plant(MODELS / "controllers" / "plant_2d.npz")
    K = load_controller(MODELS / "controllers" / "K_2d.npz")["K"]
    for method in ("tustin", "zoh"):
        assert design.sampled_loop_radius(design.SampledLoop(plant, K, 0.002, method)) < 1
    assert design.sampled_loop_radius(design.SampledLoop(plant, K, 0.002, "tustin", delay=1)) < 1
    bf = design.sampled_brute_force(design.SampledLoop(plant, K, 0.002), 1.0, n_random=20)
    assert bf["vertices"] == bf["n_vertices"] and bf["random"] == bf["n_random"]
    # the continuous K's poles beyond the Nyquist rate stay inside the unit circle
    assert np.abs(np.linalg.eigvals(discretize(K, 0.002).A)).max() < 1


def test_metrics_known_answers():
    t = np.linspace(0, 10, 10001)
    y = 1 - np.exp(-t) * np.cos(3 * t)           # damped, overshoots
    peak = np.max(y - 1)
    assert metrics.overshoot(y, 1.0, 0.0) == pytest.approx(peak)
    assert metrics.overshoot(-y, -1.0, 0.0) == pytest.approx(peak)
    assert metrics.steady_state_error(t, 1 + 0 * t + 0.01, 1.0) == pytest.approx(0.01)
    # a step that ends 10% short never settles in a 5% band around the goal
    assert metrics.settling_time(t, 0.9 * (1 - np.exp(-t)), 1.0, 0.0) == np.inf
