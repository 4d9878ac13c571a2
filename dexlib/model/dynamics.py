"""Composite hand-object dynamics of Sec. III-A, Eqs. (1)-(4).

Everything is evaluated from a MuJoCo state whose fingertips touch the object.  Notation as in
the paper::

    M_h q_ddot + C_h q_dot + N_h + J_h^T f_c = tau                        (1, hand)
    M_o x_ddot + C_o x_dot + N_o = G f_c                                   (1, object)
    J_h q_dot = G^T x_dot                                                  (2)
    M x_ddot + C x_dot + N = G J_h^-T tau                                  (3)

f_c stacks the force each fingertip exerts on the object, in its contact frame (normal into
the object first).  C enters every equation multiplied by x_dot and MuJoCo gives the hand's
Coriolis and centrifugal forces as a vector, so the composite Coriolis term is returned as the
product ``Cxd`` = C x_dot (the object's own C_o is also given as a matrix).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

try:        # np.linalg.solve's own gufunc, a private module (numpy is pinned in environment.txt)
    from numpy.linalg import _umath_linalg
except ImportError:        # another numpy: fast_solve falls back to np.linalg.solve
    _umath_linalg = None

from .hand import Hand, Q_euler, euler_zyx_to_R


@dataclass
class Composite:
    """The terms of Eqs. (1)-(4) at one state (SI units, pose parameterization of the hand).

    Attributes
    ----------
    M_h : numpy.ndarray
        Hand inertia, n_q x n_q (armature included).
    h_h : numpy.ndarray
        C_h q_dot (Coriolis, centrifugal and joint damping), n_q.
    N_h : numpy.ndarray
        Hand gravity and joint-spring torque, n_q.
    J_h : numpy.ndarray
        Hand Jacobian in contact frames, (d_c n_c) x n_q.
    G : numpy.ndarray
        Grasp map, n_x x (d_c n_c).
    M_o : numpy.ndarray
        Object inertia in the pose parameterization, n_x x n_x.
    C_o : numpy.ndarray
        Object Coriolis matrix, n_x x n_x (zero in 2D).
    N_o : numpy.ndarray
        Object gravity, n_x.
    M : numpy.ndarray
        Composite inertia, Eq. (4), n_x x n_x.
    Cxd : numpy.ndarray
        Composite C x_dot, Eq. (4), n_x.
    N : numpy.ndarray
        Composite gravity, Eq. (4), n_x.
    GJinvT : numpy.ndarray
        G J_h^-T, the map from tau to the object wrench in Eq. (3), n_x x n_q.
    x_o : numpy.ndarray
        Object pose (m, rad).
    xd_o : numpy.ndarray
        Object velocity (pose rates: m/s, rad/s).
    """

    M_h: np.ndarray      #: hand inertia, n_q x n_q (armature included)
    h_h: np.ndarray      #: C_h q_dot (Coriolis, centrifugal and joint damping), n_q
    N_h: np.ndarray      #: hand gravity and joint-spring torque, n_q
    J_h: np.ndarray      #: hand Jacobian in contact frames, (d_c n_c) x n_q
    G: np.ndarray        #: grasp map, n_x x (d_c n_c)
    M_o: np.ndarray      #: object inertia in the pose parameterization, n_x x n_x
    C_o: np.ndarray      #: object Coriolis matrix, n_x x n_x (zero in 2D)
    N_o: np.ndarray      #: object gravity, n_x
    M: np.ndarray        #: composite inertia, Eq. (4)
    Cxd: np.ndarray      #: composite C x_dot, Eq. (4)
    N: np.ndarray        #: composite gravity, Eq. (4)
    GJinvT: np.ndarray   #: G J_h^-T, the map from tau to the object wrench in Eq. (3)
    x_o: np.ndarray      #: object pose
    xd_o: np.ndarray     #: object velocity (pose rates)

    def object_acceleration(self, tau) -> np.ndarray:
        """x_ddot predicted by Eq. (3) for joint torques ``tau`` (contacts held)."""
        return np.linalg.solve(self.M, self.GJinvT @ np.asarray(tau, float) - self.Cxd - self.N)


def object_inertia(hand: Hand, m_o: float | None = None, I_o=None):
    """Object mass and body-frame inertia matrix, from the model unless given.

    Parameters
    ----------
    hand : Hand
        The hand-object model.
    m_o : float, optional
        Object mass, kg (the model's by default).
    I_o : numpy.ndarray, optional
        Body-frame inertia, kg m^2: 3x3, or its 3 diagonal entries (by default the model's,
        rotated from its principal axes into the body frame).

    Returns
    -------
    m_o : float
        The mass, kg.
    I_o : numpy.ndarray
        The body-frame inertia, 3x3, kg m^2.

    Raises
    ------
    ValueError
        For a non-positive mass, an inertia that is not positive definite, or an object whose
        body frame is not at its centre of mass (the pose parameterization assumes it).
    """
    m = hand.model
    b = hand.object_body
    if m_o is None:
        m_o = float(m.body_mass[b])
    if not m_o > 0:
        raise ValueError(f"object mass must be positive, got m_o = {m_o}")
    if np.linalg.norm(m.body_ipos[b]) > 1e-9:
        raise ValueError("the object's body frame must be at its centre of mass (body_ipos != 0)")
    if I_o is None:
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, m.body_iquat[b])
        R = R.reshape(3, 3)
        I_o = R @ np.diag(m.body_inertia[b]) @ R.T
    I_o = np.atleast_2d(np.asarray(I_o, float))
    if I_o.shape == (1, 3):
        I_o = np.diag(I_o[0])
    if I_o.shape != (3, 3) or np.any(np.linalg.eigvalsh(0.5 * (I_o + I_o.T)) <= 0):
        raise ValueError(f"object inertia must be a positive definite 3x3 matrix, got {I_o}")
    return m_o, I_o


def object_terms(hand: Hand, x_o, xd_o, m_o: float | None = None, I_o=None):
    """M_o, C_o, N_o of Eq. (1) in the hand's pose parameterization.

    2D: x_o = (x, y, theta): M_o = diag(m, m, I_zz), C_o = 0.  3D: x_o = (p, E) with Z-Y-X
    Euler angles: M_o = diag(m I, Q_E^T I_b Q_E), C_o = diag(0, Q_E^T I_b Q_E_dot
    + Q_E^T (Q_E E_dot)^ I_b Q_E).  N_o = -m g (gravity as a generalized force on the left).

    Parameters
    ----------
    hand : Hand
        The hand-object model (planar or 3D, and gravity).
    x_o : array_like
        Object pose, n_x (m, rad); in 3D only its Euler angles enter.
    xd_o : array_like
        Object pose rates, n_x (m/s, rad/s); in 3D only the Euler rates enter.
    m_o : float, optional
        Object mass, kg (the model's by default).
    I_o : numpy.ndarray, optional
        Body-frame inertia, kg m^2, 3x3 or its diagonal (the model's by default).

    Returns
    -------
    M_o : numpy.ndarray
        Object inertia, n_x x n_x.
    C_o : numpy.ndarray
        Object Coriolis matrix, n_x x n_x (zero in 2D).
    N_o : numpy.ndarray
        Object gravity, n_x (N; zero torque).

    Raises
    ------
    ValueError
        As :func:`object_inertia`.
    """
    m_o, I_b = object_inertia(hand, m_o, I_o)
    g = hand.model.opt.gravity
    if hand.planar:
        M_o = np.diag([m_o, m_o, I_b[2, 2]])
        return M_o, np.zeros((3, 3)), np.array([-m_o * g[0], -m_o * g[1], 0.0])
    E, Ed = np.asarray(x_o, float)[3:], np.asarray(xd_o, float)[3:]
    Q = Q_euler(E)
    eps = 1e-6
    Qd = (Q_euler(E + eps * Ed) - Q_euler(E - eps * Ed)) / (2 * eps)
    w = Q @ Ed
    M_o = np.zeros((6, 6))
    M_o[:3, :3] = m_o * np.eye(3)
    M_o[3:, 3:] = Q.T @ I_b @ Q
    C_o = np.zeros((6, 6))
    C_o[3:, 3:] = Q.T @ I_b @ Qd + Q.T @ skew(w) @ I_b @ Q
    return M_o, C_o, np.concatenate([-m_o * g, np.zeros(3)])


def skew(v) -> np.ndarray:
    """The cross-product matrix v^ (v^ a = v x a)."""
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def _object_rotation(hand: Hand, d: mujoco.MjData) -> np.ndarray:
    return d.xmat[hand.object_body].reshape(3, 3)


def anchor_contacts(hand: Hand, d: mujoco.MjData, contacts):
    """Express each contact point in the tip body and the object body, and its frame in the
    object body, so the same material points can be followed to nearby states (Eq. 2 holds
    the contacts fixed on both bodies).

    Parameters
    ----------
    hand : Hand
        The hand-object model.
    d : mujoco.MjData
        The state the contacts were read at (after kinematics).
    contacts : list of Contact
        One per finger, in finger order (:meth:`Hand.contacts`).

    Returns
    -------
    list of tuple
        Per contact, (the point in the tip body's frame, the point in the object body's frame,
        both shape (3,), m; the contact frame in the object body's frame, 3x3, a planar frame
        completed by the z axis).
    """
    R_o = _object_rotation(hand, d)
    p_o = d.xpos[hand.object_body]
    anchors = []
    for k, c in enumerate(contacts):
        b = hand.tip_bodies[k]
        R_t = d.xmat[b].reshape(3, 3)
        F = c.frame if not hand.planar else np.vstack([np.column_stack([c.frame, [0, 0]]), [0, 0, 1]])
        anchors.append((R_t.T @ (c.pos - d.xpos[b]), R_o.T @ (c.pos - p_o), R_o.T @ F))
    return anchors


def grasp_jacobians(hand: Hand, d: mujoco.MjData, anchors):
    """J_h and G at the state in ``d`` for contact points fixed on the bodies (``anchors``).

    J_h stacks, per contact, the contact-frame velocity of the fingertip's material point per
    unit joint rate; G^T the same for the object's material point per unit x_o_dot, so that
    Eq. (2) reads J_h q_dot = G^T x_o_dot.  Needs ``d`` after kinematics.
    """
    R_o = _object_rotation(hand, d)
    geometry = []
    for k, (p_tip, p_obj, F_obj) in enumerate(anchors):
        b = hand.tip_bodies[k]
        F = R_o @ F_obj
        geometry.append((d.xpos[b] + d.xmat[b].reshape(3, 3) @ p_tip, F[:2, :2] if hand.planar else F, R_o @ p_obj))
    return _jacobians(hand, d, geometry)


def grasp_jacobians_at(hand: Hand, d: mujoco.MjData, contacts):
    """:func:`grasp_jacobians` for the contacts as they are in ``d`` (no anchoring: the
    contact points and frames are used where they are; the lean path of the control loop)."""
    p_o = d.xpos[hand.object_body]
    return _jacobians(hand, d, [(c.pos, c.frame, c.pos - p_o) for c in contacts])


def _jacobians(hand: Hand, d: mujoco.MjData, geometry):
    """J_h, G from (contact point, contact frame, lever from the object's centre) per
    contact, all in world coordinates (the frame in the plane, 2x2, on a planar hand)."""
    m = hand.model
    dc, nx = hand.d_c, hand.n_x
    J = np.empty((dc * len(geometry), hand.n_q))
    GT = np.empty((dc * len(geometry), nx))
    jacp = np.zeros((3, m.nv))
    cols = hand.hand_dofs_ix
    if hand.planar:
        lever = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    else:
        E = hand.object_pose(d)[3:]
        RQ = euler_zyx_to_R(E) @ Q_euler(E)
    for k, (p_c, F, r) in enumerate(geometry):
        mujoco.mj_jac(m, d, jacp, None, p_c, hand.tip_bodies[k])
        rows = slice(dc * k, dc * (k + 1))
        # matmul straight into J and G's rows: the same BLAS products, no temporaries
        if hand.planar:
            lever[0, 2], lever[1, 2] = -r[1], r[0]
            np.matmul(F.T, jacp[:2, cols], out=J[rows])
            np.matmul(F.T, lever, out=GT[rows])
        else:
            J[rows] = F.T @ jacp[:, cols]
            GT[rows] = F.T @ np.hstack([np.eye(3), -skew(r) @ RQ])
    return J, GT.T


def fast_solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.linalg.solve(a, b)`` for float arrays ``a`` (n x n) and ``b`` (n x k), bit for bit
    (the same LAPACK gufunc), without its per-call checks, which cost more than the solve
    on the control loop's 4x4 systems.  A result that is not finite (``a`` singular, or an
    overflow) is computed again by ``np.linalg.solve``, which raises or warns as it does.

    Parameters
    ----------
    a : numpy.ndarray
        The matrix, n x n, float.
    b : numpy.ndarray
        The right-hand sides, n x k, float.

    Returns
    -------
    numpy.ndarray
        x with a x = b, n x k.

    Raises
    ------
    numpy.linalg.LinAlgError
        When ``a`` is singular.
    """
    if _umath_linalg is None:
        return np.linalg.solve(a, b)
    with np.errstate(all="ignore"):
        x = _umath_linalg.solve(a, b, signature="dd->d")
    if not math.isfinite(x.sum()):
        return np.linalg.solve(a, b)
    return x


def hand_spring_torque(hand: Hand, d: mujoco.MjData) -> np.ndarray:
    """Torque of the hand's passive joint springs, -k (q - q_spring), per hand joint."""
    m = hand.model
    k = m.jnt_stiffness[m.dof_jntid[hand.hand_dofs]]
    return -k * (d.qpos[hand.hand_qpos] - m.qpos_spring[hand.hand_qpos])


def _kinematics(m, d):
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)


def composite_dynamics(hand: Hand, data: mujoco.MjData | None = None, m_o: float | None = None,
                       I_o=None, contacts=None) -> Composite:
    """All terms of Eqs. (1)-(4) at the state in ``data`` (default ``hand.data``).

    Parameters
    ----------
    hand : Hand
        The hand-object model.
    data : mujoco.MjData, optional
        A state after ``mj_forward`` in which every fingertip touches the object.
    m_o : float, optional
        Object mass (kg) to use for the object terms instead of the model's, e.g. the nominal
        value of Eq. (5).
    I_o : numpy.ndarray, optional
        Object body-frame inertia (kg m^2, 3x3 or its diagonal) to use instead of the model's,
        e.g. the nominal value of Eq. (5).
    contacts : list of Contact, optional
        Contacts to use instead of those MuJoCo found in ``data``.

    Returns
    -------
    Composite
        The terms of Eqs. (1)-(4) at that state.

    Raises
    ------
    ValueError
        When a finger does not touch the object, or J_h is singular.
    """
    m = hand.model
    d = hand.data if data is None else data
    if contacts is None:
        contacts = hand.contacts(d)
    anchors = anchor_contacts(hand, d, contacts)
    J_h, G = grasp_jacobians(hand, d, anchors)
    if J_h.shape[0] != J_h.shape[1]:
        raise ValueError(f"J_h is {J_h.shape}: Eq. (3) needs as many contact force components "
                         f"as hand joints")
    if np.linalg.cond(J_h) > 1e10:
        raise ValueError("J_h is singular at this state (a finger at a kinematic singularity)")

    hd = hand.hand_dofs
    Mfull = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, Mfull)
    M_h = Mfull[np.ix_(hd, hd)]
    # Hand gravity alone: bias forces at zero velocity, on a scratch copy of the state.
    s = hand.scratch()
    s.qpos[:] = d.qpos
    s.qvel[:] = 0.0
    _kinematics(m, s)
    grav = np.zeros(m.nv)
    mujoco.mj_rne(m, s, 0, grav)
    # The hand's joint springs (see the model files) are position-dependent like gravity, so
    # they belong to N_h; what else is passive (joint damping) goes with C_h q_dot.
    spring = hand_spring_torque(hand, d)
    N_h = grav[hd] - spring
    h_h = d.qfrc_bias[hd] - grav[hd] - (d.qfrc_passive[hd] - spring)

    x_o, xd_o = hand.object_pose(d), hand.object_velocity(d)
    M_o, C_o, N_o = object_terms(hand, x_o, xd_o, m_o, I_o)

    JinvGT = np.linalg.solve(J_h, G.T)            # J_h^-1 G^T: object velocity -> q_dot
    GJinvT = JinvGT.T                              # G J_h^-T
    dX = _rate_of(hand, d, anchors, JinvGT)        # d/dt (J_h^-1 G^T)
    M = M_o + GJinvT @ M_h @ JinvGT
    Cxd = C_o @ xd_o + GJinvT @ h_h + GJinvT @ M_h @ (dX @ xd_o)
    N = N_o + GJinvT @ N_h
    return Composite(M_h=M_h, h_h=h_h, N_h=N_h, J_h=J_h, G=G, M_o=M_o, C_o=C_o, N_o=N_o,
                     M=0.5 * (M + M.T), Cxd=Cxd, N=N, GJinvT=GJinvT, x_o=x_o, xd_o=xd_o)


def _rate_of(hand: Hand, d: mujoco.MjData, anchors, X0, eps: float = 1e-6) -> np.ndarray:
    """Time derivative of J_h^-1 G^T along the current velocity, by central differences of
    the configuration moved forward and back along (q_dot, x_o_dot)."""
    if not np.any(d.qvel):
        return np.zeros_like(X0)
    m = hand.model
    s = hand.scratch()
    out = []
    for sgn in (1.0, -1.0):
        s.qpos[:] = d.qpos
        mujoco.mj_integratePos(m, s.qpos, d.qvel, sgn * eps)
        _kinematics(m, s)
        J, G = grasp_jacobians(hand, s, anchors)
        out.append(np.linalg.solve(J, G.T))
    return (out[0] - out[1]) / (2 * eps)


@dataclass
class GraspTerms:
    """The nominal terms a controller needs at one configuration (no velocities): J_h, G and
    the composite M and N of Eq. (4); what :class:`NominalModel` returns each control step.

    Attributes
    ----------
    J_h : numpy.ndarray
        Hand Jacobian in contact frames, (d_c n_c) x n_q.
    G : numpy.ndarray
        Grasp map, n_x x (d_c n_c).
    M : numpy.ndarray
        M_bar (nominal object), Eq. (5), n_x x n_x.
    N : numpy.ndarray
        N_bar (nominal object), Eq. (5), n_x.
    x_o : numpy.ndarray
        The object pose they were evaluated at (m, rad).
    """

    J_h: np.ndarray
    G: np.ndarray
    M: np.ndarray        #: M_bar (nominal object), Eq. (5)
    N: np.ndarray        #: N_bar (nominal object), Eq. (5)
    x_o: np.ndarray


class NominalModel:
    """The controller's own copy of the hand with the *nominal* object, evaluated at measured
    configurations (joint encoders, object pose, fingertip contact points).

    It never touches the simulation's state: it writes the measured configuration into its own
    MjData.  :meth:`terms` is the lean path of the control loop (kinematics, one Jacobian per
    contact, the mass matrix and gravity at zero velocity); it gives the same J_h, G, M and N
    as :func:`composite_dynamics` at zero velocity (tested), several times faster.

    Parameters
    ----------
    hand : Hand
        The hand-object model (only its ``model`` is used: the nominal model has its own
        MjData, ``self.data``).
    m_o : float, optional
        The nominal object mass, kg (the model's by default).
    I_o : numpy.ndarray, optional
        The nominal body-frame inertia, kg m^2, 3x3 or its diagonal (the model's by default).

    Raises
    ------
    ValueError
        As :func:`object_inertia`.
    """

    def __init__(self, hand: Hand, m_o: float | None = None, I_o=None):
        self.hand = hand
        self.data = mujoco.MjData(hand.model)
        self.m_o, self.I_b = object_inertia(hand, m_o, I_o)
        self._M_o, _, self._N_o = object_terms(hand, np.zeros(hand.n_x), np.zeros(hand.n_x),
                                               self.m_o, self.I_b)
        self._Mfull = np.zeros((hand.model.nv, hand.model.nv))
        self._grav = np.zeros(hand.model.nv)
        self._qpos, self._qvel = self.data.qpos, self.data.qvel    # views on MjData's buffers
        hd = hand.hand_dofs_ix
        # M_h as a view on what mj_fullM writes where the hand's dofs are contiguous (else a copy)
        self._hand_block = (hd, hd) if isinstance(hd, slice) else np.ix_(hand.hand_dofs, hand.hand_dofs)
        self._springs = bool(np.any(hand.model.jnt_stiffness[hand.model.dof_jntid[hand.hand_dofs]]))

    def object_terms(self, x_o):
        """M_o and N_o of the nominal object at pose x_o (constant in 2D)."""
        if self.hand.planar:
            return self._M_o, self._N_o
        M_o, _, N_o = object_terms(self.hand, x_o, np.zeros(6), self.m_o, self.I_b)
        return M_o, N_o

    def terms(self, q, x_o, contacts) -> GraspTerms:
        """J_h, G, M_bar, N_bar at joint angles ``q``, object pose ``x_o`` and the measured
        ``contacts`` (world points and frames, as :meth:`Hand.contacts` gives them).

        Raises
        ------
        ValueError
            When J_h is singular (a finger at a kinematic singularity).
        """
        h, m, d = self.hand, self.hand.model, self.data
        self._qpos[h.hand_qpos_ix] = q
        if h.planar:
            self._qpos[h.object_qpos_ix] = x_o
        else:
            h.set_object_pose(x_o, d)
        self._qvel[:] = 0.0
        _kinematics(m, d)
        mujoco.mj_crb(m, d)
        J_h, G = grasp_jacobians_at(h, d, contacts)
        try:
            JinvGT = fast_solve(J_h, G.T)
        except np.linalg.LinAlgError:
            raise ValueError("J_h is singular at this state (a finger at a kinematic singularity)")
        mujoco.mj_fullM(m, d, self._Mfull)
        mujoco.mj_rne(m, d, 0, self._grav)
        M_h = self._Mfull[self._hand_block]
        N_h = self._grav[h.hand_dofs_ix]
        if self._springs:
            N_h = N_h - hand_spring_torque(h, d)
        M_o, N_o = self.object_terms(x_o)
        X_T = JinvGT.T
        M = M_o + X_T @ M_h @ JinvGT
        return GraspTerms(J_h=J_h, G=G, M=0.5 * (M + M.T), N=N_o + X_T @ N_h, x_o=np.asarray(x_o, float))
