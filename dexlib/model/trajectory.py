"""Kinematic grasp trajectories: the object follows a reference, the fingertips stay on their
contact points (Eq. 2), and the composite terms and d_LTI (Eq. 20) are evaluated along it."""
from __future__ import annotations

import mujoco
import numpy as np
import pandas as pd

from .dynamics import anchor_contacts, composite_dynamics
from .hand import Contact, Hand, Q_euler
from .lft import Uncertainty, d_LTI
from .reference import Motion


def _anchored_contacts(hand: Hand, d, anchors) -> list[Contact]:
    R_o = d.xmat[hand.object_body].reshape(3, 3)
    out = []
    for k, (_, p_obj, F_obj) in enumerate(anchors):
        F = R_o @ F_obj
        frame = F[:2, :2] if hand.planar else F
        out.append(Contact(hand.fingers[k], d.xpos[hand.object_body] + R_o @ p_obj, frame, 0.0))
    return out


def track_anchors(hand: Hand, d, anchors, iters: int = 50, tol: float = 1e-12) -> None:
    """Move the hand joints (in place) so that each fingertip's anchored point meets the
    object's anchored point (damped least squares, at most ``iters`` steps).

    Parameters
    ----------
    hand : Hand
        The hand-object model.
    d : mujoco.MjData
        The state: its hand joints are moved, the object's pose is kept.
    anchors : list of tuple
        The contacts fixed on both bodies (:func:`dexlib.model.dynamics.anchor_contacts`).
    iters : int
        Most least-squares steps.
    tol : float
        Stop when the squared anchor error is below it, m^2.

    Raises
    ------
    RuntimeError
        When the fingers cannot follow (out of reach).
    """
    m = hand.model
    jacp = np.zeros((3, m.nv))
    dim = 2 if hand.planar else 3
    for _ in range(iters):
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        R_o = d.xmat[hand.object_body].reshape(3, 3)
        err, rows = [], []
        for k, (p_tip, p_obj, _) in enumerate(anchors):
            b = hand.tip_bodies[k]
            pt = d.xpos[b] + d.xmat[b].reshape(3, 3) @ p_tip
            po = d.xpos[hand.object_body] + R_o @ p_obj
            mujoco.mj_jac(m, d, jacp, None, pt, b)
            err.append((po - pt)[:dim])
            rows.append(jacp[:dim, hand.hand_dofs].copy())
        e, J = np.concatenate(err), np.vstack(rows)
        if e @ e < tol:
            return
        d.qpos[hand.hand_qpos] += np.linalg.solve(J.T @ J + 1e-10 * np.eye(J.shape[1]), J.T @ e)
    raise RuntimeError(f"fingers cannot follow the object (anchor error {np.sqrt(e @ e):.2e} m)")


def follow_reference(hand: Hand, motion: Motion, unc: Uncertainty, true_delta=(-0.5, 1.0),
                     key: str = "grasp") -> pd.DataFrame:
    """Composite nominal inertia and d_LTI (Eq. 20) along a reference motion of the object.

    Starts from keyframe ``key``; at each time the object is put at ``motion.x`` and the fingers
    follow by inverse kinematics; velocities obey Eq. (2).  ``true_delta`` = (delta_m,
    delta_I) is the true object's normalized deviation: the default (-0.5, 1) is the paper's
    -20% mass, +50% MoI for the 40% / 50% box.

    Parameters
    ----------
    hand : Hand
        The hand-object model (a fresh MjData is used: ``hand.data`` is not changed).
    motion : dexlib.model.reference.Motion
        The times and the object's reference pose, rate and acceleration at them (as
        :func:`dexlib.model.reference.min_jerk` gives them).
    unc : Uncertainty
        The nominal object and its ranges.
    true_delta : tuple of float
        (delta_m, delta_I), the true object's normalized deviation (+-1: the box's edge).
    key : str
        The keyframe to start from.

    Returns
    -------
    pandas.DataFrame
        Columns ``t``, ``x_o[i]``, ``d_LTI[i]`` (N or N m), ``M_bar[i,j]``.

    Raises
    ------
    RuntimeError
        When the fingers cannot follow the reference (:func:`track_anchors`).
    ValueError
        When a finger does not touch the object at ``key`` or J_h is singular.
    """
    d = mujoco.MjData(hand.model)
    hand.reset(key, d)
    anchors = anchor_contacts(hand, d, hand.contacts(d))
    m_nom, I_nom = unc.m_nom, unc.I_nom
    I_b = np.diag(np.resize(I_nom, 3))  # in 2D only I_zz enters
    comp_eq = composite_dynamics(hand, d, m_o=m_nom, I_o=I_b)
    M_eq = comp_eq.M
    dm, dI = true_delta
    g = np.linalg.norm(hand.model.opt.gravity)
    t, x_ref, xd_ref, xdd_ref = motion.t, motion.x, motion.xd, motion.xdd
    rows = []
    for k in range(len(t)):
        hand.set_object_pose(x_ref[k], d)
        track_anchors(hand, d, anchors)
        mujoco.mj_kinematics(hand.model, d)
        mujoco.mj_comPos(hand.model, d)
        contacts = _anchored_contacts(hand, d, anchors)
        comp0 = composite_dynamics(hand, d, m_o=m_nom, I_o=I_b, contacts=contacts)
        # Eq. (2): joint rates that keep the contacts while the object moves at xd_ref
        qd = np.linalg.solve(comp0.J_h, comp0.G.T @ xd_ref[k])
        d.qvel[:] = 0.0
        d.qvel[hand.hand_dofs] = qd
        obj_v = xd_ref[k].copy()
        if not hand.planar:
            obj_v[3:] = Q_euler(x_ref[k][3:]) @ xd_ref[k][3:]
        d.qvel[hand.object_dofs] = obj_v
        mujoco.mj_forward(hand.model, d)
        comp = composite_dynamics(hand, d, m_o=m_nom, I_o=I_b, contacts=contacts)
        E = None if hand.planar else x_ref[k][3:]
        Mt = unc.M_tilde_o(dm, np.full(np.size(I_nom), dI), E)
        Nt = np.zeros(hand.n_x)
        Nt[1 if hand.planar else 2] = dm * unc.delta_m_max * g
        dl = d_LTI(comp.M, M_eq, xdd_ref[k], Mt, Nt)
        row = {"t": t[k]}
        row.update({f"x_o[{i}]": v for i, v in enumerate(x_ref[k])})
        row.update({f"d_LTI[{i}]": v for i, v in enumerate(dl)})
        row.update({f"M_bar[{i},{j}]": comp.M[i, j] for i in range(hand.n_x) for j in range(hand.n_x)})
        rows.append(row)
    return pd.DataFrame(rows)


def spectrum(t, x):
    """One-sided amplitude spectrum of uniformly sampled signal(s): (frequency in Hz,
    amplitude), columns per signal.

    Parameters
    ----------
    t : numpy.ndarray
        The sample times, uniform, s.
    x : array_like
        The signal(s): len(t), or (len(t), k) with one column per signal.

    Returns
    -------
    f : numpy.ndarray
        The frequencies, Hz.
    A : numpy.ndarray
        The amplitudes, (len(f), k), in the units of ``x``.
    """
    t = np.asarray(t)
    x = np.atleast_2d(np.asarray(x, float).T).T
    dt = t[1] - t[0]
    X = np.fft.rfft(x, axis=0) / len(t)
    A = np.abs(X)
    A[1:] *= 2
    return np.fft.rfftfreq(len(t), dt), A


def spectrum_share_below(t, x, f_max: float) -> np.ndarray:
    """Share of each signal's spectral energy (:func:`spectrum`) below ``f_max`` Hz.

    Parameters
    ----------
    t : numpy.ndarray
        The sample times, uniform, s.
    x : array_like
        The signal(s): len(t), or (len(t), k).
    f_max : float
        The frequency, Hz.

    Returns
    -------
    numpy.ndarray
        Per signal, the share in [0, 1], shape (k,).
    """
    f, A = spectrum(t, x)
    return (A[f < f_max] ** 2).sum(axis=0) / (A ** 2).sum(axis=0)
