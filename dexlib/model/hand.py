"""MuJoCo hand models: named handles, keyframes and fingertip contacts.

A :class:`Hand` wraps a model with a body named ``object`` and fingertip geoms named
``tip_<finger>``.  The object is either planar (joints slide x, slide y, hinge z: pose
x_o = (x, y, theta), n_x = 3, contact dimension d_c = 2) or free (pose: position and Z-Y-X
Euler angles, n_x = 6, d_c = 3).  Every other joint is a hand joint.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from dexlib.paths import MODELS

PLANAR_HAND = MODELS / "planar_hand.xml"
HAND_3D = MODELS / "hand3d.xml"


@dataclass
class Contact:
    """One fingertip-object contact, in world coordinates.

    ``frame`` holds the contact frame as columns: the normal (pointing from the fingertip into
    the object, the direction in which the finger pushes) first, then the tangents.  In 2D the
    frame is 2x2 in the plane; in 3D 3x3.

    Attributes
    ----------
    finger : str
        The finger's name (its fingertip geom is ``tip_<finger>``).
    pos : numpy.ndarray
        The contact point, world coordinates, shape (3,), m.
    frame : numpy.ndarray
        The contact frame as columns, normal first: (d_c, d_c), 2x2 in the plane, 3x3 in 3D.
    dist : float
        MuJoCo's signed distance between the fingertip and the object, m (negative:
        penetration).
    index : int
        Its row in ``data.contact`` when it was read (-1: not from MuJoCo).
    """

    finger: str
    pos: np.ndarray
    frame: np.ndarray
    dist: float
    index: int = -1      #: its row in ``data.contact`` when it was read (-1: not from MuJoCo)


@dataclass
class ContactTable:
    """MuJoCo's contact arrays of one state (``data.contact``), read once, as lists of Python
    numbers: what the control loop's readers of one step share (numpy's per-call cost
    dominates on these few rows).

    Attributes
    ----------
    geom1, geom2 : list of int
        Per row, the two geoms in contact (MuJoCo's normal points from geom1 to geom2).
    dist : list of float
        Per row, the signed distance, m (negative: penetration).
    frame : list of list of float
        Per row, the 9 entries of the frame (rows: normal, tangent 1, tangent 2).
    pos : list of list of float
        Per row, the contact point (world, m).
    """

    geom1: list
    geom2: list
    dist: list
    frame: list      #: per row, the 9 entries of the frame (rows: normal, tangent 1, tangent 2)
    pos: list        #: per row, the contact point (world, m)


def contact_table(d: mujoco.MjData) -> ContactTable:
    """:class:`ContactTable` of the state in ``d``.

    Parameters
    ----------
    d : mujoco.MjData
        A state after collision detection (``mj_forward`` or a step).

    Returns
    -------
    ContactTable
        Its ``data.contact`` rows, as lists of Python numbers.
    """
    con = d.contact
    return ContactTable(con.geom1.tolist(), con.geom2.tolist(), con.dist.tolist(),
                        con.frame.tolist(), con.pos.tolist())


def contiguous(index: np.ndarray):
    """``slice(a, b)`` when ``index`` is a run a, a + 1, ..., b - 1, else ``index`` itself: the
    same entries, a view (no copy) where it can be.

    Parameters
    ----------
    index : numpy.ndarray
        Integer indices (into ``qpos`` or ``qvel``, say).

    Returns
    -------
    slice or numpy.ndarray
        ``slice(a, b)`` for a contiguous run, else ``index`` as an int array.
    """
    index = np.asarray(index, int)
    if index.size and np.array_equal(index, np.arange(index[0], index[0] + index.size)):
        return slice(int(index[0]), int(index[0]) + index.size)
    return index


@dataclass
class Hand:
    """A hand-object MuJoCo model with the named handles the rest of dexlib needs.

    Built by :func:`load` or :func:`from_model`.  After construction ``hand_dofs_ix``,
    ``hand_qpos_ix``, ``object_dofs_ix`` and ``object_qpos_ix`` hold the same indices as the
    index arrays, as slices where they are contiguous (:func:`contiguous`).

    Attributes
    ----------
    model : mujoco.MjModel
        The model.
    data : mujoco.MjData
        Its state: the one the methods read and write when given no ``data``.
    planar : bool
        Whether the object is planar (slide x, slide y, hinge z) rather than free.
    object_body : int
        The id of the body ``object``.
    object_geoms : list of int
        The geoms of the object body.
    fingers : list of str
        The fingers' names, in the order of their ``tip_<finger>`` geoms in the model.
    tip_geoms : list of int
        The fingertip geoms, in finger order.
    tip_bodies : list of int
        The bodies of the fingertip geoms, in finger order.
    object_dofs : numpy.ndarray
        The object's dof indices (into ``qvel``): 3 planar, 6 free.
    object_qpos : numpy.ndarray
        The object's ``qpos`` indices: 3 planar, 7 free (position, then quaternion).
    hand_dofs : numpy.ndarray
        The hand joints' dof indices (into ``qvel``).
    hand_qpos : numpy.ndarray
        The hand joints' ``qpos`` indices.
    path : Path or None
        The XML file it was loaded from (None for a model built in memory).
    _scratch : mujoco.MjData or None
        Internal: the MjData :meth:`scratch` returns, made on first use.
    _geom_lookup : tuple or None
        Internal: what :meth:`geom_lookup` returns, made on first use.
    n_x : int
        Dimension of the object's pose (3 in 2D, 6 in 3D).
    d_c : int
        Dimension of one contact force (2 in 2D, 3 in 3D).
    n_q : int
        Number of hand joints.
    """

    model: mujoco.MjModel
    data: mujoco.MjData
    planar: bool
    object_body: int
    object_geoms: list[int]
    fingers: list[str]
    tip_geoms: list[int]
    tip_bodies: list[int]
    object_dofs: np.ndarray
    object_qpos: np.ndarray
    hand_dofs: np.ndarray
    hand_qpos: np.ndarray
    path: Path | None = None
    _scratch: mujoco.MjData = field(default=None, repr=False)
    _geom_lookup: tuple = field(default=None, repr=False)

    def __post_init__(self):
        # The same entries as the index arrays, as slices where they are contiguous: a view
        # instead of numpy's fancy-indexing copy, on the control loop's path.
        self.hand_dofs_ix, self.hand_qpos_ix = contiguous(self.hand_dofs), contiguous(self.hand_qpos)
        self.object_dofs_ix, self.object_qpos_ix = contiguous(self.object_dofs), contiguous(self.object_qpos)

    @property
    def n_x(self) -> int:
        """Dimension of the object's pose (3 in 2D, 6 in 3D)."""
        return 3 if self.planar else 6

    @property
    def d_c(self) -> int:
        """Dimension of one contact force (2 in 2D, 3 in 3D)."""
        return 2 if self.planar else 3

    @property
    def n_q(self) -> int:
        """Number of hand joints."""
        return len(self.hand_dofs)

    def geom_lookup(self):
        """(object geoms as a set, tip geom -> finger index), made once."""
        if self._geom_lookup is None:
            self._geom_lookup = (set(self.object_geoms), {g: k for k, g in enumerate(self.tip_geoms)})
        return self._geom_lookup

    def scratch(self) -> mujoco.MjData:
        """An MjData for internal evaluations that must not disturb :attr:`data`."""
        if self._scratch is None:
            self._scratch = mujoco.MjData(self.model)
        return self._scratch

    def reset(self, key: str = "grasp", data: mujoco.MjData | None = None) -> mujoco.MjData:
        """Reset ``data`` (default :attr:`data`) to keyframe ``key`` (qpos, qvel and ctrl)."""
        d = self.data if data is None else data
        kid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_KEY, key)
        if kid < 0:
            raise ValueError(f"model has no keyframe named {key!r}")
        mujoco.mj_resetDataKeyframe(self.model, d, kid)
        mujoco.mj_forward(self.model, d)
        return d

    # -- object pose --------------------------------------------------------------------
    def object_pose(self, data: mujoco.MjData | None = None) -> np.ndarray:
        """Object pose x_o: (x, y, theta) in 2D; (p, E) with Z-Y-X Euler angles E in 3D."""
        d = self.data if data is None else data
        q = d.qpos[self.object_qpos_ix]
        if self.planar:
            return q.copy()
        return np.concatenate([q[:3], quat_to_euler_zyx(q[3:7])])

    def object_velocity(self, data: mujoco.MjData | None = None) -> np.ndarray:
        """Object velocity x_o_dot in the pose parameterization (Euler rates in 3D)."""
        d = self.data if data is None else data
        v = d.qvel[self.object_dofs_ix]
        if self.planar:
            return v.copy()
        E = quat_to_euler_zyx(d.qpos[self.object_qpos][3:7])
        # MuJoCo's free joint gives the angular velocity in the body frame: omega_b = Q_E E_dot.
        return np.concatenate([v[:3], np.linalg.solve(Q_euler(E), v[3:6])])

    def set_object_pose(self, x_o, data: mujoco.MjData | None = None) -> None:
        """Write the object pose x_o (in the pose parameterization) into ``data.qpos``."""
        d = self.data if data is None else data
        x_o = np.asarray(x_o, float)
        if self.planar:
            d.qpos[self.object_qpos_ix] = x_o
        else:
            d.qpos[self.object_qpos] = np.concatenate([x_o[:3], euler_zyx_to_quat(x_o[3:6])])

    # -- contacts -----------------------------------------------------------------------
    def contacts(self, data: mujoco.MjData | None = None, require_all: bool = True,
                 table: ContactTable | None = None) -> list[Contact]:
        """Fingertip-object contacts of the current state, one per finger, in finger order
        (``table``: :func:`contact_table` of ``data``, read now if not given).

        Raises
        ------
        ValueError
            When ``require_all`` and some finger does not touch the object.
        """
        d = self.data if data is None else data
        found: dict[int, Contact] = {}
        if d.ncon:
            obj, tip_of = self.geom_lookup()
            tab = contact_table(d) if table is None else table
            dists, frames = tab.dist, tab.frame
            for i, (g1, g2) in enumerate(zip(tab.geom1, tab.geom2)):
                if g1 in tip_of and g2 in obj:
                    k, sign = tip_of[g1], 1.0
                elif g2 in tip_of and g1 in obj:
                    k, sign = tip_of[g2], -1.0
                else:
                    continue
                if k in found and not dists[i] < found[k].dist:
                    continue
                # MuJoCo's frame rows are the normal (from geom1 to geom2), then the tangents;
                # ours points from the tip into the object.  In Python floats (numpy's per-call
                # cost dominates on 3-vectors); the same numbers as numpy's, bit for bit.
                r = frames[i]
                n = [sign * r[0], sign * r[1], sign * r[2]]
                if self.planar:
                    nn = math.sqrt(n[0] * n[0] + n[1] * n[1])
                    a, b = n[0] / nn, n[1] / nn
                    frame = np.array([[a, -b], [b, a]])
                else:
                    t1 = [sign * r[3], sign * r[4], sign * r[5]]
                    c = cross3(n, t1)
                    frame = np.array([[n[0], t1[0], c[0]], [n[1], t1[1], c[1]], [n[2], t1[2], c[2]]])
                found[k] = Contact(self.fingers[k], np.array(tab.pos[i]), frame, dists[i], i)
        if require_all and len(found) < len(self.fingers):
            missing = [self.fingers[k] for k in range(len(self.fingers)) if k not in found]
            raise ValueError(
                f"state has {len(found)} fingertip contacts for {len(self.fingers)} fingers; "
                f"no contact between the object and tip(s) {missing}")
        return [found[k] for k in sorted(found)]


def load(path: str | Path) -> Hand:
    """Load a hand-object model and resolve its named handles.

    Parameters
    ----------
    path : str or Path
        The MuJoCo XML file (``planar_hand.xml`` or ``hand3d.xml`` in :data:`dexlib.paths.MODELS`).

    Returns
    -------
    Hand
        The model with its named handles.

    Raises
    ------
    FileNotFoundError
        When there is no file at ``path`` (named, before MuJoCo's parser sees it).
    ValueError
        When the model has no body ``object``, no ``tip_<finger>`` geoms, an object
        joint layout that is neither planar (slide x, slide y, hinge z) nor free, or too few
        fingertips for its joints (J_h must be square).
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no MuJoCo model at {path}: the package's models are "
                                f"{sorted(p.name for p in MODELS.glob('*.xml'))} in models/")
    model = mujoco.MjModel.from_xml_path(str(path))
    return from_model(model, path)


def from_model(model: mujoco.MjModel, path: Path | None = None) -> Hand:
    """Like :func:`load`, for a model already in memory.

    Parameters
    ----------
    model : mujoco.MjModel
        A hand-object model: a body ``object`` and fingertip geoms ``tip_<finger>``.
    path : Path, optional
        The file it came from: kept as :attr:`Hand.path` and named in the errors.

    Returns
    -------
    Hand
        The model with its named handles and a fresh MjData.

    Raises
    ------
    ValueError
        When the model has no body ``object`` (or one without a geom, or of non-positive mass),
        no ``tip_<finger>`` geoms, an object joint layout that is neither planar (slide x,
        slide y, hinge z) nor free, a hand joint that is neither hinge nor slide, or too few
        fingertips for its joints (J_h must be square).
    """
    name = path.name if path is not None else "model"
    obj = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "object")
    if obj < 0:
        raise ValueError(f"{name} has no body named 'object'")
    if model.body_mass[obj] <= 0:
        raise ValueError(f"{name}: the object's mass must be positive, got {model.body_mass[obj]}")
    tips = []
    for g in range(model.ngeom):
        gname = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or ""
        if gname.startswith("tip_"):
            tips.append((gname[4:], g))
    if not tips:
        raise ValueError(f"{name} has no fingertip geoms named 'tip_<finger>'")
    object_geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == obj]
    if not object_geoms:
        raise ValueError(f"{name}: body 'object' has no geom to touch")

    jnts = [j for j in range(model.njnt) if model.jnt_bodyid[j] == obj]
    types = [int(model.jnt_type[j]) for j in jnts]
    J = mujoco.mjtJoint
    J_FREE, J_SLIDE, J_HINGE = int(J.mjJNT_FREE), int(J.mjJNT_SLIDE), int(J.mjJNT_HINGE)
    if types == [J_FREE]:
        planar = False
    elif types == [J_SLIDE, J_SLIDE, J_HINGE]:
        ax = model.jnt_axis[jnts]
        if not np.allclose(ax, np.eye(3)[[0, 1, 2]]):
            raise ValueError(f"{name}: planar object joints must be slide x, slide y, hinge z")
        planar = True
    else:
        raise ValueError(f"{name}: object joints must be one free joint or slide x, slide y, hinge z")
    ndof, nqp = (1, 1) if planar else (6, 7)
    obj_dofs = np.concatenate([model.jnt_dofadr[j] + np.arange(ndof) for j in jnts])
    obj_qpos = np.concatenate([model.jnt_qposadr[j] + np.arange(nqp) for j in jnts])
    hand_j = [j for j in range(model.njnt) if j not in jnts]
    if any(int(model.jnt_type[j]) not in (J_HINGE, J_SLIDE) for j in hand_j):
        raise ValueError(f"{name}: hand joints must be hinge or slide joints")
    hand_dofs = np.array([model.jnt_dofadr[j] for j in hand_j], int)
    hand_qpos = np.array([model.jnt_qposadr[j] for j in hand_j], int)
    d_c, n_x = (2, 3) if planar else (3, 6)
    if d_c * len(tips) != len(hand_j) or d_c * len(tips) < n_x:
        raise ValueError(f"{name}: {len(tips)} fingertip(s) {[t[0] for t in tips]} with {len(hand_j)} hand "
                         f"joints: the grasp needs d_c x fingertips = hand joints (a square hand Jacobian "
                         f"J_h, d_c = {d_c}) and at least {n_x} contact force components to hold the object")
    return Hand(model=model, data=mujoco.MjData(model), planar=planar, object_body=obj,
                object_geoms=object_geoms, fingers=[t[0] for t in tips],
                tip_geoms=[t[1] for t in tips],
                tip_bodies=[int(model.geom_bodyid[t[1]]) for t in tips],
                object_dofs=obj_dofs, object_qpos=obj_qpos, hand_dofs=hand_dofs,
                hand_qpos=hand_qpos, path=path)


def cross3(a, b) -> np.ndarray:
    """a x b for 3-vectors (np.cross costs ~30 us a call on this machine; this ~2)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


# -- Z-Y-X Euler angles ---------------------------------------------------------------------
# E = (phi, theta, psi) about X, Y, Z (the RX, RY, RZ channels), R = Rz(psi) Ry(theta) Rx(phi).

def euler_zyx_to_R(E) -> np.ndarray:
    """Rotation matrix of Z-Y-X Euler angles E = (phi, theta, psi).

    Parameters
    ----------
    E : array_like
        (phi, theta, psi), the angles about X, Y and Z, rad.

    Returns
    -------
    numpy.ndarray
        R = Rz(psi) Ry(theta) Rx(phi), 3x3.
    """
    phi, th, psi = E
    cx, sx, cy, sy, cz, sz = np.cos(phi), np.sin(phi), np.cos(th), np.sin(th), np.cos(psi), np.sin(psi)
    Rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    Ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    Rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    return Rz @ Ry @ Rx


def euler_zyx_to_quat(E) -> np.ndarray:
    """MuJoCo quaternion (w, x, y, z) of Z-Y-X Euler angles.

    Parameters
    ----------
    E : array_like
        (phi, theta, psi), rad.

    Returns
    -------
    numpy.ndarray
        The unit quaternion (w, x, y, z), shape (4,).
    """
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, euler_zyx_to_R(E).ravel())
    return q


def quat_to_euler_zyx(quat) -> np.ndarray:
    """Z-Y-X Euler angles (phi, theta, psi) of a MuJoCo quaternion.

    Parameters
    ----------
    quat : array_like
        A unit quaternion (w, x, y, z).

    Returns
    -------
    numpy.ndarray
        (phi, theta, psi), rad, with theta in [-pi/2, pi/2].
    """
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, np.asarray(quat, float))
    R = R.reshape(3, 3)
    th = -np.arcsin(np.clip(R[2, 0], -1.0, 1.0))
    return np.array([np.arctan2(R[2, 1], R[2, 2]), th, np.arctan2(R[1, 0], R[0, 0])])


def Q_euler(E) -> np.ndarray:
    """Q_E of Eq. (9): body-frame angular velocity omega_b = Q_E E_dot for Z-Y-X angles.

    Parameters
    ----------
    E : array_like
        (phi, theta, psi), rad (psi does not enter).

    Returns
    -------
    numpy.ndarray
        Q_E, 3x3.
    """
    phi, th, _ = E
    return np.array([[1.0, 0.0, -np.sin(th)],
                     [0.0, np.cos(phi), np.sin(phi) * np.cos(th)],
                     [0.0, -np.sin(phi), np.cos(phi) * np.cos(th)]])


def hold_test(hand: Hand, seconds: float = 2.0, key: str = "grasp") -> dict:
    """Reset to ``key``, hold its ``ctrl`` constant for ``seconds`` and measure what moved.

    Parameters
    ----------
    hand : Hand
        The model (simulated on a fresh MjData: ``hand.data`` is not changed).
    seconds : float
        How long to hold, s.
    key : str
        The keyframe to start from.

    Returns
    -------
    dict
        ``drift`` (largest distance of the object's centre from its start, m), ``rot_drift``
        (largest rotation, rad), ``min_contacts`` (fewest fingertips touching the object at any
        step), ``slip`` (largest displacement of a contact point on the object's surface, m).

    Raises
    ------
    ValueError
        When the model has no keyframe ``key``, or a finger does not touch the object there.
    """
    m = hand.model
    d = mujoco.MjData(m)
    hand.reset(key, d)
    p0 = d.xpos[hand.object_body].copy()
    R0 = d.xmat[hand.object_body].reshape(3, 3).copy()
    c0 = {c.finger: _in_object(hand, d, c.pos) for c in hand.contacts(d)}
    drift = rot = slip = 0.0
    min_contacts = len(hand.fingers)
    for _ in range(int(round(seconds / m.opt.timestep))):
        mujoco.mj_step(m, d)
        drift = max(drift, np.linalg.norm(d.xpos[hand.object_body] - p0))
        R = d.xmat[hand.object_body].reshape(3, 3)
        rot = max(rot, np.arccos(np.clip((np.trace(R0.T @ R) - 1) / 2, -1, 1)))
        cs = hand.contacts(d, require_all=False)
        min_contacts = min(min_contacts, len(cs))
        for c in cs:
            slip = max(slip, np.linalg.norm(_in_object(hand, d, c.pos) - c0[c.finger]))
    return dict(drift=drift, rot_drift=rot, min_contacts=min_contacts, slip=slip)


def _in_object(hand: Hand, d: mujoco.MjData, p) -> np.ndarray:
    """A world point in the object's body frame."""
    return d.xmat[hand.object_body].reshape(3, 3).T @ (p - d.xpos[hand.object_body])
