"""Composite dynamics, Eqs. (1)-(4), against MuJoCo and finite differences."""
import mujoco
import numpy as np
import pytest

from dexlib.model.dynamics import anchor_contacts, composite_dynamics
from dexlib.model.hand import Q_euler


def _material_points(h, d, anchors):
    """World positions of the anchored points on the tips and on the object."""
    mujoco.mj_kinematics(h.model, d)
    tips = [d.xpos[h.tip_bodies[k]] + d.xmat[h.tip_bodies[k]].reshape(3, 3) @ a[0]
            for k, a in enumerate(anchors)]
    R_o = d.xmat[h.object_body].reshape(3, 3)
    objs = [d.xpos[h.object_body] + R_o @ a[1] for a in anchors]
    return np.array(tips), np.array(objs)


def _frames(h, d, anchors):
    R_o = d.xmat[h.object_body].reshape(3, 3)
    return [(R_o @ a[2])[: (2 if h.planar else 3), : h.d_c] for a in anchors]


def test_J_h_and_G_against_finite_differences(any_hand):
    """Columns of J_h (G^T) are contact-frame velocities of the fingertip (object) material
    points per unit joint rate (pose rate): check them by moving q (x_o) and differencing."""
    h = any_hand
    d = h.reset()
    comp = composite_dynamics(h, d)
    anchors = anchor_contacts(h, d, h.contacts(d))
    frames = _frames(h, d, anchors)
    s = mujoco.MjData(h.model)
    dim = 2 if h.planar else 3
    eps = 1e-6

    def stacked(points):
        return np.concatenate([F.T @ p[:dim] for F, p in zip(frames, points)])

    J_fd = np.zeros_like(comp.J_h)
    for i, a in enumerate(h.hand_qpos):
        cols = []
        for sgn in (1, -1):
            s.qpos[:] = d.qpos
            s.qpos[a] += sgn * eps
            cols.append(stacked(_material_points(h, s, anchors)[0]))
        J_fd[:, i] = (cols[0] - cols[1]) / (2 * eps)
    assert np.allclose(comp.J_h, J_fd, atol=1e-7)

    x0 = h.object_pose(d)
    GT_fd = np.zeros_like(comp.G.T)
    for i in range(h.n_x):
        cols = []
        for sgn in (1, -1):
            s.qpos[:] = d.qpos
            h.set_object_pose(x0 + sgn * eps * np.eye(h.n_x)[i], s)
            cols.append(stacked(_material_points(h, s, anchors)[1]))
        GT_fd[:, i] = (cols[0] - cols[1]) / (2 * eps)
    assert np.allclose(comp.G.T, GT_fd, atol=1e-7)


def test_eq3_predicts_mujoco_acceleration(any_hand, rng):
    """With contacts held, Eq. (3) gives the object acceleration MuJoCo produces (5%)."""
    h = any_hand
    for _ in range(5):
        d = h.reset()
        comp = composite_dynamics(h, d)
        tau = d.ctrl + rng.uniform(-0.05, 0.05, h.n_q)
        d.ctrl[:] = tau
        mujoco.mj_forward(h.model, d)
        a = d.qacc[h.object_dofs].copy()
        if not h.planar:  # MuJoCo gives body angular acceleration; convert to Euler rates
            a[3:] = np.linalg.solve(Q_euler(h.object_pose(d)[3:]), a[3:])
        pred = comp.object_acceleration(tau)
        # compare in the kinetic-energy norm, which weighs translation and rotation alike
        err = np.sqrt((a - pred) @ comp.M_o @ (a - pred))
        size = np.sqrt(pred @ comp.M_o @ pred)
        assert err < 0.05 * size


def test_at_rest_the_keyframe_torques_balance_gravity(any_hand):
    h = any_hand
    d = h.reset()
    comp = composite_dynamics(h, d)
    wrench = comp.GJinvT @ d.ctrl
    assert np.allclose(wrench, comp.N, atol=2e-3 * np.linalg.norm(comp.N))


def test_M_symmetric_positive_definite(any_hand, rng):
    h = any_hand
    d = h.reset()
    d.qvel[:] = rng.normal(scale=0.05, size=h.model.nv)
    mujoco.mj_forward(h.model, d)
    comp = composite_dynamics(h, d)
    assert np.allclose(comp.M, comp.M.T)
    assert np.linalg.eigvalsh(comp.M).min() > 0
    # the hand's reflected inertia adds to the object's: M - M_o is positive semidefinite
    assert np.linalg.eigvalsh(comp.M - comp.M_o).min() > -1e-12


def test_object_mass_shows_up_exactly_in_M_o_and_N_o(any_hand):
    h = any_hand
    d = h.reset()
    a = composite_dynamics(h, d)
    b = composite_dynamics(h, d, m_o=0.7)
    dm = 0.2
    g = np.linalg.norm(h.model.opt.gravity)
    n_t = 2 if h.planar else 3
    expected = np.zeros((h.n_x, h.n_x))
    expected[:n_t, :n_t] = dm * np.eye(n_t)
    assert np.allclose(b.M_o - a.M_o, expected, atol=1e-15)
    assert np.allclose(b.M - a.M, expected, atol=1e-12)
    dN = np.zeros(h.n_x)
    dN[n_t - 1] = dm * g
    assert np.allclose(b.N_o - a.N_o, dN, atol=1e-13)
    assert np.allclose(b.N - a.N, dN, atol=1e-12)


def test_coriolis_rate_term_matches_finite_difference(rng):
    """Cxd uses d/dt(J_h^-1 G^T) along the velocity; planar object terms have no Coriolis."""
    from dexlib.model import hand
    h = hand.load(hand.HAND_3D)
    d = h.reset()
    d.qvel[h.object_dofs[3:]] = [0.3, -0.2, 0.5]
    mujoco.mj_forward(h.model, d)
    comp = composite_dynamics(h, d)
    # 3D rigid body: E_dot^T C_o E_dot equals E_dot^T (dM_o/dt) E_dot / 2 (skew N - 2C).
    Ed = comp.xd_o[3:]
    from dexlib.model.dynamics import object_terms
    eps = 1e-6
    Mp = object_terms(h, comp.x_o + eps * comp.xd_o, comp.xd_o)[0]
    Mm = object_terms(h, comp.x_o - eps * comp.xd_o, comp.xd_o)[0]
    Mdot = (Mp - Mm) / (2 * eps)
    xd = comp.xd_o
    assert np.isclose(xd @ comp.C_o @ xd, 0.5 * xd @ Mdot @ xd, rtol=1e-6, atol=1e-12)
    assert np.allclose(Ed, np.linalg.solve(Q_euler(comp.x_o[3:]), [0.3, -0.2, 0.5]))


def test_negative_mass_is_rejected(any_hand):
    h = any_hand
    h.reset()
    with pytest.raises(ValueError, match="mass must be positive"):
        composite_dynamics(h, m_o=-0.5)


def test_nominal_model_agrees_with_composite_dynamics(any_hand):
    """The lean path of the control loop (contacts used where they are) and the anchored
    composite dynamics give the same J_h, G, M_bar, N_bar at a state away from the keyframe."""
    import mujoco

    from dexlib.model.dynamics import NominalModel
    h = any_hand
    d = mujoco.MjData(h.model)
    h.reset(data=d)
    d.ctrl[:] *= 1.05
    for _ in range(40):
        mujoco.mj_step(h.model, d)
    d.qvel[:] = 0.0
    mujoco.mj_forward(h.model, d)
    c = composite_dynamics(h, d)
    g = NominalModel(h).terms(d.qpos[h.hand_qpos], h.object_pose(d), h.contacts(d))
    for a, b in ((g.J_h, c.J_h), (g.G, c.G), (g.M, c.M), (g.N, c.N)):
        assert np.allclose(a, b, rtol=1e-10, atol=1e-12)


def test_fast_solve_is_numpys_solve_bit_for_bit(rng):
    """The control loop's solve is np.linalg.solve's own LAPACK gufunc without the checks:
    the same bits on the loop's 4x4 systems, and the same error on a singular one."""
    from dexlib.model.dynamics import fast_solve
    for _ in range(200):
        a, b = rng.normal(size=(4, 4)), rng.normal(size=(3, 4)).T     # b as the loop's G.T
        assert np.array_equal(fast_solve(a, b), np.linalg.solve(a, b))
    a[:, 3] = 0.0          # exactly singular (a copied column need not be, in floating point)
    with pytest.raises(np.linalg.LinAlgError):
        fast_solve(a, b)


def test_nominal_terms_with_index_arrays_match_the_slices(any_hand):
    """Both shipped hands have contiguous dofs (the views); a hand whose indices are arrays
    (numpy's fancy-index copies) gets the same terms, bit for bit."""
    from dexlib.model.dynamics import NominalModel
    h = any_hand
    d = h.reset()
    q, x, contacts = d.qpos[h.hand_qpos].copy(), h.object_pose(d), h.contacts(d)
    fast = NominalModel(h).terms(q, x, contacts)
    import copy
    g = copy.copy(h)
    g.hand_dofs_ix, g.hand_qpos_ix = g.hand_dofs, g.hand_qpos
    g.object_dofs_ix, g.object_qpos_ix = g.object_dofs, g.object_qpos
    nom = NominalModel(g)
    assert not any(isinstance(ix, slice) for ix in nom._hand_block + (g.hand_dofs_ix, g.object_qpos_ix))
    slow = nom.terms(q, x, contacts)
    for name in ("J_h", "G", "M", "N"):
        assert np.array_equal(getattr(fast, name), getattr(slow, name)), name


def test_contiguous_index_is_the_same_entries():
    from dexlib.model.hand import contiguous
    x = np.arange(10.0) ** 2
    for ix in ([3, 4, 5], [0], [2, 4, 5], [5, 4]):
        sl = contiguous(np.array(ix))
        assert isinstance(sl, slice) == (ix in ([3, 4, 5], [0]))
        assert np.array_equal(x[sl], x[np.array(ix)])
