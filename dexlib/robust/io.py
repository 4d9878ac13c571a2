"""Saving and loading designed controllers with the generalized plant they were designed
for, so that anyone can rebuild F_u(F_l(P, K), Delta) from the file alone (.npz, and a .mat
twin for MATLAB users)."""
from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import control as ct
import numpy as np
import scipy.io

from dexlib.io.atomic import atomic_write

from .lti import lft_lower

#: The channel sizes of P every controller file records: nw (= nz), nd, nu, ne, ny.
SIZE_KEYS = ("nw", "nd", "nu", "nz", "ne", "ny")


@dataclass(frozen=True)
class Sizes:
    """The channel sizes of a generalized plant P: inputs [w, d, u], outputs [z, e, y].

    Attributes
    ----------
    nw, nz : int
        The uncertainty inputs and outputs.
    nd, nu : int
        The performance and control inputs.
    ne, ny : int
        The performance and measured outputs.

    Examples
    --------
    >>> s = Sizes.of(dict(nw=3, nd=9, nu=3, nz=3, ne=6, ny=3))
    >>> s.ny, s.nz + s.ne + s.ny
    (3, 12)
    """

    # in the order the controller files store them
    nw: int
    nz: int
    nd: int
    nu: int
    ne: int
    ny: int

    @classmethod
    def of(cls, sizes) -> Sizes:
        """A :class:`Sizes`, from one or from any mapping with every key of :data:`SIZE_KEYS`
        (a dict, a loaded controller file).

        Parameters
        ----------
        sizes : Sizes or mapping
            The sizes.

        Returns
        -------
        Sizes
            The same sizes, as ints.

        Raises
        ------
        ValueError
            When a key of :data:`SIZE_KEYS` is missing.
        """
        if isinstance(sizes, cls):
            return sizes
        missing = [k for k in SIZE_KEYS if k not in sizes]
        if missing:
            raise ValueError(f"sizes must give {', '.join(missing)}")
        return cls(**{k: int(sizes[k]) for k in SIZE_KEYS})


def save_controller(path: str | Path, K: ct.StateSpace, P: ct.StateSpace, sizes, blk,
                    margins: tuple[float, float], **extra) -> None:
    """Write K (continuous time) and P (inputs [w, d, u], outputs [z, e, y]) to ``path``
    (.npz) and its .mat twin, atomically (temporary files, then rename).

    Parameters
    ----------
    path : str or pathlib.Path
        The .npz file; the .mat twin is written beside it (same name, suffix .mat), and
        missing parent folders are created.
    K : control.StateSpace
        The controller, continuous time: inputs y, outputs u.
    P : control.StateSpace
        The generalized plant it was designed for: inputs [w, d, u], outputs [z, e, y].
    sizes : Sizes or mapping
        The channel sizes of P (:meth:`Sizes.of`); each is stored, as an int.
    blk : array-like
        The uncertainty structure of w, z (MATLAB rows).
    margins : (float, float)
        The lower and upper bound of the loop's robust stability margin (as
        :class:`~dexlib.robust.robstab.RobstabResult` gives them), stored as
        ``margin_lower`` and ``margin_upper``.
    **extra : array-like or float
        More values to store, under their names (a gain, a peak mu, an order, ...).

    Raises
    ------
    ValueError
        When ``sizes`` lacks one of :data:`SIZE_KEYS`, or P's inputs and outputs do not add
        up to nw + nd + nu and nz + ne + ny.

    Examples
    --------
    The saved controller of the planar hand, written again and read back:

    >>> import tempfile, pathlib
    >>> from dexlib.paths import MODELS
    >>> d = load_controller(MODELS / "controllers" / "K_2d.npz")
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "K.npz"
    >>> save_controller(out, d["K"], d["P"], Sizes.of(d), d["blk"], (d["margin_lower"], d["margin_upper"]))
    >>> e = load_controller(out)
    >>> bool(np.array_equal(e["K_A"], d["K_A"])), e["K"].nstates, sorted(p.name for p in out.parent.iterdir())
    (True, 29, ['K.mat', 'K.npz'])
    """
    margin_lower, margin_upper = margins
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    data = dict(K_A=np.asarray(K.A, float), K_B=np.asarray(K.B, float), K_C=np.asarray(K.C, float),
                K_D=np.asarray(K.D, float), P_A=np.asarray(P.A, float), P_B=np.asarray(P.B, float),
                P_C=np.asarray(P.C, float), P_D=np.asarray(P.D, float), blk=np.asarray(blk),
                margin_lower=float(margin_lower), margin_upper=float(margin_upper),
                **asdict(Sizes.of(sizes)), **extra)
    if data["P_B"].shape[1] != data["nw"] + data["nd"] + data["nu"] or \
            data["P_C"].shape[0] != data["nz"] + data["ne"] + data["ny"]:
        raise ValueError("P's input/output sizes do not add up to nw + nd + nu / nz + ne + ny")
    def write_mat(p):
        scipy.io.savemat(p, data)
        _fixed_mat_header(p)
    atomic_write(path, lambda p: np.savez(p, **data))
    atomic_write(path.with_suffix(".mat"), write_mat)


def _fixed_mat_header(path: Path) -> None:
    """savemat stamps the creation time into the 116-byte text header of a MAT 5 file;
    write a fixed one instead so that the same design gives the same file."""
    text = b"MATLAB 5.0 MAT-file, written by dexlib.robust.save_controller"
    with open(path, "r+b") as f:
        f.seek(0)
        f.write(text.ljust(116, b" "))


#: What every controller file holds (:func:`save_controller`).
CONTROLLER_KEYS = ("K_A", "K_B", "K_C", "K_D", "P_A", "P_B", "P_C", "P_D") + SIZE_KEYS


def load_controller(path: str | Path) -> dict:
    """Read a controller file: the arrays plus ``K`` and ``P`` as StateSpace systems.

    Parameters
    ----------
    path : str or pathlib.Path
        A .npz file written by :func:`save_controller`.

    Returns
    -------
    dict
        Every stored entry by name (``K_A`` ... ``P_D``, ``blk``, ``margin_lower``,
        ``margin_upper`` and any extras, as numpy arrays), the sizes of :data:`SIZE_KEYS` as
        ints, and ``"K"``, ``"P"`` as control.StateSpace.

    Raises
    ------
    ValueError
        When the file lacks one of :data:`CONTROLLER_KEYS`, or K's sizes do not match the
        channels ``ny`` (K's inputs) and ``nu`` (its outputs) it records.

    Examples
    --------
    >>> from dexlib.paths import MODELS
    >>> d = load_controller(MODELS / "controllers" / "K_2d.npz")
    >>> d["K"].nstates, d["blk"].tolist(), round(float(d["margin_lower"]), 3)
    (29, [[-2, 0], [-1, 0]], 1.617)
    """
    with np.load(path) as f:
        d = {k: f[k] for k in f.files}
    missing = [k for k in CONTROLLER_KEYS if k not in d]
    if missing:
        raise ValueError(f"{Path(path).name} is not a controller file of save_controller: it lacks {missing}")
    if d["K_B"].shape[1] != int(d["ny"]) or d["K_C"].shape[0] != int(d["nu"]):
        raise ValueError(f"{Path(path).name}: K has {d['K_B'].shape[1]} inputs and {d['K_C'].shape[0]} "
                         f"outputs, but the file records ny = {int(d['ny'])}, nu = {int(d['nu'])}")
    for k in SIZE_KEYS:
        d[k] = int(d[k])
    d["K"] = ct.ss(d["K_A"], d["K_B"], d["K_C"], d["K_D"])
    d["P"] = ct.ss(d["P_A"], d["P_B"], d["P_C"], d["P_D"])
    return d


def closed_loop(d: dict) -> ct.StateSpace:
    """F_l(P, K) from a loaded controller file: inputs [w, d], outputs [z, e].

    Parameters
    ----------
    d : dict
        A controller file as :func:`load_controller` returns it.

    Returns
    -------
    control.StateSpace
        The nominal closed loop, inputs [w, d], outputs [z, e].

    Raises
    ------
    ValueError
        When the loop is ill-posed (I - D22 D_K singular).

    Examples
    --------
    >>> from dexlib.paths import MODELS
    >>> CL = closed_loop(load_controller(MODELS / "controllers" / "K_2d.npz"))
    >>> CL.ninputs, CL.noutputs, bool(np.linalg.eigvals(CL.A).real.max() < 0)
    (12, 9, True)
    """
    return lft_lower(d["P"], d["K"], d["ny"], d["nu"])


def uncertain_closed_loop(d: dict, Delta) -> ct.StateSpace:
    """F_u(F_l(P, K), Delta): the loop with the uncertainty channels closed, inputs d,
    outputs e.

    Parameters
    ----------
    d : dict
        A controller file as :func:`load_controller` returns it.
    Delta : array-like, shape (nw, nz)
        A constant real perturbation, w = Delta z: normally one of the structure ``d["blk"]``,
        in the normalized units of the uncertainty channels (the matrix is used as given).

    Returns
    -------
    control.StateSpace
        The perturbed closed loop, inputs d, outputs e.

    Raises
    ------
    ValueError
        When the loop is ill-posed for this Delta.

    Examples
    --------
    The planar loop with the true object 20% lighter and its MoI 50% larger (delta_m = -0.5,
    delta_I = +1 in the normalized ranges of 40% and 50%) is still stable:

    >>> from dexlib.paths import MODELS
    >>> d = load_controller(MODELS / "controllers" / "K_2d.npz")
    >>> L = uncertain_closed_loop(d, np.diag([-0.5, -0.5, 1.0]))
    >>> bool(np.linalg.eigvals(L.A).real.max() < 0)
    True
    """
    CL = closed_loop(d)
    nw, nz = d["nw"], d["nz"]
    A, B, C, D = (np.asarray(X, float) for X in (CL.A, CL.B, CL.C, CL.D))
    B1, B2 = B[:, :nw], B[:, nw:]
    C1, C2 = C[:nz], C[nz:]
    D11, D12, D21, D22 = D[:nz, :nw], D[:nz, nw:], D[nz:, :nw], D[nz:, nw:]
    Delta = np.asarray(Delta, float)
    X = np.eye(nz) - D11 @ Delta
    if np.linalg.cond(X) > 1e12:
        raise ValueError("I - D11 Delta is singular: the loop is ill-posed for this Delta")
    Xi = np.linalg.solve(X, np.eye(nz))
    W = Delta @ Xi          # w = W (C1 x + D12 d)
    return ct.ss(A + B1 @ W @ C1, B2 + B1 @ W @ D12, C2 + D21 @ W @ C1, D22 + D21 @ W @ D12)
