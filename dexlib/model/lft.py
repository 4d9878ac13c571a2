"""The uncertain model of Sec. III: nominal/uncertain split (5), feedback linearization (13),
the LFT of the mass / moment-of-inertia uncertainty (9)-(12), (14)-(15), and d_LTI (20).

State x = [x_o; x_o_dot] (2 n_x), Delta = diag(delta_m I, delta_I1, ...) with real
delta in [-1, 1].  After feedback linearization with the nominal model,

    x_dot = A x + L_1 w + B_F (u + d)
    z     = R_1 A x + R_1 L_1 w + R_1 B_F (u + d)                   (15)
    y     = [I, 0] x,        w = Delta z
"""
from __future__ import annotations

from dataclasses import dataclass, fields
from itertools import product
from pathlib import Path

import control as ct
import numpy as np

from dexlib.io.atomic import atomic_write
from dexlib.robust import uncertain as U

from .dynamics import Composite, object_inertia
from .hand import Q_euler


@dataclass(frozen=True)
class Uncertainty:
    """Nominal object parameters and their maximal uncertainties (Eq. 5, Sec. VI-A).

    Attributes
    ----------
    m_nom : float
        Nominal mass, kg.
    I_nom : numpy.ndarray
        Nominal principal moments (I_zz alone in 2D), kg m^2.
    frac_m : float
        Delta m / m_nom (paper: 40%).
    frac_I : float
        Delta I / I_nom (paper: 50%).
    planar : bool
        Whether the object is planar (one moment, I_zz).
    delta_m_max : float
        Delta m, kg.
    delta_I_max : numpy.ndarray
        Delta I (per principal axis), kg m^2.
    dM : numpy.ndarray
        Maximal uncertainty of each diagonal entry of Delta, in blk order (kg, kg m^2).
    blk : numpy.ndarray
        MATLAB-style block structure: delta_m repeated (2x in 2D, 3x in 3D), then each
        delta_I, all real.

    Raises
    ------
    ValueError
        For a non-positive nominal mass or moment, or a relative uncertainty outside [0, 1).
    """

    m_nom: float            #: nominal mass, kg
    I_nom: np.ndarray       #: nominal principal moments (I_zz alone in 2D), kg m^2
    frac_m: float = 0.4     #: Delta m / m_nom (paper: 40%)
    frac_I: float = 0.5     #: Delta I / I_nom (paper: 50%)

    def __post_init__(self):
        if not self.m_nom > 0:
            raise ValueError(f"nominal mass must be positive, got {self.m_nom}")
        if np.any(np.asarray(self.I_nom) <= 0):
            raise ValueError(f"nominal moments of inertia must be positive, got {self.I_nom}")
        if not (0 <= self.frac_m < 1 and 0 <= self.frac_I < 1):
            raise ValueError("relative uncertainties must lie in [0, 1): beyond 100% the mass or "
                             f"MoI could vanish (frac_m = {self.frac_m}, frac_I = {self.frac_I})")

    @property
    def planar(self) -> bool:
        """Whether the object is planar (one moment, I_zz)."""
        return np.size(self.I_nom) == 1

    @property
    def delta_m_max(self) -> float:
        """Delta m, kg."""
        return self.frac_m * self.m_nom

    @property
    def delta_I_max(self) -> np.ndarray:
        """Delta I (per principal axis), kg m^2."""
        return self.frac_I * np.atleast_1d(np.asarray(self.I_nom, float))

    @property
    def dM(self) -> np.ndarray:
        """Maximal uncertainty of each diagonal entry of Delta, in blk order."""
        nt = 2 if self.planar else 3
        return np.concatenate([np.full(nt, self.delta_m_max), self.delta_I_max])

    @property
    def blk(self) -> np.ndarray:
        """MATLAB-style block structure: delta_m repeated (2x in 2D, 3x in 3D), then each
        delta_I, all real."""
        nt = 2 if self.planar else 3
        return np.array([[-nt, 0]] + [[-1, 0]] * np.size(self.I_nom))

    def Delta(self, delta_m: float, delta_I) -> np.ndarray:
        """Delta = diag(delta_m I, delta_I...) for normalized real delta in [-1, 1]."""
        nt = 2 if self.planar else 3
        return np.diag(np.concatenate([np.full(nt, delta_m), np.atleast_1d(delta_I)]))

    def M_tilde_o(self, delta_m: float, delta_I, E=None) -> np.ndarray:
        """Object inertia uncertainty M~_o for a given delta (Euler parameterization in 3D)."""
        D = self.Delta(delta_m, delta_I) @ np.diag(self.dM)
        if self.planar:
            return D
        Q = np.eye(6)
        Q[3:, 3:] = Q_euler(np.zeros(3) if E is None else E)
        return Q.T @ D @ Q


def uncertainty_of(hand, frac_m: float = 0.4, frac_I: float = 0.5) -> Uncertainty:
    """Nominal parameters taken from the hand's model (its object is the nominal object).

    Parameters
    ----------
    hand : Hand
        The hand-object model (:func:`dexlib.model.hand.load`).
    frac_m : float
        Delta m / m_nom (paper: 40%).
    frac_I : float
        Delta I / I_nom (paper: 50%).

    Returns
    -------
    Uncertainty
        The model's object mass and principal moments (I_zz alone in 2D) with these ranges.

    Raises
    ------
    ValueError
        As :func:`dexlib.model.dynamics.object_inertia` and :class:`Uncertainty`.
    """
    m_o, I_b = object_inertia(hand)
    I_nom = np.array([I_b[2, 2]]) if hand.planar else np.diag(I_b).copy()
    return Uncertainty(m_o, I_nom, frac_m, frac_I)


def feedback_linearize(comp: Composite, u) -> np.ndarray:
    """Eq. (13): F = (M_aug^-1 B_F)^+ [M_aug^-1 C_aug x + M_aug^-1 N_aug + B_F u].

    With M_aug = diag(I, M_bar) the pseudo-inverse is [0, M_bar], so F = M_bar u + C_bar x_dot
    + N_bar, with ``comp`` the *nominal* composite terms (object terms from the nominal mass
    and MoI).

    Parameters
    ----------
    comp : Composite
        The nominal composite terms (:func:`dexlib.model.dynamics.composite_dynamics` with the
        nominal mass and MoI).
    u : array_like
        The acceleration command, n_x (m/s^2, rad/s^2).

    Returns
    -------
    numpy.ndarray
        F, the desired object wrench, n_x (N, N m).
    """
    return comp.M @ np.asarray(u, float) + comp.Cxd + comp.N


#: The matrices of Eq. (15), in the order a plant file stores them.
MATRICES = ("A", "B1", "B2", "C1", "D11", "D12", "C2")


@dataclass(frozen=True, eq=False)
class Plant:
    """Eq. (15) at the equilibrium, with what the design and the checks need to know about it.

    ``B1 = L_1``, ``B2 = B_F``, ``C1 = R_1 A``, ``D11 = R_1 L_1``, ``D12 = R_1 B_F``, ``C2 = [I, 0]``
    (:func:`uncertain_plant`); the uncertainty's structure ``blk`` (real, delta_m repeated per
    translation, then one delta_I per moment), the nominal composite inertia ``M_nom``, the
    uncertainty's scales ``dM`` and its object (``m_nom``, ``I_nom``, ``frac_m``, ``frac_I``);
    a saved plant (:func:`load_plant`) also has the equilibrium (``q_eq``, ``x_eq``).

    Attributes
    ----------
    A : numpy.ndarray
        The double integrator, 2 n_x x 2 n_x.
    B1 : numpy.ndarray
        L_1, 2 n_x x n_w (n_w = len(dM), the size of Delta).
    B2 : numpy.ndarray
        B_F, 2 n_x x n_x.
    C1 : numpy.ndarray
        R_1 A, n_w x 2 n_x.
    D11 : numpy.ndarray
        R_1 L_1, n_w x n_w.
    D12 : numpy.ndarray
        R_1 B_F, n_w x n_x.
    C2 : numpy.ndarray
        [I, 0], n_x x 2 n_x.
    M_nom : numpy.ndarray
        The nominal composite inertia at the grasp, n_x x n_x (kg, kg m^2).
    dM : numpy.ndarray
        The uncertainty's scales: the maximal uncertainty of each diagonal entry of Delta,
        in blk order (kg, kg m^2).
    blk : numpy.ndarray
        The uncertainty's structure, MATLAB rows: delta_m repeated per translation, then one
        delta_I per moment, all real.
    m_nom : float
        The nominal mass, kg (a 0-d array when loaded).
    I_nom : numpy.ndarray
        The nominal principal moments (I_zz alone in 2D), kg m^2.
    frac_m : float
        Delta m / m_nom.
    frac_I : float
        Delta I / I_nom.
    q_eq : numpy.ndarray or None
        The hand's joint angles at the equilibrium, rad (None unless loaded).
    x_eq : numpy.ndarray or None
        The object's pose at the equilibrium, m and rad (None unless loaded).
    nx : int
        The pose's dimension n_x (3 planar, 6 in 3D).
    planar : bool
        Whether this is the planar hand's plant.
    """

    A: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    C1: np.ndarray
    D11: np.ndarray
    D12: np.ndarray
    C2: np.ndarray
    M_nom: np.ndarray
    dM: np.ndarray
    blk: np.ndarray
    m_nom: float
    I_nom: np.ndarray
    frac_m: float
    frac_I: float
    q_eq: np.ndarray | None = None
    x_eq: np.ndarray | None = None

    @property
    def nx(self) -> int:
        """The pose's dimension n_x (3 planar, 6 in 3D)."""
        return int(np.shape(self.C2)[0])

    @property
    def planar(self) -> bool:
        """Whether this is the planar hand's plant."""
        return self.nx == 3

    def uncertainty(self) -> Uncertainty:
        """The object's nominal parameters and ranges this plant was built from."""
        return Uncertainty(float(self.m_nom), np.asarray(self.I_nom, float), float(self.frac_m), float(self.frac_I))


def uncertain_plant(M_nom: np.ndarray, unc: Uncertainty, E_eq=None) -> Plant:
    """Eq. (15) at the equilibrium, with L_1, R_1 of Eq. (11) (2D) or (9) (3D).

    Parameters
    ----------
    M_nom : numpy.ndarray
        The nominal composite inertia at the grasp, (n_x, n_x) (kg, kg m^2).
    unc : Uncertainty
        The object and its ranges.
    E_eq : numpy.ndarray, optional
        The object's Euler angles at the equilibrium, shape (3,) (3D; zero by default), rad.

    Returns
    -------
    Plant
        B1 = L_1, B2 = B_F, C1 = R_1 A, D11 = R_1 L_1, D12 = R_1 B_F, C2 = [I, 0], and the
        uncertainty's structure; no equilibrium (``q_eq``, ``x_eq`` None).

    Raises
    ------
    ValueError
        When ``M_nom``'s size does not match the uncertainty (n_x = 3 in 2D, 6 in 3D).
    """
    nx = M_nom.shape[0]
    if nx != (3 if unc.planar else 6):
        raise ValueError(f"M_nom is {M_nom.shape} but the uncertainty is for "
                         f"{'2D' if unc.planar else '3D'} (n_x = {3 if unc.planar else 6})")
    Z, I = np.zeros((nx, nx)), np.eye(nx)
    A = np.block([[Z, I], [Z, Z]])
    B_F = np.vstack([Z, I])
    Minv = np.linalg.inv(M_nom)
    if unc.planar:
        QL = QR = I
    else:
        Q = Q_euler(np.zeros(3) if E_eq is None else E_eq)
        QL = np.block([[np.eye(3), np.zeros((3, 3))], [np.zeros((3, 3)), Q.T]])
        QR = QL.T
    L1 = np.vstack([Z, Minv @ QL])
    R1 = -np.diag(unc.dM) @ np.hstack([Z, QR])
    return Plant(A=A, B1=L1, B2=B_F, C1=R1 @ A, D11=R1 @ L1, D12=R1 @ B_F, C2=np.hstack([I, Z]),
                 M_nom=np.asarray(M_nom, float), dM=unc.dM, blk=unc.blk, m_nom=unc.m_nom, I_nom=unc.I_nom,
                 frac_m=unc.frac_m, frac_I=unc.frac_I)


def uncertain_model(M_nom: np.ndarray, unc: Uncertainty, E_eq=None):
    """Eq. (15) built from the physics with the uncertain-model layer
    (:mod:`dexlib.robust.uncertain`), not by hand: the true mass and moments are ``ureal``
    parameters (nominal, +-40% / +-50%), M = M_nom + M~_o(delta) (Eq. 5, Euler-rate
    coordinates in 3D), and after feedback linearization x_ddot = M^-1 M_nom (u + d) drives the
    double integrator x = [x_o; x_o_dot].  Its :func:`~dexlib.robust.uncertain.lftdata` is the
    LFT of :func:`uncertain_plant` up to the scaling of w and z (the same closed loop for every
    Delta, the same block structure).

    Parameters
    ----------
    M_nom : numpy.ndarray
        The nominal composite inertia at the grasp, (n_x, n_x) (kg, kg m^2).
    unc : Uncertainty
        The object and its ranges.
    E_eq : numpy.ndarray, optional
        The object's Euler angles at the equilibrium, shape (3,) (3D; zero by default), rad.

    Returns
    -------
    dexlib.robust.uncertain.UncertainSystem
        Inputs u + d (n_x), outputs x = [x_o; x_o_dot] (2 n_x), with the ``ureal`` atoms
        ``mass`` and ``I_zz`` (3D: ``I_xx``, ``I_yy``, ``I_zz``).
    """
    nx = M_nom.shape[0]
    nt = 2 if unc.planar else 3
    m = U.ureal("mass", unc.m_nom, percentage=100 * unc.frac_m)
    names = ["I_zz"] if unc.planar else ["I_xx", "I_yy", "I_zz"]
    Is = [U.ureal(n, float(I0), percentage=100 * unc.frac_I) for n, I0 in zip(names, np.atleast_1d(unc.I_nom))]
    dm = m - unc.m_nom
    diag = [dm] * nt + [I - float(I0) for I, I0 in zip(Is, np.atleast_1d(unc.I_nom))]
    D_unc = U.block([[diag[i] if i == j else 0.0 for j in range(nx)] for i in range(nx)])
    Qf = np.eye(nx)
    if not unc.planar:
        Qf[3:, 3:] = Q_euler(np.zeros(3) if E_eq is None else E_eq)
    M_true = M_nom + Qf.T @ D_unc @ Qf
    G_acc = U.inv(M_true) @ M_nom
    Z, I = np.zeros((nx, nx)), np.eye(nx)
    integrators = ct.ss(np.block([[Z, I], [Z, Z]]), np.vstack([Z, I]), np.eye(2 * nx), np.zeros((2 * nx, nx)))
    return integrators @ G_acc


def lft_agreement(plant: Plant, model, n: int = 20, seed: int = 0) -> float:
    """Largest entry-wise difference between the closed systems (A, B of x_dot = A x + B u) of
    :func:`uncertain_plant`'s ``plant`` and of the uncertain ``model`` over ``n`` random Deltas
    of the box and its vertices (mass first, then each moment).

    Parameters
    ----------
    plant : Plant
        Eq. (15) (:func:`uncertain_plant`).
    model : dexlib.robust.uncertain.UncertainSystem
        The same model built from the physics (:func:`uncertain_model`).
    n : int
        How many random Deltas, beside the vertices.
    seed : int
        Seed of the random Deltas.

    Returns
    -------
    float
        The largest entry-wise difference of A and B (zero up to rounding when they agree).
    """
    atoms = U.lftdata(model)[2]
    rng = np.random.default_rng(seed)
    k = len(atoms)
    samples = [np.array(v, float) for v in product((-1.0, 1.0), repeat=k)] + list(rng.uniform(-1, 1, (n, k)))
    nt = -int(plant.blk[0][0])                    # delta_m's repetitions: 2 in 2D, 3 in 3D
    worst = 0.0
    for d in samples:
        A0, B0 = close_upper(plant, np.diag(np.concatenate([np.full(nt, d[0]), d[1:]])))
        S = U.close(model, {a.name: v for a, v in zip(atoms, d)})
        worst = max(worst, float(np.abs(np.asarray(S.A) - A0).max()), float(np.abs(np.asarray(S.B) - B0).max()))
    return worst


def close_upper(plant: Plant, Delta: np.ndarray):
    """F_u(G, Delta): the plant of Eq. (15) with w = Delta z closed, as (A, B) of
    x_dot = A x + B u.

    Parameters
    ----------
    plant : Plant
        Eq. (15).
    Delta : numpy.ndarray
        The normalized perturbation, n_w x n_w (:meth:`Uncertainty.Delta`).

    Returns
    -------
    A : numpy.ndarray
        The closed state matrix, 2 n_x x 2 n_x.
    B : numpy.ndarray
        The closed input matrix, 2 n_x x n_x.

    Raises
    ------
    ValueError
        When I - Delta D11 is singular (the LFT is ill-posed for this Delta).
    """
    A, B1, B2, C1, D11, D12 = plant.A, plant.B1, plant.B2, plant.C1, plant.D11, plant.D12
    X = np.eye(D11.shape[0]) - Delta @ D11
    if np.linalg.cond(X) > 1e12:
        raise ValueError("I - Delta D11 is singular: the LFT is ill-posed for this Delta")
    K = B1 @ np.linalg.solve(X, Delta)
    return A + K @ C1, B2 + K @ D12


def d_LTI(M_bar: np.ndarray, M_eq: np.ndarray, xdd_o: np.ndarray, M_tilde_o: np.ndarray,
          N_tilde_o: np.ndarray, C_tilde_o_xd: np.ndarray | None = None) -> np.ndarray:
    """Disturbance of the LTI approximation, Eq. (20), at one instant (force units).

    d_LTI = (I - M_eq M_bar^-1)(M~_o x_ddot + N~_o) - M_eq M_bar^-1 C~_o x_dot

    The paper prints M_bar_o x_ddot in the first term; we use the uncertainty M~_o, the only
    reading under which d_LTI vanishes when the object is known exactly (with M_bar_o it would
    not).  The equilibrium part of N~_o is the constant disturbance u_dis of Eq. (12).

    Parameters
    ----------
    M_bar : numpy.ndarray
        The nominal composite inertia at this instant, n_x x n_x (kg, kg m^2).
    M_eq : numpy.ndarray
        The nominal composite inertia at the equilibrium (the LTI model's), n_x x n_x.
    xdd_o : numpy.ndarray
        The object's acceleration x_ddot, n_x (m/s^2, rad/s^2).
    M_tilde_o : numpy.ndarray
        The object inertia uncertainty M~_o, n_x x n_x (:meth:`Uncertainty.M_tilde_o`).
    N_tilde_o : numpy.ndarray
        The object gravity uncertainty N~_o, n_x (N, N m).
    C_tilde_o_xd : numpy.ndarray, optional
        C~_o x_dot, the Coriolis uncertainty times the velocity, n_x (N, N m); zero when
        omitted.

    Returns
    -------
    numpy.ndarray
        d_LTI, n_x (N, N m).
    """
    X = M_eq @ np.linalg.inv(M_bar)
    d = (np.eye(len(M_eq)) - X) @ (M_tilde_o @ xdd_o + N_tilde_o)
    if C_tilde_o_xd is not None:
        d = d - X @ C_tilde_o_xd
    return d


def save_plant(path: str | Path, plant: Plant, q_eq, x_eq) -> None:
    """Write Eq. (15) and its context to an .npz (atomically: a temporary file, then rename).

    Parameters
    ----------
    path : str or Path
        The file.
    plant : Plant
        Eq. (15) with the object it was built from (:func:`uncertain_plant`).
    q_eq, x_eq : numpy.ndarray
        The equilibrium: the hand's joint angles and the object's pose (m, rad).
    """
    mats = {k: getattr(plant, k) for k in MATRICES}
    atomic_write(path, lambda p: np.savez(p, **mats, M_nom=plant.M_nom, dM=plant.dM, blk=plant.blk,
                                          q_eq=q_eq, x_eq=x_eq, m_nom=plant.m_nom, I_nom=plant.I_nom,
                                          frac_m=plant.frac_m, frac_I=plant.frac_I))


def load_plant(path: str | Path) -> Plant:
    """Read what :func:`save_plant` wrote.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    Plant
        The plant with its equilibrium.

    Raises
    ------
    ValueError
        When the file lacks a field of :class:`Plant`, or has one it does not know.
    """
    with np.load(path) as f:
        data = {k: f[k] for k in f.files}
    names = {fl.name for fl in fields(Plant)}
    missing = sorted(names - set(data) - {"q_eq", "x_eq"})
    extra = sorted(set(data) - names)
    if missing or extra:
        raise ValueError(f"{path}: not a plant file (missing {missing}, unknown {extra})")
    return Plant(**data)
