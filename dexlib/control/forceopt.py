"""The force optimizer of the manipulation controller, QP (19) of Sec. V.

    min_beta  alpha_1 |f|^2 + alpha_2 |f - f_prev|^2 + alpha_3 |Psi|_W^2          (19a)
    s.t.      Psi = F - G f                                                       (19b)
              f = B beta,  beta >= 0                                              (19c, d)
              tau_min <= J_h^T f <= tau_max                                       (19e)

f stacks the contact forces in their contact frames, normal first (the convention of
:mod:`dexlib.model.dynamics`).  B = diag(B_1, ..., B_nc) holds the edges of a conservative friction
pyramid at the design coefficient mu (0.5774 = tan 30 deg in Sec. VI-C, against 1 in the
simulation):

- planar contacts (d_c = 2): the two edges n +- mu t, which *are* the 2D cone;
- 3D contacts (d_c = 3): the four edges n +- mu t_1, n +- mu t_2, a pyramid inscribed in the
  cone (its edges on the cone's surface, so every f it allows is inside the true cone).

|Psi|_W^2 = Psi^T W Psi.  The paper's weight is uniform (W = I), which mixes N and N m: a
moment residual of 0.04 N m costs as much as a force residual of 0.04 N, although for a 25 mm
lever it is the larger demand.  :func:`per_channel_weight` gives W = diag(1, ..., 1/l^2, ...),
which measures the moment residual as the force at lever l that it stands for.

Two paths, one answer:

- :func:`solve_reference`: the paper's form in beta, written with cvxpy and solved by Clarabel
  (readable; about 17 ms a solve here, far more than the 2 ms control period).
- :func:`solve`: the same QP written in f with the pyramid's faces (its H-representation)
  instead of its edges, and solved by DAQP (a dual active-set solver for small dense QPs),
  about 0.05 ms (``make bench``).
  beta is recovered from f afterwards.
The tests check that both give the same f.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import daqp
import numpy as np

#: Sec. VI-C: the conservative friction coefficient of the manipulation controller.
MU_DESIGN = 0.5774
#: Sec. VI-C: alpha_1, alpha_2, alpha_3.
ALPHA = (0.1, 0.1, 1000.0)
TAU_LIMITS = (-0.5, 0.5)

#: DAQP's exit flags (https://darnstrom.github.io/daqp/), as status strings.
_DAQP_STATUS = {1: "optimal", 2: "optimal", -1: "infeasible", -2: "cycling", -3: "unbounded",
                -4: "iteration_limit", -5: "nonconvex", -6: "infeasible_start"}


def pyramid(d_c: int, n_c: int, mu: float = MU_DESIGN) -> np.ndarray:
    """B of (19c): the pyramid edges of every contact as columns, block diagonal."""
    if not mu > 0:
        raise ValueError(f"friction coefficient must be positive, got mu = {mu}")
    if d_c == 2:
        Bi = np.array([[1.0, 1.0], [mu, -mu]])
    elif d_c == 3:
        Bi = np.array([[1.0, 1.0, 1.0, 1.0], [mu, -mu, 0.0, 0.0], [0.0, 0.0, mu, -mu]])
    else:
        raise ValueError(f"contacts must have dimension 2 or 3, got d_c = {d_c}")
    return np.kron(np.eye(n_c), Bi)


def pyramid_faces(d_c: int, n_c: int, mu: float = MU_DESIGN) -> np.ndarray:
    """A with {f : A f <= 0} the same pyramid as :func:`pyramid`'s edges span (its faces)."""
    if d_c == 2:
        Ai = np.array([[-mu, 1.0], [-mu, -1.0]])              # |f_t| <= mu f_n
    elif d_c == 3:
        Ai = np.array([[-mu, s1, s2] for s1 in (1.0, -1.0) for s2 in (1.0, -1.0)])  # |t1|+|t2| <= mu n
    else:
        raise ValueError(f"contacts must have dimension 2 or 3, got d_c = {d_c}")
    return np.kron(np.eye(n_c), Ai)


def per_channel_weight(n_x: int, lever: float = 0.025) -> np.ndarray:
    """W of |Psi|_W^2 that prices a moment residual as the force at ``lever`` (m) it stands
    for: 1 on the force rows, 1 / lever^2 on the moment rows."""
    if not lever > 0:
        raise ValueError(f"lever must be positive, got {lever}")
    nt = 2 if n_x == 3 else 3
    return np.concatenate([np.ones(nt), np.full(n_x - nt, 1.0 / lever**2)])


@dataclass(frozen=True, eq=False)       # no ==: the limits and weights may be arrays
class QPSettings:
    """What QP (19) keeps from solve to solve: the design friction coefficient of the pyramid,
    the joint torque limits and the weights (Sec. VI-C by default).

    mu : design friction coefficient of the pyramid
    tau_min, tau_max : joint torque limits (N m), scalars or per joint
    alpha : (alpha_1, alpha_2, alpha_3)
    W : weights of Psi's entries (None: uniform, the paper's); see :func:`per_channel_weight`
    """

    mu: float = MU_DESIGN
    tau_min: object = TAU_LIMITS[0]
    tau_max: object = TAU_LIMITS[1]
    alpha: tuple = ALPHA
    W: object = None


def _checked_alpha(alpha) -> tuple:
    """alpha as three floats, refused unless f is unique (alpha_1 + alpha_2 > 0)."""
    alpha = tuple(float(a) for a in alpha)
    if len(alpha) != 3 or min(alpha) < 0 or alpha[0] + alpha[1] <= 0:
        raise ValueError(f"alpha must be three non-negative weights with alpha_1 + alpha_2 > 0 "
                         f"(else f is not unique), got {alpha}")
    return alpha


def _checked_limits(tau_min, tau_max, n_q: int) -> tuple:
    """The torque limits per joint (copies), refused when NaN or tau_min > tau_max."""
    tau_min = np.broadcast_to(np.asarray(tau_min, float), n_q).copy()
    tau_max = np.broadcast_to(np.asarray(tau_max, float), n_q).copy()
    if np.any(np.isnan(tau_min)) or np.any(np.isnan(tau_max)):
        raise ValueError(f"torque limits must be numbers (+-inf for none), got tau_min = "
                         f"{tau_min}, tau_max = {tau_max}")
    if np.any(tau_min > tau_max):
        raise ValueError("tau_min must not exceed tau_max")
    return tau_min, tau_max


def _checked_weight(W, n_x: int) -> np.ndarray:
    """The weights of Psi's entries (ones for None), refused when negative or not finite."""
    W = np.ones(n_x) if W is None else np.broadcast_to(np.asarray(W, float), n_x).copy()
    if np.any(W < 0) or not np.all(np.isfinite(W)):
        raise ValueError(f"the weights on Psi must be finite and non-negative, got W = {W}")
    return W


@dataclass
class ForceOptResult:
    """Solution of QP (19)."""

    f: np.ndarray        #: optimal contact forces, contact frames, normal first (N)
    psi: np.ndarray      #: residual Psi = F - G f (N, N m)
    tau: np.ndarray      #: J_h^T f (N m)
    status: str          #: "optimal", or why not (the solver's word)
    cost: float
    d_c: int
    mu: float

    @property
    def beta(self) -> np.ndarray:
        """Pyramid coefficients, f = B beta, beta >= 0 (see :func:`beta_of`)."""
        return beta_of(self.f, self.d_c, self.mu)


def beta_of(f, d_c: int, mu: float = MU_DESIGN) -> np.ndarray:
    """Non-negative pyramid coefficients beta with B beta = f, for f inside the pyramid (the
    edge coefficients are not unique in 3D; this picks the one spreading the slack evenly)."""
    f = np.asarray(f, float).reshape(-1, d_c)
    if d_c == 2:
        fn, ft = f[:, 0], f[:, 1] / mu
        beta = np.column_stack([(fn + ft) / 2, (fn - ft) / 2])
    else:
        a, b = f[:, 1] / mu, f[:, 2] / mu
        s = (f[:, 0] - np.abs(a) - np.abs(b)) / 4
        beta = np.column_stack([np.maximum(a, 0) + s, np.maximum(-a, 0) + s,
                                np.maximum(b, 0) + s, np.maximum(-b, 0) + s])
    return np.maximum(beta, 0.0).ravel()


class ForceOptimizer:
    """QP (19) for a fixed grasp layout and fixed settings; :meth:`solve` is the fast path
    (DAQP, in f with the pyramid's faces), :meth:`solve_reference` the paper's form (cvxpy +
    Clarabel, in beta with the pyramid's edges).

    Parameters
    ----------
    n_x : pose dimension (3 planar, 6 in 3D);  n_c : number of contacts;  n_q : hand joints
    settings : the friction coefficient, torque limits and weights (:class:`QPSettings`)

    Raises
    ------
    ValueError
        For an impossible setting (non-positive mu, tau_min > tau_max, negative weights,
        alpha_1 + alpha_2 = 0, for which f would not be unique).
    """

    def __init__(self, n_x: int, n_c: int, n_q: int, settings: QPSettings = QPSettings()):
        if n_x not in (3, 6):
            raise ValueError(f"n_x must be 3 (planar) or 6 (3D), got {n_x}")
        self.n_x, self.n_c, self.n_q = n_x, n_c, n_q
        self.d_c = 2 if n_x == 3 else 3
        self.n_f = self.d_c * n_c
        self.mu = float(settings.mu)
        self.alpha = _checked_alpha(settings.alpha)
        self.tau_min, self.tau_max = _checked_limits(settings.tau_min, settings.tau_max, n_q)
        self.W = _checked_weight(settings.W, n_x)
        if not np.isfinite(self.mu):
            raise ValueError(f"friction coefficient must be finite, got mu = {self.mu}")
        self.B = pyramid(self.d_c, n_c, self.mu)
        self._faces = pyramid_faces(self.d_c, n_c, self.mu)
        nk = len(self._faces)
        self._nk = nk
        self._A = np.zeros((nk + n_q, self.n_f))
        self._A[:nk] = self._faces
        self._bu = np.concatenate([np.zeros(nk), self.tau_max])
        self._bl = np.concatenate([np.full(nk, -1e30), self.tau_min])
        self._sense = np.zeros(nk + n_q, dtype=np.int32)
        self._I = (self.alpha[0] + self.alpha[1]) * np.eye(self.n_f)
        self._GWG_scratch = np.empty((self.n_f, self.n_f))

    def _args(self, F, G, J_h, f_prev):
        F, G, J_h = (np.asarray(a, float) for a in (F, G, J_h))
        if F.shape != (self.n_x,) or G.shape != (self.n_x, self.n_f) or \
                J_h.shape != (self.n_f, self.n_q):
            raise ValueError(f"expected F ({self.n_x},), G ({self.n_x}, {self.n_f}), J_h "
                             f"({self.n_f}, {self.n_q}); got {F.shape}, {G.shape}, {J_h.shape}")
        f_prev = np.zeros(self.n_f) if f_prev is None else np.asarray(f_prev, float)
        if f_prev.shape != (self.n_f,):
            raise ValueError(f"f_prev must have {self.n_f} entries, got {f_prev.shape}")
        for name, a in (("F", F), ("G", G), ("J_h", J_h), ("f_prev", f_prev)):
            if not np.isfinite(a).all():
                raise ValueError(f"QP (19): {name} must be finite, got {a}")
        return F, G, J_h, f_prev

    def _result(self, f, F, G, J_h, f_prev, status) -> ForceOptResult:
        psi = F - G @ f
        a1, a2, a3 = self.alpha
        df = f - f_prev
        cost = float(a1 * f @ f + a2 * df @ df + a3 * psi @ (self.W * psi))
        return ForceOptResult(f=f, psi=psi, tau=J_h.T @ f, status=status, cost=cost,
                              d_c=self.d_c, mu=self.mu)

    def solve(self, F, G, J_h, f_prev=None) -> ForceOptResult:
        """Fast path.  ``status`` is "optimal" or DAQP's reason; f is then what DAQP returned
        (never silently replaced).

        Raises
        ------
        ValueError
            When F, G, J_h or f_prev has the wrong shape or a non-finite entry.
        """
        F, G, J_h, f_prev = self._args(F, G, J_h, f_prev)
        f, _, status = self.solve_checked_inputs(F, G, J_h, f_prev)
        return self._result(f, F, G, J_h, f_prev, status)

    def solve_checked_inputs(self, F, G, J_h, f_prev):
        """:meth:`solve` for inputs already known to be float arrays of the right shapes and
        finite (the control loop's path: it skips the checks and the cost).  Returns
        ``(f, tau, status)``."""
        GW = G.T * self.W
        H = self._GWG_scratch
        np.matmul(GW, G, out=H)
        # in place, the same operations as 2 (I (alpha_1 + alpha_2) + alpha_3 G^T W G)
        np.multiply(self.alpha[2], H, out=H)
        np.add(self._I, H, out=H)
        np.multiply(2.0, H, out=H)
        q = -2.0 * (self.alpha[1] * f_prev + self.alpha[2] * (GW @ F))
        self._A[self._nk:] = J_h.T
        x, _, flag, _ = daqp.solve(H, q, self._A, self._bu, self._bl, self._sense,
                                   primal_tol=1e-9, iter_limit=1000)
        status = _DAQP_STATUS.get(flag) or f"daqp_exitflag_{int(flag)}"
        if status == "optimal" and not math.isfinite(x.sum()):
            status = "nonfinite_solution"
        return x, J_h.T @ x, status

    def solve_reference(self, F, G, J_h, f_prev=None) -> ForceOptResult:
        """QP (19) as printed, in beta with the pyramid's edges, by cvxpy + Clarabel."""
        import cvxpy as cp  # optional here: only the reference solver needs cvxpy
        F, G, J_h, f_prev = self._args(F, G, J_h, f_prev)
        beta = cp.Variable(self.B.shape[1], nonneg=True)
        f = self.B @ beta
        psi = F - G @ f
        a1, a2, a3 = self.alpha
        cost = a1 * cp.sum_squares(f) + a2 * cp.sum_squares(f - f_prev) + \
            a3 * cp.sum_squares(cp.multiply(np.sqrt(self.W), psi))
        tau = J_h.T @ f
        prob = cp.Problem(cp.Minimize(cost), [tau >= self.tau_min, tau <= self.tau_max])
        try:
            prob.solve(solver=cp.CLARABEL, tol_gap_abs=1e-11, tol_gap_rel=1e-11, tol_feas=1e-11,
                       max_iter=200)
            status = "optimal" if prob.status == cp.OPTIMAL else str(prob.status)
        except cp.error.SolverError as exc:     # reported, never replaced by zeros
            status = f"solver_error: {exc}"
        fv = self.B @ beta.value if beta.value is not None else np.full(self.n_f, np.nan)
        return self._result(fv, F, G, J_h, f_prev, status)


def _optimizer(G, J_h, settings: QPSettings) -> ForceOptimizer:
    n_x, n_f = np.shape(G)
    d_c = 2 if n_x == 3 else 3
    if n_f % d_c:
        raise ValueError(f"G has {n_f} columns, not a multiple of the contact dimension {d_c}")
    return ForceOptimizer(n_x, n_f // d_c, np.shape(J_h)[1], settings)


def solve(F, G, J_h, f_prev=None, settings: QPSettings = QPSettings()) -> ForceOptResult:
    """QP (19) by the fast path, for one call (a loop keeps a :class:`ForceOptimizer`).

    F : (n_x,) desired object wrench (N, N m); G : (n_x, d_c n_c) grasp map; J_h :
    (d_c n_c, n_q) hand Jacobian in contact frames; f_prev : previous contact forces (zeros if
    None); settings : as :class:`ForceOptimizer`'s.
    """
    return _optimizer(G, J_h, settings).solve(F, G, J_h, f_prev)


def solve_reference(F, G, J_h, f_prev=None, settings: QPSettings = QPSettings()) -> ForceOptResult:
    """QP (19) as printed (cvxpy + Clarabel); same parameters and result as :func:`solve`."""
    return _optimizer(G, J_h, settings).solve_reference(F, G, J_h, f_prev)
