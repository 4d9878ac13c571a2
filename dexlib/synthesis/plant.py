"""The generalized plant P_general of Fig. 2.

Wiring (Fig. 2 is not in the text; this is our reading of Secs. II and IV-A):

    x_dot = A x + B1 w + B2 (u + d),  z = C1 x + D11 w + D12 (u + d),  y = C2 x   (Eq. 15)
    d      = W_dis u_dis                  (input disturbance, shaped)
    e      = r - (y + W_n n)              (the pose error the controller sees)
    w_perf = W_perf e,   w_u = W_u u

W_perf weighs the *measured* error e: the paper names only one error, e, "the pose error",
which is both K's input and the tracked quantity.  Weighing the true error r - y instead puts
a floor of about a_3 G_l^n W_n(0) = 2 * 1100^2 * 0.1 = 2.4e5 under the H-infinity norm for any
controller (noise cannot be told from error at low frequency), which no reading of Eq. (17)
(< 1) could mean.

Inputs [w, r, u_dis, n, u], outputs [z, w_perf, w_u, e].
"""
from __future__ import annotations

import control as ct
import numpy as np

from dexlib.model.lft import MATRICES, Plant
from dexlib.robust.io import Sizes
from dexlib.robust.lti import lft_lower

from .weights import PAPER_WEIGHTS, from_spec


def _names(prefix: str, k: int) -> list[str]:
    return [f"{prefix}[{i}]" for i in range(k)]


def generalized_plant(plant: Plant, weights: dict | None = None) -> ct.StateSpace:
    """P_general of Fig. 2 as one state-space system with named signals.

    Parameters
    ----------
    plant : Plant
        Eq. (15) as from :func:`dexlib.model.lft.uncertain_plant` (or ``load_plant``).
    weights : dict, optional
        ``W_perf, W_u, W_dis, W_n`` as StateSpace or :class:`WeightSpec` (the paper's table
        by default).

    Returns
    -------
    control.StateSpace
        P_general: inputs [w, r, u_dis, n, u], outputs [z, w_perf, w_u, e], each signal named
        (``w[0]``, ``r[0]``, ...).

    Raises
    ------
    ValueError
        When a weight is not n_x x n_x.
    """
    nx = plant.nx
    nzw = plant.B1.shape[1]
    W = {}
    for k in ("W_perf", "W_u", "W_dis", "W_n"):
        v = (weights or {}).get(k, PAPER_WEIGHTS[k])
        W[k] = v if isinstance(v, ct.StateSpace) else from_spec(v, nx)
        if W[k].ninputs != nx or W[k].noutputs != nx:
            raise ValueError(f"{k} must be {nx}x{nx}, got {W[k].noutputs}x{W[k].ninputs}")
    A, B1, B2, C1, D11, D12, C2 = (np.asarray(getattr(plant, k), float) for k in MATRICES)
    G = ct.ss(A, np.hstack([B1, B2]), np.vstack([C1, C2]),
              np.block([[D11, D12], [np.zeros((nx, nzw)), np.zeros((nx, nx))]]),
              inputs=_names("w", nzw) + _names("ud", nx), outputs=_names("z", nzw) + _names("y", nx),
              name="G")
    Wd = ct.ss(W["W_dis"], inputs=_names("u_dis", nx), outputs=_names("d", nx), name="W_dis")
    Wn = ct.ss(W["W_n"], inputs=_names("n", nx), outputs=_names("nw", nx), name="W_n")
    Wp = ct.ss(W["W_perf"], inputs=_names("e", nx), outputs=_names("w_perf", nx), name="W_perf")
    Wu = ct.ss(W["W_u"], inputs=_names("u", nx), outputs=_names("w_u", nx), name="W_u")
    sum_u = ct.summing_junction(inputs=["u", "d"], output="ud", dimension=nx, name="sum_u")
    sum_e = ct.summing_junction(inputs=["r", "-y", "-nw"], output="e", dimension=nx, name="sum_e")
    inputs = _names("w", nzw) + _names("r", nx) + _names("u_dis", nx) + _names("n", nx) + _names("u", nx)
    outputs = _names("z", nzw) + _names("w_perf", nx) + _names("w_u", nx) + _names("e", nx)
    P = ct.interconnect([G, Wd, Wn, Wp, Wu, sum_u, sum_e], inplist=inputs, outlist=outputs,
                        inputs=inputs, outputs=outputs, name="P_general")
    return ct.ss(P)


def sizes(P: ct.StateSpace) -> Sizes:
    """Channel sizes of a P_general: nw (= nz), nd (r, u_dis, n), nu, ne (w_perf, w_u), ny.

    Parameters
    ----------
    P : control.StateSpace
        A P_general with its signals named (:func:`generalized_plant`).

    Returns
    -------
    dexlib.robust.io.Sizes
        Its channel sizes.
    """
    nw = sum(1 for s in P.input_labels if s.startswith("w["))
    nu = sum(1 for s in P.input_labels if s.startswith("u["))
    ny = sum(1 for s in P.output_labels if s.startswith("e["))
    return Sizes(nw=nw, nz=nw, nd=P.ninputs - nw - nu, nu=nu, ne=P.noutputs - nw - ny, ny=ny)


def nominal(P: ct.StateSpace) -> ct.StateSpace:
    """P_general with the uncertainty channels removed (Delta = 0): inputs [r, u_dis, n, u],
    outputs [w_perf, w_u, e].

    Parameters
    ----------
    P : control.StateSpace
        A P_general (:func:`generalized_plant`).

    Returns
    -------
    control.StateSpace
        The nominal generalized plant.
    """
    s = sizes(P)
    return P[s.nz:, s.nw:]


def close_lower(P: ct.StateSpace, K: ct.StateSpace, nmeas: int | None = None,
                ncon: int | None = None) -> ct.StateSpace:
    """F_l(P, K): close the last ``nmeas`` outputs (e) to the last ``ncon`` inputs (u) of P
    through K (Fig. 3).

    Parameters
    ----------
    P : control.StateSpace
        A P_general (:func:`generalized_plant`).
    K : control.StateSpace
        The controller: inputs e, outputs u.
    nmeas : int, optional
        How many outputs of P are measured (ny of :func:`sizes` by default).
    ncon : int, optional
        How many inputs of P are controls (nu of :func:`sizes` by default).

    Returns
    -------
    control.StateSpace
        F_l(P, K).
    """
    s = sizes(P)
    return lft_lower(P, K, s.ny if nmeas is None else nmeas, s.nu if ncon is None else ncon)


def tracking_loop(plant: Plant, K: ct.StateSpace) -> ct.StateSpace:
    """The nominal loop of Fig. 1 (Delta = 0, no noise): x_ddot = u + d, e = r - y, u = K e.

    Parameters
    ----------
    plant : Plant
        Eq. (15).
    K : control.StateSpace
        The controller: inputs e, outputs u (n_x each).

    Returns
    -------
    control.StateSpace
        Inputs [r, d], outputs [y, u] (pose and control signal).
    """
    nx = plant.nx
    Gn = ct.ss(plant.A, plant.B2, plant.C2, np.zeros((nx, nx)),
               inputs=_names("ud", nx), outputs=_names("y", nx), name="G")
    Kn = ct.ss(K, inputs=_names("e", nx), outputs=_names("u", nx), name="K")
    sum_u = ct.summing_junction(inputs=["u", "d"], output="ud", dimension=nx, name="sum_u")
    sum_e = ct.summing_junction(inputs=["r", "-y"], output="e", dimension=nx, name="sum_e")
    ins, outs = _names("r", nx) + _names("d", nx), _names("y", nx) + _names("u", nx)
    return ct.ss(ct.interconnect([Gn, Kn, sum_u, sum_e], inplist=ins, outlist=outs,
                                 inputs=ins, outputs=outs, name="tracking"))


def tracking_step(plant: Plant, K: ct.StateSpace, step, T: float = 3.0, dt: float = 0.002):
    """The response of the nominal loop (:func:`tracking_loop`) to a reference step ``step``
    (m, rad per pose coordinate): ``(t, y, u)``, y the pose (len(t), n_x), u the control
    signal (acceleration command).

    Parameters
    ----------
    plant : Plant
        Eq. (15).
    K : control.StateSpace
        The controller: inputs e, outputs u.
    step : array_like
        The reference step, n_x (m, rad).
    T : float
        Duration, s.
    dt : float
        Time step, s.

    Returns
    -------
    t : numpy.ndarray
        The times, s.
    y : numpy.ndarray
        The pose, (len(t), n_x) (m, rad).
    u : numpy.ndarray
        The control signal, (len(t), n_x) (m/s^2, rad/s^2).
    """
    loop = tracking_loop(plant, K)
    nx = plant.nx
    t = np.arange(0.0, T, dt)
    U = np.zeros((2 * nx, len(t)))
    U[:nx] = np.asarray(step, float)[:, None]
    out = ct.forced_response(loop, t, U).outputs
    return t, out[:nx].T, out[nx:].T


def disturbance_response(plant: Plant, K: ct.StateSpace, t, d_force) -> np.ndarray:
    """The pose error of the nominal loop of Fig. 1 (:func:`tracking_loop`, r = 0) driven by a
    disturbance force ``d_force`` (N, N m; shape (len(t), n_x)), e.g. d_LTI of Eq. (20): it
    enters as the acceleration M_nom^-1 d.  Returns y (len(t), n_x), m and rad.

    Parameters
    ----------
    plant : Plant
        Eq. (15), with its nominal inertia ``M_nom``.
    K : control.StateSpace
        The controller: inputs e, outputs u.
    t : numpy.ndarray
        The times, s.
    d_force : numpy.ndarray
        The disturbance force, (len(t), n_x) (N, N m).

    Returns
    -------
    numpy.ndarray
        y, the pose (r = 0: the error is -y), (len(t), n_x) (m, rad).
    """
    t = np.asarray(t, float)
    d = np.linalg.solve(np.asarray(plant.M_nom, float), np.asarray(d_force, float).T)
    nx = d.shape[0]
    loop = tracking_loop(plant, K)
    U = np.vstack([np.zeros((nx, len(t))), d])
    return ct.forced_response(loop[:nx, :], t, U).outputs.T
