"""The uncertain model (Eqs. 5-15), weighting functions (18), P_general (Fig. 2)."""
import control as ct
import numpy as np
import pytest

from dexlib.model import hand, lft
from dexlib.model.dynamics import composite_dynamics
from dexlib.paths import MODELS
from dexlib.robust import Sizes, hinf
from dexlib.synthesis import plant as pl
from dexlib.synthesis import weights as wt
from dexlib.ui.panel import weight_panel


def _model(path):
    h = hand.load(path)
    h.reset()
    unc = lft.uncertainty_of(h)
    M = composite_dynamics(h).M
    return h, unc, M, lft.uncertain_plant(M, unc)


@pytest.fixture(scope="module")
def model2d():
    return _model(hand.PLANAR_HAND)


@pytest.fixture(scope="module")
def model3d():
    return _model(hand.HAND_3D)


@pytest.mark.parametrize("which", ["model2d", "model3d"])
def test_upper_lft_reproduces_true_plant(which, request, rng):
    """w = Delta z closed: x_ddot = (M_nom + M_tilde)^-1 M_nom u, for random delta in the box."""
    h, unc, M, G = request.getfixturevalue(which)
    nx = M.shape[0]
    nI = np.size(unc.I_nom)
    for _ in range(20):
        dm, dI = rng.uniform(-1, 1), rng.uniform(-1, 1, nI)
        A_d, B_d = lft.close_upper(G, unc.Delta(dm, dI))
        Mt = unc.M_tilde_o(dm, dI)
        expected = np.linalg.solve(M + Mt, M)
        assert np.allclose(B_d[nx:], expected, atol=1e-9, rtol=0)
        assert np.allclose(B_d[:nx], 0, atol=1e-12)
        assert np.allclose(A_d, G.A, atol=1e-9)   # A x only integrates (Eq. 14)
        # the true object really has these parameters: M_tilde_o is a mass/MoI change
        comp = composite_dynamics(h, m_o=unc.m_nom + dm * unc.delta_m_max,
                                  I_o=np.diag(np.resize(unc.I_nom, 3) +
                                              np.resize(dI * unc.delta_I_max, 3)))
        assert np.allclose(comp.M, M + Mt, atol=1e-12)


def test_blk_and_dM(model2d, model3d):
    _, u2, _, G2 = model2d
    _, u3, _, G3 = model3d
    assert u2.blk.tolist() == [[-2, 0], [-1, 0]]
    assert u3.blk.tolist() == [[-3, 0], [-1, 0], [-1, 0], [-1, 0]]
    assert np.allclose(u2.dM, [0.2, 0.2, 0.5 * u2.I_nom[0]])
    assert G2.B1.shape == (6, 3) and G3.B1.shape == (12, 6)


def test_feedback_linearization_cancels_nominal_dynamics(model2d, rng):
    """Eq. (13) in Eq. (3) with the nominal object gives x_ddot = u exactly."""
    h, unc, M, _ = model2d
    d = h.reset()
    d.qvel[:] = rng.normal(scale=0.02, size=h.model.nv)
    import mujoco
    mujoco.mj_forward(h.model, d)
    comp = composite_dynamics(h, d)
    u = rng.normal(size=3)
    F = lft.feedback_linearize(comp, u)
    assert np.allclose(np.linalg.solve(comp.M, F - comp.Cxd - comp.N), u)


@pytest.mark.parametrize("name", list(wt.PAPER_WEIGHTS))
def test_weights_hit_their_specification(name):
    s = wt.PAPER_WEIGHTS[name]
    W = wt.from_spec(s)
    a = np.asarray(s.a)
    dc = np.abs(np.diag(W(0j)))
    hf = np.abs(np.diag(W(1e12j)))
    assert np.allclose(dc, a * s.G_l ** s.n, rtol=1e-9)
    assert np.allclose(hf, a * s.G_h ** s.n, rtol=1e-6)
    if s.omega_c is not None:
        # |W_ii(j omega_c)| = 1 per section, so a_i for any n
        assert np.allclose(np.abs(np.diag(W(1j * s.omega_c))), a, rtol=1e-9)


def test_weight_crossover_first_order():
    W = wt.weight(5.0, 0.01, 3.0, (2.0,), 1)
    assert np.isclose(abs(np.squeeze(W(5j))), 2.0)


@pytest.mark.parametrize("args, msg", [
    ((2.0, 0.5, 0.9), "opposite sides of 1"),
    ((2.0, 3.0, 2.0), "opposite sides of 1"),
    ((0.0, 10.0, 0.1), "omega_c must be a positive"),
    ((-1.0, 10.0, 0.1), "omega_c must be a positive"),
])
def test_impossible_weights_are_named(args, msg):
    with pytest.raises(ValueError, match=msg):
        wt.weight(*args)


def test_weight_order_must_be_integer():
    with pytest.raises(ValueError, match="order n"):
        wt.weight(2.0, 10.0, 0.1, n=0)
    with pytest.raises(ValueError, match="order n"):
        wt.weight(2.0, 10.0, 0.1, n=1.5)


def test_constant_weight():
    W = wt.from_spec(wt.PAPER_WEIGHTS["W_u"])
    assert W.nstates == 0 and np.allclose(W.D, np.diag([1e-4, 1e-4, 0.5e-4]))


def test_generalized_plant_structure_and_assumptions(model2d):
    _, unc, M, G = model2d
    P = pl.generalized_plant(G)
    assert P.nstates == 21          # 6 plant + 6 W_perf + 6 W_dis + 3 W_n (Sec. VI-C)
    assert pl.sizes(P) == Sizes(nw=3, nz=3, nd=9, nu=3, ne=6, ny=3)
    Pn = pl.nominal(P)
    info = hinf.check_assumptions(Pn, 3, 3)
    assert info["sigma_min_D12"] > 0 and info["sigma_min_D21"] > 0
    # stabilizable / detectable through u / e
    K = hinf.hinfsyn(Pn, 3, 3)
    assert np.linalg.eigvals(pl.close_lower(Pn, K.K).A).real.max() < 0


def test_generalized_plant_signals(model2d):
    """e = r - y - W_n n and w_u = W_u u, read off P_general's frequency response."""
    _, unc, M, G = model2d
    P = pl.generalized_plant(G)
    H = P(2j)
    idx = {s: i for i, s in enumerate(P.input_labels)}
    out = {s: i for i, s in enumerate(P.output_labels)}
    Wn = wt.from_spec(wt.PAPER_WEIGHTS["W_n"])(2j)
    assert np.isclose(H[out["e[0]"], idx["r[0]"]], 1.0)
    assert np.isclose(H[out["e[1]"], idx["n[1]"]], -Wn[1, 1])
    assert np.isclose(H[out["w_u[2]"], idx["u[2]"]], 0.5e-4)
    # u -> e is -y = -(1/s^2) through the nominal plant (x_ddot = u)
    assert np.isclose(H[out["e[0]"], idx["u[0]"]], -1 / (2j) ** 2)


def test_assumption_violation_is_named():
    # D12 = 0: the control input is not weighted anywhere
    P = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 0.0], [1.0, 0.0]])
    with pytest.raises(hinf.AssumptionError, match=r"\(A2\) D12"):
        hinf.check_assumptions(P, 1, 1)
    # an undamped mode not seen by the measurement
    A = np.diag([-1.0, 0.0])
    P = ct.ss(A, [[1.0, 1.0], [1.0, 1.0]], [[1.0, 0.0], [1.0, 0.0]], [[0.0, 1.0], [1.0, 0.0]])
    with pytest.raises(hinf.AssumptionError, match="not detectable"):
        hinf.check_assumptions(P, 1, 1)


def test_d_LTI_vanishes_for_a_known_object(model2d):
    _, unc, M, _ = model2d
    xdd = np.array([0.3, -0.2, 1.0])
    assert np.allclose(lft.d_LTI(1.1 * M, M, xdd, np.zeros((3, 3)), np.zeros(3)), 0)
    assert np.allclose(lft.d_LTI(M, M, xdd, np.eye(3), np.ones(3)), 0)


def test_tuning_panel_builds_and_redraws(model2d):
    """The ipywidgets panel of notebook 02 renders and survives a slider move."""
    import matplotlib
    matplotlib.use("Agg")
    _, _, _, G = model2d
    panel = weight_panel(G, step=np.array([0.011, -0.01, 0.087]))
    sliders = panel.children[0].children[0].children      # W_perf's column
    sliders[0].value = sliders[0].value * 2               # move omega_c of W_perf
    assert len(panel.children) == 2


def test_nominal_design_step_settles(model2d):
    from dexlib.experiments import tuning
    _, _, _, G = model2d
    des = tuning.nominal_design(G, step=np.array([0.011, -0.01, 0.087]))
    assert des.gamma == pytest.approx(16.28, rel=1e-2)
    assert np.allclose(des.y[-1], [0.011, -0.01, 0.087], rtol=1e-3, atol=1e-6)
    assert 0 < des.settling < 3.0


@pytest.mark.parametrize("name", ["plant_2d", "plant_3d"])
def test_a_plant_file_round_trips_byte_for_byte(tmp_path, name):
    """load_plant -> Plant -> save_plant writes the same file: the record holds every field."""
    import filecmp
    src = MODELS / "controllers" / f"{name}.npz"
    G = lft.load_plant(src)
    assert G.nx == (3 if name == "plant_2d" else 6) and G.planar == (name == "plant_2d")
    lft.save_plant(tmp_path / "p.npz", G, G.q_eq, G.x_eq)
    assert filecmp.cmp(src, tmp_path / "p.npz", shallow=False)


def test_load_plant_names_a_file_that_is_not_a_plant(tmp_path):
    np.savez(tmp_path / "k.npz", K=np.eye(2))
    with pytest.raises(ValueError, match="not a plant file"):
        lft.load_plant(tmp_path / "k.npz")
