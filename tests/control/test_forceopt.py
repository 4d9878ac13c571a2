"""QP (19): the fast path (DAQP, faces) against the reference (cvxpy + Clarabel, edges)."""
import numpy as np
import pytest

from dexlib.control import forceopt as fo
from dexlib.model import hand
from dexlib.model.dynamics import composite_dynamics


@pytest.fixture(scope="module", params=["planar", "3d"])
def grasp(request):
    h = hand.load(hand.PLANAR_HAND if request.param == "planar" else hand.HAND_3D)
    d = h.reset()
    return h, composite_dynamics(h, d)


def _random_cases(h, c, rng, n):
    nt = 2 if h.planar else 3
    for _ in range(n):
        kind = rng.integers(3)
        scale = [0.3, 1.0, 4.0][kind]          # reachable, binding limits, far out of reach
        F = c.N * rng.uniform(0.5, 2.0) + scale * rng.normal(size=h.n_x) * np.r_[np.full(nt, 3.0), np.full(h.n_x - nt, 0.05)]
        yield F, np.abs(rng.normal(size=c.G.shape[1])) * 3


@pytest.mark.parametrize("W", [None, "per_channel"])
def test_fast_path_matches_reference(grasp, rng, W):
    h, c = grasp
    W = fo.per_channel_weight(h.n_x) if W else None
    opt = fo.ForceOptimizer(h.n_x, len(h.fingers), h.n_q, fo.QPSettings(W=W))
    binding_tau = binding_cone = far = 0
    for F, fp in _random_cases(h, c, rng, 150):
        a, b = opt.solve(F, c.G, c.J_h, fp), opt.solve_reference(F, c.G, c.J_h, fp)
        assert a.status == b.status == "optimal"
        assert np.linalg.norm(a.f - b.f) <= 1e-6 * max(np.linalg.norm(b.f), 1e-3)
        assert a.cost == pytest.approx(b.cost, rel=1e-6, abs=1e-9)
        binding_tau += np.any(np.abs(a.tau) > 0.5 - 1e-6)
        binding_cone += np.any(np.abs(fo.pyramid_faces(h.d_c, len(h.fingers)) @ a.f) < 1e-7)
        far += np.linalg.norm(a.psi) > 0.5
    # the sample exercises every regime
    assert binding_tau > 10 and binding_cone > 10 and far > 10


def test_solution_respects_constraints_and_beta(grasp, rng):
    h, c = grasp
    for F, fp in _random_cases(h, c, rng, 50):
        r = fo.solve(F, c.G, c.J_h, fp)
        assert np.all(np.abs(r.tau) <= 0.5 + 1e-7)
        assert np.all(fo.pyramid_faces(h.d_c, len(h.fingers)) @ r.f <= 1e-7)
        B = fo.pyramid(h.d_c, len(h.fingers))
        assert np.all(r.beta >= 0) and np.allclose(B @ r.beta, r.f, atol=1e-9)
        assert np.allclose(r.psi, F - c.G @ r.f)


def test_pyramid_is_inside_the_cone():
    """Every edge of B lies on the cone |f_t| = mu f_n (inscribed, so conservative)."""
    for d_c in (2, 3):
        B = fo.pyramid(d_c, 1, 0.5774)
        ft = np.linalg.norm(B[1:], axis=0)
        assert np.allclose(ft, 0.5774 * B[0])


def test_reachable_wrench_is_met_exactly(grasp):
    """Holding the nominal object at rest (F = N) is reachable: Psi ~ 0 (alpha_3 = 1000
    leaves a residual of order alpha_1 / alpha_3)."""
    h, c = grasp
    r = fo.solve(c.N, c.G, c.J_h)
    assert np.linalg.norm(r.psi) < 2e-3 * np.linalg.norm(c.N)


def test_bad_input_names_the_problem(grasp):
    h, c = grasp
    with pytest.raises(ValueError, match="tau_min must not exceed tau_max"):
        fo.ForceOptimizer(h.n_x, len(h.fingers), h.n_q, fo.QPSettings(tau_min=1, tau_max=-1))
    with pytest.raises(ValueError, match="mu"):
        fo.ForceOptimizer(h.n_x, len(h.fingers), h.n_q, fo.QPSettings(mu=0))
    with pytest.raises(ValueError, match="alpha"):
        fo.ForceOptimizer(h.n_x, len(h.fingers), h.n_q, fo.QPSettings(alpha=(0, 0, 1)))
    with pytest.raises(ValueError, match="expected F"):
        fo.solve(np.zeros(h.n_x + 1), c.G, c.J_h)
