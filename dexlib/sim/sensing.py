"""What is measured: pose noise and delay, the object's contact forces and wrench, the palm
test, and the fingertip readings (normal force, friction use, slip)."""
from __future__ import annotations

import math
from collections import deque

import mujoco
import numpy as np

from dexlib.model import hand as hand_mod

from .scenario import Scenario


def _twist(m, d, body, v: np.ndarray):
    """The body's angular and linear velocity (world frame, at its origin), as MuJoCo gives it
    (into the 6-vector ``v``), as two lists of floats."""
    mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, body, v, 0)
    v = v.tolist()
    return v[:3], v[3:]


def object_contact_forces(h: hand_mod.Hand, d: mujoco.MjData, table: hand_mod.ContactTable | None = None) -> dict:
    """Every contact with the object, read once a step: {its row in ``data.contact``: (sign,
    normal force, tangential force 1, tangential force 2)} in MuJoCo's contact frame (N), the
    sign +1 where the object is geom2 (the force acts on it), -1 where it is geom1.  ``table``:
    :func:`dexlib.model.hand.contact_table` of ``d``, read now if not given.

    Parameters
    ----------
    h : dexlib.model.hand.Hand
        The true hand.
    d : mujoco.MjData
        Its state now.
    table : dexlib.model.hand.ContactTable, optional
        The contact table of ``d``.

    Returns
    -------
    dict
        {contact row: (sign, normal, tangential 1, tangential 2)}.
    """
    out = {}
    if d.ncon:
        m, c6 = h.model, np.zeros(6)
        obj, _ = h.geom_lookup()
        tab = hand_mod.contact_table(d) if table is None else table
        for i, (g1, g2) in enumerate(zip(tab.geom1, tab.geom2)):
            s = 1.0 if g2 in obj else (-1.0 if g1 in obj else 0.0)
            if s != 0.0:
                mujoco.mj_contactForce(m, d, i, c6)
                out[i] = (s, *c6[:3].tolist())
    return out


def object_wrench(h: hand_mod.Hand, d: mujoco.MjData, forces: dict | None = None,
                  table: hand_mod.ContactTable | None = None):
    """Net contact force (N) and moment about the object's centre of mass (N m) on the object,
    world frame, from MuJoCo's contact forces (``forces``: :func:`object_contact_forces`, and
    ``table``, both of the state now in ``d``, read now if not given; for analysis only, like
    Fig. 6c's sensor).

    Parameters
    ----------
    h : dexlib.model.hand.Hand
        The true hand.
    d : mujoco.MjData
        Its state now.
    forces : dict, optional
        :func:`object_contact_forces` of ``d``.
    table : dexlib.model.hand.ContactTable, optional
        The contact table of ``d``.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        The force (N) and the moment (N m), world frame.
    """
    tab = hand_mod.contact_table(d) if table is None and d.ncon else table
    forces = object_contact_forces(h, d, tab) if forces is None else forces
    Fx = Fy = Fz = Tx = Ty = Tz = 0.0
    if forces:
        cx, cy, cz = d.xipos[h.object_body].tolist()
        frames, poss = tab.frame, tab.pos
        # in Python floats: numpy's per-call cost dominates on 3-vectors
        for i, (s, a, b, c) in forces.items():
            r = frames[i]           # rows: normal, tangent 1, tangent 2
            fx = s * (r[0] * a + r[3] * b + r[6] * c)       # the force that acts on geom2
            fy = s * (r[1] * a + r[4] * b + r[7] * c)
            fz = s * (r[2] * a + r[5] * b + r[8] * c)
            px, py, pz = poss[i][0] - cx, poss[i][1] - cy, poss[i][2] - cz
            Fx, Fy, Fz = Fx + fx, Fy + fy, Fz + fz
            Tx, Ty, Tz = Tx + (py * fz - pz * fy), Ty + (pz * fx - px * fz), Tz + (px * fy - py * fx)
    return np.array([Fx, Fy, Fz]), np.array([Tx, Ty, Tz])


def _palm_contact(h, d, palm_geom, table: hand_mod.ContactTable | None = None) -> bool:
    if not d.ncon:
        return False
    obj, _ = h.geom_lookup()
    tab = hand_mod.contact_table(d) if table is None else table
    for g1, g2, dist in zip(tab.geom1, tab.geom2, tab.dist):
        if (g1 == palm_geom and g2 in obj) or (g2 == palm_geom and g1 in obj):
            if dist < 0:
                return True
    return False


class Sensing:
    """Sensing stage: the true state -> what the controller measures.  Pose noise (seeded by
    the scenario; one draw per step, only when ``noise`` is set) and a measurement delay of
    ``delay`` control steps on the object pose and velocity (before the first ``delay`` steps
    the controller sees the start).

    Parameters
    ----------
    sc : Scenario
        The run (its ``noise``, ``seed`` and ``delay``).
    h : dexlib.model.hand.Hand
        The true hand.
    """

    def __init__(self, sc: Scenario, h: hand_mod.Hand):
        nt = 2 if h.planar else 3
        self.rng = np.random.default_rng(sc.seed)
        self.std = np.concatenate([np.full(nt, sc.noise[0]), np.full(h.n_x - nt, sc.noise[1])])
        self.noisy = any(sc.noise)
        self.past = deque(maxlen=sc.delay + 1)

    def object_state(self, x_true: np.ndarray, xd_true: np.ndarray | None):
        """(pose, velocity) as measured this step."""
        x = x_true + self.rng.normal(size=len(x_true)) * self.std if self.noisy else x_true
        self.past.append((x, xd_true))
        return self.past[0]


def contact_readings(h: hand_mod.Hand, d: mujoco.MjData, contacts, slip: np.ndarray, dt: float,
                     forces: dict | None = None):
    """Per fingertip: normal force (N), friction use |f_t| / f_n, and ``slip`` (m) advanced by
    this step's tangential velocity of the tip's material point relative to the object's at
    the contact (so rolling is not slip).  ``forces``: :func:`object_contact_forces` of the
    state now in ``d``, read now if not given.  For analysis only, like Fig. 6c's sensor.

    Parameters
    ----------
    h : dexlib.model.hand.Hand
        The true hand.
    d : mujoco.MjData
        Its state now.
    contacts : list
        The fingertip contacts (:meth:`dexlib.model.hand.Hand.contacts`).
    slip : numpy.ndarray
        Each tip's slip so far, m; advanced in place.
    dt : float
        The step, s.
    forces : dict, optional
        :func:`object_contact_forces` of ``d``.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        Per fingertip the normal force (N) and the friction use.
    """
    m = h.model
    forces = object_contact_forces(h, d) if forces is None else forces
    n_c = len(h.fingers)
    fn, cone = np.zeros(n_c), np.zeros(n_c)
    # in Python floats: numpy's per-call cost dominates on 3-vectors
    v6 = np.zeros(6)
    wo, vo = _twist(m, d, h.object_body, v6)       # the same for every contact
    xpos = d.xpos.tolist()
    po = xpos[h.object_body]
    for c in contacts:
        kk = h.fingers.index(c.finger)
        _, f0, f1, f2 = forces[c.index]            # contacts were read this step
        fn[kk] = f0
        cone[kk] = math.hypot(f1, f2) / f0 if f0 > 0 else 0.0
        tip = h.tip_bodies[kk]
        wt, vt = _twist(m, d, tip, v6)
        p = c.pos.tolist()
        v_rel = [a - b for a, b in zip(_point_velocity(wt, vt, xpos[tip], p),
                                       _point_velocity(wo, vo, po, p))]
        n = c.frame[:, 0].tolist()
        n3 = (n[0], n[1], 0.0) if h.planar else n
        vn = v_rel[0] * n3[0] + v_rel[1] * n3[1] + v_rel[2] * n3[2]
        slip[kk] += math.sqrt(sum((v - vn * u) ** 2 for v, u in zip(v_rel, n3))) * dt
    return fn, cone


def _point_velocity(w, v, origin, p):
    """World velocity (a tuple) of the material point at ``p`` of a body turning at ``w`` and moving
    at ``v`` at ``origin`` (lists of floats): v + w x (p - origin)."""
    rx, ry, rz = p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]
    return (v[0] + w[1] * rz - w[2] * ry, v[1] + w[2] * rx - w[0] * rz, v[2] + w[0] * ry - w[1] * rx)
