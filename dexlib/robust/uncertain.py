"""Uncertain parameters, dynamics and systems: MATLAB's ``ureal`` / ``ultidyn`` / ``uss`` /
``lftdata`` / ``usample`` for python-control.

An uncertain system is an upper LFT, ``F_u(P, Delta)``: ``P`` is a StateSpace (or a static
gain) whose first inputs and outputs are the uncertainty channels (w, z), and Delta is
block-diagonal in *normalized* atoms, ||delta|| <= 1.  Every operation (``+``, ``-``, ``@`` /
``*``, ``inv``, :func:`feedback`, :func:`series`, :func:`parallel`, :func:`append`,
:func:`connect`) is exact LFT algebra on P; an atom that occurs several times (a parameter
that enters bilinearly, say) stays one parameter, and :func:`lftdata` gathers its occurrences
into one repeated block, so the normalization and the repetitions are never written by hand.

>>> import control as ct
>>> k = ureal("k", 2.0, percentage=50)        # k in [1, 3]
>>> loop = feedback(k * ct.tf([1.0], [1.0, 1.0]), 1)
>>> M, blk, atoms = lftdata(loop)
>>> blk.tolist(), [a.name for a in atoms]
([[-1, 0]], ['k'])
>>> loop.nominal.poles().round(6).tolist()    # 1 / (s + 1 + k): pole at -3
[(-3+0j)]

``robstab``, ``mussv`` and ``dksyn`` accept an :class:`UncertainSystem` in place of (M, blk).
"""
from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np
import scipy.linalg as sla

from .blocks import dims, parse_blk


@dataclass(frozen=True)
class Atom:
    """One uncertain element.

    kind : "real" (a parameter ``nominal + half_width * delta``, delta real in [-1, 1]) or
        "ltidyn" (a stable LTI system of the given ``shape`` (outputs, inputs) with
        ||.||_inf <= ``bound``: delta complex full, ||delta|| <= 1, scaled by the bound)
    """

    name: str
    kind: str
    nominal: float = 0.0
    half_width: float = 1.0
    shape: tuple = (1, 1)
    bound: float = 1.0

    @property
    def range(self) -> tuple:
        """(lowest, highest) value of a real parameter."""
        return (self.nominal - self.half_width, self.nominal + self.half_width)


class UncertainSystem:
    """F_u(P, Delta): ``P`` (StateSpace) with inputs [w; u] and outputs [z; y]; ``occurrences``
    lists, in channel order, the atom each (w, z) channel group belongs to (one entry per
    occurrence, with its width in w and in z).  Build it with :func:`ureal`, :func:`ultidyn`,
    :func:`uss` and arithmetic, not by hand.

    Parameters
    ----------
    P : control.StateSpace
        Inputs [w; u], outputs [z; y]: the uncertainty channels first, then the certain ones.
    occurrences : list of (Atom, int, int)
        In channel order, one entry per occurrence of an atom: the atom, and the width of the
        occurrence in w and in z.

    Attributes
    ----------
    P : control.StateSpace
        As given.
    occurrences : list of (Atom, int, int)
        As given.
    nw, nz : int
        Sizes of the uncertainty channels w and z.
    ninputs, noutputs : int
        Sizes of the certain channels u and y.
    nominal : control.StateSpace
        The system at Delta = 0 (u -> y).
    atoms : list of Atom
        The distinct atoms, in the order of first occurrence.

    Examples
    --------
    A mass of 1 +- 20% in 1 / (m s^2): one real atom, repeated where it enters.

    >>> import control as ct
    >>> m = ureal("m", 1.0, percentage=20)
    >>> G = uss(ct.tf([1.0], [1.0, 0.0, 0.0])) / m
    >>> type(G).__name__, [a.name for a in G.atoms], G.nominal.nstates
    ('UncertainSystem', ['m'], 2)
    """

    #: numpy arrays on the left defer to this class (``M_nom + dM``, ``Q.T @ D``)
    __array_ufunc__ = None

    def __init__(self, P: ct.StateSpace, occurrences: list):
        self.P = P
        self.occurrences = list(occurrences)       # [(Atom, nw_k, nz_k)]

    # -- sizes and parts ------------------------------------------------------------------
    @property
    def nw(self) -> int:
        return sum(o[1] for o in self.occurrences)

    @property
    def nz(self) -> int:
        return sum(o[2] for o in self.occurrences)

    @property
    def ninputs(self) -> int:
        return self.P.ninputs - self.nw

    @property
    def noutputs(self) -> int:
        return self.P.noutputs - self.nz

    @property
    def nominal(self) -> ct.StateSpace:
        """The system at Delta = 0 (every parameter at its nominal value)."""
        return _sub(self.P, range(self.nz, self.P.noutputs), range(self.nw, self.P.ninputs))

    @property
    def atoms(self) -> list:
        """The distinct atoms, in the order of first occurrence."""
        seen = {}
        for a, _, _ in self.occurrences:
            if a.name in seen and seen[a.name] != a:
                raise ValueError(f"two different uncertain elements are both named {a.name!r}")
            seen.setdefault(a.name, a)
        return list(seen.values())

    def __repr__(self):
        return (f"UncertainSystem({self.noutputs} outputs, {self.ninputs} inputs, {self.P.nstates} states; "
                f"uncertain: {', '.join(f'{a.name} ({a.kind})' for a in self.atoms) or 'none'})")

    # -- arithmetic ----------------------------------------------------------------------
    def __add__(self, other):
        return parallel(self, other)

    def __radd__(self, other):
        return parallel(other, self)

    def __sub__(self, other):
        return parallel(self, -1.0 * _as_uss(other))

    def __rsub__(self, other):
        return parallel(other, -1.0 * self)

    def __neg__(self):
        return -1.0 * self

    def __matmul__(self, other):
        return series(other, self)

    def __rmatmul__(self, other):
        return series(self, other)

    def __mul__(self, other):
        return series(other, self)

    def __rmul__(self, other):
        return series(self, other)

    def __truediv__(self, other):
        if np.ndim(other) == 0 and not isinstance(other, (UncertainSystem, ct.LTI)):
            return (1.0 / float(other)) * self
        return self @ inv(other)

    def __rtruediv__(self, other):
        return _as_uss(other) @ inv(self)


# -- atoms --------------------------------------------------------------------------------

def ureal(name: str, nominal: float, plusminus: float | None = None, percentage: float | None = None,
          range: tuple | None = None) -> UncertainSystem:
    """An uncertain real parameter (MATLAB's ``ureal``): ``nominal`` with one of ``plusminus``
    (a half-width), ``percentage`` (of the nominal) or ``range`` (lowest, highest) about it.

    Parameters
    ----------
    name : str
        The parameter's name (non-empty): its atom in :func:`lftdata`, its keyword in
        :func:`usubs`.
    nominal : float
        The nominal value.
    plusminus : float, optional
        Half-width of the range: nominal +- plusminus.
    percentage : float, optional
        Half-width as a percentage of abs(nominal).
    range : tuple of float, optional
        (lowest, highest), symmetric about ``nominal``.

    Returns
    -------
    UncertainSystem
        A 1 x 1 static system: nominal + half_width * delta, delta real in [-1, 1].

    Raises
    ------
    ValueError
        When none or several of the three are given, the width is not positive, or a range is
        not symmetric about the nominal value (the normalization here is affine: a parameter
        with an asymmetric range is written as its midpoint with that half-width), or the
        name is empty.

    Examples
    --------
    >>> q = ureal("q", 1.4, range=(0.3, 2.5))
    >>> q.atoms[0].half_width, q.atoms[0].range
    (1.1, (0.2999999999999998, 2.5))
    """
    given = [v is not None for v in (plusminus, percentage, range)]
    if sum(given) != 1:
        raise ValueError(f"ureal {name!r}: give exactly one of plusminus, percentage, range")
    nominal = float(nominal)
    if plusminus is not None:
        hw = float(plusminus)
    elif percentage is not None:
        hw = abs(nominal) * float(percentage) / 100.0
    else:
        lo, hi = (float(v) for v in range)
        hw = (hi - lo) / 2.0
        if not np.isclose(lo + hw, nominal, rtol=1e-12, atol=1e-15 * max(1.0, abs(nominal))):
            raise ValueError(f"ureal {name!r}: the range ({lo:g}, {hi:g}) is not symmetric about the nominal "
                             f"{nominal:g}; use nominal = {lo + hw:g} (the midpoint)")
    if not (np.isfinite(hw) and hw > 0):
        raise ValueError(f"ureal {name!r}: the uncertainty must have a positive width, got {hw!r}")
    atom = Atom(_name(name), "real", nominal, hw)
    # p = F_u([[0, 1], [hw, nominal]], delta) = nominal + hw delta
    return UncertainSystem(ct.ss(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((2, 0)), [[0.0, 1.0], [hw, nominal]]),
                           [(atom, 1, 1)])


def ultidyn(name: str, shape=(1, 1), bound: float = 1.0) -> UncertainSystem:
    """Uncertain stable LTI dynamics of ``shape`` (outputs, inputs) with H-infinity norm at most
    ``bound`` (MATLAB's ``ultidyn``; nominal value 0).

    Parameters
    ----------
    name : str
        The atom's name (non-empty).
    shape : tuple of int
        (outputs, inputs), both positive.
    bound : float
        The H-infinity norm bound, positive.

    Returns
    -------
    UncertainSystem
        ``bound`` * delta, delta a full complex block of norm at most 1.

    Raises
    ------
    ValueError
        When the shape or the bound is not positive, or the name is empty.

    Examples
    --------
    >>> lftdata(ultidyn("D", (2, 1), bound=0.1))[1].tolist()
    [[2, 1]]
    """
    ny, nu = (int(v) for v in shape)
    if ny < 1 or nu < 1:
        raise ValueError(f"ultidyn {name!r}: the shape must be positive, got {shape!r}")
    if not (np.isfinite(bound) and bound > 0):
        raise ValueError(f"ultidyn {name!r}: the bound must be positive, got {bound!r}")
    atom = Atom(_name(name), "ltidyn", 0.0, 1.0, (ny, nu), float(bound))
    # y = bound * Delta u:  z = u, w = Delta z, y = bound * w
    D = np.block([[np.zeros((nu, ny)), np.eye(nu)], [bound * np.eye(ny), np.zeros((ny, nu))]])
    return UncertainSystem(ct.ss(np.zeros((0, 0)), np.zeros((0, ny + nu)), np.zeros((nu + ny, 0)), D),
                           [(atom, ny, nu)])


def uss(sys) -> UncertainSystem:
    """A certain system (StateSpace, TransferFunction, array or number) as an uncertain one.

    Parameters
    ----------
    sys : control.StateSpace, control.TransferFunction, array-like or float
        Continuous time; a matrix or a number is a static gain.  An UncertainSystem is
        returned as it is.

    Returns
    -------
    UncertainSystem
        The same system, with no atoms.

    Raises
    ------
    ValueError
        For a discrete-time system, or an array that is not a matrix or a number.

    Examples
    --------
    >>> import control as ct
    >>> uss(ct.tf([1.0], [1.0, 1.0])).nominal.poles()
    array([-1.+0.j])
    """
    return _as_uss(sys)


def _name(name) -> str:
    if not (isinstance(name, str) and name):
        raise ValueError(f"an uncertain element needs a non-empty name, got {name!r}")
    return name


# -- state-space helpers --------------------------------------------------------------------

def _ss(sys) -> ct.StateSpace:
    if isinstance(sys, ct.TransferFunction):
        sys = ct.ss(sys)
    if isinstance(sys, ct.StateSpace):
        if sys.dt not in (0, None):
            raise ValueError(f"uncertain systems here are continuous-time; got dt = {sys.dt}")
        return sys
    D = np.atleast_2d(np.asarray(sys, float))
    if D.ndim != 2:
        raise ValueError(f"expected a system, a matrix or a number, got shape {np.shape(sys)}")
    return ct.ss(np.zeros((0, 0)), np.zeros((0, D.shape[1])), np.zeros((D.shape[0], 0)), D)


def _as_uss(x) -> UncertainSystem:
    return x if isinstance(x, UncertainSystem) else UncertainSystem(_ss(x), [])


def _mats(S):
    n = S.nstates
    return (np.asarray(S.A, float).reshape(n, n), np.asarray(S.B, float).reshape(n, S.ninputs),
            np.asarray(S.C, float).reshape(S.noutputs, n), np.asarray(S.D, float).reshape(S.noutputs, S.ninputs))


def _sub(S, rows, cols) -> ct.StateSpace:
    A, B, C, D = _mats(S)
    rows, cols = list(rows), list(cols)
    return ct.ss(A, B[:, cols], C[rows], D[np.ix_(rows, cols)])


def _bd(mats) -> np.ndarray:
    """Block diagonal that keeps empty blocks' shapes (scipy's drops them)."""
    r, c = sum(m.shape[0] for m in mats), sum(m.shape[1] for m in mats)
    out = np.zeros((r, c))
    i = j = 0
    for m in mats:
        out[i:i + m.shape[0], j:j + m.shape[1]] = m
        i, j = i + m.shape[0], j + m.shape[1]
    return out


def _blkdiag(*systems) -> ct.StateSpace:
    mats = [_mats(S) for S in systems]
    return ct.ss(*(_bd([m[k] for m in mats]) for k in range(4)))


def _static_feedback(S: ct.StateSpace, K: np.ndarray) -> ct.StateSpace:
    """S with u = v + K y closed (v: the new inputs, all outputs kept).

    Raises
    ------
    ValueError
        When the interconnection is ill-posed (I - D K singular).
    """
    A, B, C, D = _mats(S)
    X = np.eye(D.shape[0]) - D @ K
    if np.linalg.cond(X) > 1e12:
        raise ValueError("the interconnection is ill-posed: I - D K is singular (an algebraic loop)")
    Xi = np.linalg.inv(X)
    return ct.ss(A + B @ K @ Xi @ C, B + B @ K @ Xi @ D, Xi @ C, Xi @ D)


def _combine(parts, build):
    """Interconnect uncertain systems: ``parts`` are UncertainSystems; ``build(G, io)`` gets
    their certain parts side by side (G = blkdiag of the u -> y parts, with the uncertainty
    channels first) and returns (K, Bin, Cout): close u = v + K y over the certain channels,
    then the new inputs are Bin v_new and outputs Cout y (matrices over the certain channels)."""
    Ps = [p.P for p in parts]
    S = _blkdiag(*Ps)
    # permute so that every part's w / z come first, in part order, then every u / y
    w_idx, u_idx, z_idx, y_idx = [], [], [], []
    oi = oo = 0
    for p in parts:
        w_idx += list(range(oi, oi + p.nw))
        u_idx += list(range(oi + p.nw, oi + p.P.ninputs))
        z_idx += list(range(oo, oo + p.nz))
        y_idx += list(range(oo + p.nz, oo + p.P.noutputs))
        oi += p.P.ninputs
        oo += p.P.noutputs
    S = _sub(S, z_idx + y_idx, w_idx + u_idx)
    nw, nz = len(w_idx), len(z_idx)
    nu, ny = len(u_idx), len(y_idx)
    K, Bin, Cout = build(nu, ny)
    Kfull = np.zeros((nw + nu, nz + ny))
    Kfull[nw:, nz:] = K
    S = _static_feedback(S, Kfull)
    A, B, C, D = _mats(S)
    Tin = np.block([[np.eye(nw), np.zeros((nw, Bin.shape[1]))], [np.zeros((nu, nw)), Bin]])
    Tout = np.block([[np.eye(nz), np.zeros((nz, ny))], [np.zeros((Cout.shape[0], nz)), Cout]])
    P = ct.ss(A, B @ Tin, Tout @ C, Tout @ D @ Tin)
    return UncertainSystem(P, [o for p in parts for o in p.occurrences])


def _scalar(x: UncertainSystem) -> bool:
    return (x.ninputs, x.noutputs) == (1, 1)


# -- interconnections --------------------------------------------------------------------

def series(sys1, sys2) -> UncertainSystem:
    """sys2 after sys1 (``sys2 @ sys1``; a scalar multiplies every channel).

    Parameters
    ----------
    sys1, sys2 : UncertainSystem, control.StateSpace, control.TransferFunction, array-like or float
        The first and the second system.

    Returns
    -------
    UncertainSystem
        Inputs those of sys1, outputs those of sys2.

    Raises
    ------
    ValueError
        When sys1's outputs do not match sys2's inputs.

    Examples
    --------
    >>> a = ureal("a", 2.0, plusminus=1.0)
    >>> float(usubs(series(a, 3.0), a=2.5).D[0, 0])          # 3 a
    7.5
    """
    a, b = _as_uss(sys1), _as_uss(sys2)
    if a.noutputs != b.ninputs:
        # a scalar (certain or not) multiplies every channel: it becomes scalar * I
        if _scalar(b):
            b = append(*[b] * a.noutputs)
        elif _scalar(a):
            a = append(*[a] * b.ninputs)
        if a.noutputs != b.ninputs:
            raise ValueError(f"series: {a.noutputs} outputs cannot feed {b.ninputs} inputs")

    def build(nu, ny):
        na_u, na_y = a.ninputs, a.noutputs
        K = np.zeros((nu, ny))
        K[na_u:, :na_y] = np.eye(na_y)                # u_b = y_a
        Bin = np.zeros((nu, na_u))
        Bin[:na_u] = np.eye(na_u)
        Cout = np.zeros((b.noutputs, ny))
        Cout[:, na_y:] = np.eye(b.noutputs)
        return K, Bin, Cout
    return _combine([a, b], build)


def parallel(sys1, sys2) -> UncertainSystem:
    """sys1 + sys2 (same input, outputs added; a scalar is broadcast over the channels).

    Parameters
    ----------
    sys1, sys2 : UncertainSystem, control.StateSpace, control.TransferFunction, array-like or float
        The two systems.

    Returns
    -------
    UncertainSystem
        The sum.

    Raises
    ------
    ValueError
        When the sizes differ.

    Examples
    --------
    >>> a = ureal("a", 2.0, plusminus=1.0)
    >>> float(usubs(parallel(a, -1.0), a=2.5).D[0, 0])       # a - 1
    1.5
    """
    a, b = _as_uss(sys1), _as_uss(sys2)
    # a scalar added to a square system is scalar * I
    if _scalar(a) and not _scalar(b) and b.ninputs == b.noutputs:
        a = append(*[a] * b.ninputs)
    elif _scalar(b) and not _scalar(a) and a.ninputs == a.noutputs:
        b = append(*[b] * a.ninputs)
    if (a.ninputs, a.noutputs) != (b.ninputs, b.noutputs):
        raise ValueError(f"parallel: sizes differ ({a.noutputs}x{a.ninputs} and {b.noutputs}x{b.ninputs})")

    def build(nu, ny):
        m, p = a.ninputs, a.noutputs
        Bin = np.vstack([np.eye(m), np.eye(m)])
        Cout = np.hstack([np.eye(p), np.eye(p)])
        return np.zeros((nu, ny)), Bin, Cout
    return _combine([a, b], build)


def append(*systems) -> UncertainSystem:
    """Block-diagonal: inputs and outputs of each system side by side.

    Parameters
    ----------
    *systems : UncertainSystem, control.StateSpace, control.TransferFunction, array-like or float
        The systems, in order.

    Returns
    -------
    UncertainSystem
        Inputs and outputs of every system, in the order given.

    Examples
    --------
    >>> a = ureal("a", 2.0, plusminus=1.0)
    >>> usubs(append(a, 5.0), a=3.0).D.tolist()
    [[3.0, 0.0], [0.0, 5.0]]
    """
    parts = [_as_uss(s) for s in systems]

    def build(nu, ny):
        return np.zeros((nu, ny)), np.eye(nu), np.eye(ny)
    return _combine(parts, build)


def feedback(sys1, sys2=1.0, sign: int = -1) -> UncertainSystem:
    """sys1 with sys2 in its feedback path: y = sys1 (v + sign * sys2 y) (negative by default).

    Parameters
    ----------
    sys1 : UncertainSystem, control.StateSpace, control.TransferFunction, array-like or float
        The forward path.
    sys2 : UncertainSystem, control.StateSpace, control.TransferFunction, array-like or float
        The feedback path (default 1: unity feedback; a scalar acts on every channel of a
        square sys1).
    sign : int
        -1 for negative, +1 for positive feedback.

    Returns
    -------
    UncertainSystem
        The closed loop, v -> y.

    Raises
    ------
    ValueError
        When the sizes do not close a loop, or the loop is ill-posed.

    Examples
    --------
    >>> import control as ct
    >>> k = ureal("k", 2.0, percentage=50)
    >>> usubs(feedback(k * ct.tf([1.0], [1.0, 1.0])), k=3.0).poles()   # 1 / (s + 1 + k)
    array([-4.+0.j])
    """
    a, b = _as_uss(sys1), _as_uss(sys2)
    if _scalar(b) and a.noutputs == a.ninputs > 1:
        b = append(*[b] * a.noutputs)
    if b.ninputs != a.noutputs or b.noutputs != a.ninputs:
        raise ValueError(f"feedback: sys2 must be {a.ninputs}x{a.noutputs}, got {b.noutputs}x{b.ninputs}")

    def build(nu, ny):
        m, p = a.ninputs, a.noutputs
        K = np.zeros((nu, ny))
        K[:m, p:] = sign * np.eye(m)                  # u_a = v + sign y_b
        K[m:, :p] = np.eye(p)                         # u_b = y_a
        Bin = np.vstack([np.eye(m), np.zeros((nu - m, m))])
        Cout = np.hstack([np.eye(p), np.zeros((p, ny - p))])
        return K, Bin, Cout
    return _combine([a, b], build)


def connect(systems, Q, inputs, outputs) -> UncertainSystem:
    """The interconnection of ``systems`` (python-control's classic ``connect``): the systems are
    appended; ``Q`` rows ``[i, j, k, ...]`` (1-based, negative for negative feedback) feed input
    ``i`` of the appended system from the sum of its outputs ``j, k, ...``; ``inputs`` and
    ``outputs`` (1-based) are the external ones kept.

    Parameters
    ----------
    systems : list of UncertainSystem, control.StateSpace, control.TransferFunction, array-like or float
        The systems, appended in order (:func:`append`).
    Q : array-like of int
        Interconnection rows ``[i, j, k, ...]``: input ``i`` of the appended system is fed
        by the sum of its outputs ``j, k, ...`` (1-based; negative: subtracted; 0: unused).
    inputs, outputs : list of int
        The appended system's inputs and outputs (1-based) that are kept as the external
        ones, in this order.

    Returns
    -------
    UncertainSystem
        The interconnection, ``inputs`` -> ``outputs``.

    Raises
    ------
    ValueError
        When an index is out of range, or the loop is ill-posed.

    Examples
    --------
    Unity negative feedback around a G (its input 1 from its output 1, negated):

    >>> import control as ct
    >>> a = ureal("a", 2.0, plusminus=1.0)
    >>> loop = connect([a * ct.tf([1.0], [1.0, 2.0])], [[1, -1]], inputs=[1], outputs=[1])
    >>> usubs(loop, a=1.0).poles()
    array([-3.+0.j])
    """
    parts = [_as_uss(s) for s in systems]
    nu_t, ny_t = sum(p.ninputs for p in parts), sum(p.noutputs for p in parts)
    for name, idx, n in (("inputs", inputs, nu_t), ("outputs", outputs, ny_t)):
        if any(not 1 <= int(i) <= n for i in idx):
            raise ValueError(f"connect: {name} must be between 1 and {n}, got {list(idx)}")

    def build(nu, ny):
        K = np.zeros((nu, ny))
        for row in Q:
            i = int(row[0])
            if not 1 <= i <= nu:
                raise ValueError(f"connect: Q names input {i}, but there are {nu}")
            for j in row[1:]:
                j = int(j)
                if j == 0:
                    continue
                if not 1 <= abs(j) <= ny:
                    raise ValueError(f"connect: Q names output {abs(j)}, but there are {ny}")
                K[i - 1, abs(j) - 1] += np.sign(j)
        Bin = np.zeros((nu, len(inputs)))
        for c, i in enumerate(inputs):
            Bin[int(i) - 1, c] = 1.0
        Cout = np.zeros((len(outputs), ny))
        for r, j in enumerate(outputs):
            Cout[r, int(j) - 1] = 1.0
        return K, Bin, Cout
    return _combine(parts, build)


def hstack(*systems) -> UncertainSystem:
    """[S1, S2, ...]: the inputs side by side, the outputs added (same number of outputs).

    Parameters
    ----------
    *systems : UncertainSystem, control.StateSpace, control.TransferFunction, array-like or float
        The parts, left to right.

    Returns
    -------
    UncertainSystem
        The row of the parts.

    Raises
    ------
    ValueError
        When the parts have different numbers of outputs.

    Examples
    --------
    >>> a = ureal("a", 2.0, plusminus=1.0)
    >>> usubs(hstack(a, 1.0), a=3.0).D.tolist()
    [[3.0, 1.0]]
    """
    parts = [_as_uss(x) for x in systems]
    p = parts[0].noutputs
    if any(x.noutputs != p for x in parts):
        raise ValueError(f"hstack: every part needs {p} outputs, got {[x.noutputs for x in parts]}")

    def build(nu, ny):
        return np.zeros((nu, ny)), np.eye(nu), np.hstack([np.eye(p)] * len(parts))
    return _combine(parts, build)


def vstack(*systems) -> UncertainSystem:
    """[S1; S2; ...]: one input for all (same number of inputs), the outputs stacked.

    Parameters
    ----------
    *systems : UncertainSystem, control.StateSpace, control.TransferFunction, array-like or float
        The parts, top to bottom.

    Returns
    -------
    UncertainSystem
        The column of the parts.

    Raises
    ------
    ValueError
        When the parts have different numbers of inputs.

    Examples
    --------
    >>> a = ureal("a", 2.0, plusminus=1.0)
    >>> usubs(vstack(a, 1.0), a=3.0).D.tolist()
    [[3.0], [1.0]]
    """
    parts = [_as_uss(x) for x in systems]
    m = parts[0].ninputs
    if any(x.ninputs != m for x in parts):
        raise ValueError(f"vstack: every part needs {m} inputs, got {[x.ninputs for x in parts]}")

    def build(nu, ny):
        return np.zeros((nu, ny)), np.vstack([np.eye(m)] * len(parts)), np.eye(ny)
    return _combine(parts, build)


def block(rows) -> UncertainSystem:
    """An uncertain matrix from a nested list of parts (numbers, arrays or uncertain systems),
    like ``numpy.block``.

    Parameters
    ----------
    rows : list of list of UncertainSystem, control.StateSpace, control.TransferFunction, array-like or float
        The parts, row by row: the parts of a row have the same number of outputs, the rows
        the same number of inputs.

    Returns
    -------
    UncertainSystem
        The assembled matrix (:func:`vstack` of the :func:`hstack` of each row).

    Raises
    ------
    ValueError
        When the sizes of the parts do not fit together.

    Examples
    --------
    >>> a = ureal("a", 2.0, plusminus=1.0)
    >>> usubs(block([[a, 0.0], [1.0, a * a]]), a=3.0).D.tolist()
    [[3.0, 0.0], [1.0, 9.0]]
    """
    return vstack(*[hstack(*r) for r in rows])


def state_space(A, B, C, D) -> UncertainSystem:
    """x' = A x + B u, y = C x + D u with uncertain matrices (MATLAB's ``ss`` of ``umat``s):
    the static [[A, B], [C, D]] closed over n integrators.

    Parameters
    ----------
    A, B, C, D : UncertainSystem, array-like or float
        The (uncertain) static matrices: A n x n, B n x m, C p x n, D p x m.

    Returns
    -------
    UncertainSystem
        The system with n states, m inputs and p outputs.

    Raises
    ------
    ValueError
        When A is not square, or the sizes do not fit together.

    Examples
    --------
    x' = -a x + u with a in [1, 3]:

    >>> a = ureal("a", 2.0, plusminus=1.0)
    >>> usubs(state_space(-1 * a, 1.0, 1.0, 0.0), a=3.0).poles()
    array([-3.+0.j])
    """
    H = block([[A, B], [C, D]])
    n = _as_uss(A).noutputs
    if _as_uss(A).ninputs != n:
        raise ValueError(f"state_space: A must be square, got {_as_uss(A).noutputs}x{_as_uss(A).ninputs}")
    integ = _ss(ct.ss(np.zeros((n, n)), np.eye(n), np.eye(n), np.zeros((n, n))))
    nu, ny = H.ninputs - n, H.noutputs - n
    Q = [[i + 1, H.noutputs + ny * 0 + i + 1] for i in range(n)] + \
        [[H.ninputs + i + 1, i + 1] for i in range(n)]
    return connect([H, integ], Q, inputs=list(range(n + 1, n + nu + 1)),
                   outputs=list(range(n + 1, n + ny + 1)))


def inv(sys) -> UncertainSystem:
    """The inverse system (u from y), for a system whose feedthrough from u to y is invertible
    at Delta = 0 (an uncertain matrix, say: ``inv(M_nom + dM)``).

    Parameters
    ----------
    sys : UncertainSystem, control.StateSpace, control.TransferFunction, array-like or float
        The system to invert.

    Returns
    -------
    UncertainSystem
        The inverse, y -> u, with the same atoms.

    Raises
    ------
    ValueError
        When the nominal feedthrough is not square and invertible.

    Examples
    --------
    >>> a = ureal("a", 2.0, plusminus=1.0)
    >>> float(usubs(inv(a + 3.0), a=1.0).D[0, 0])            # 1 / (a + 3)
    0.25
    """
    s = _as_uss(sys)
    A, B, C, D = _mats(s.P)
    nw, nz = s.nw, s.nz
    B1, B2, C1, C2 = B[:, :nw], B[:, nw:], C[:nz], C[nz:]
    D11, D12, D21, D22 = D[:nz, :nw], D[:nz, nw:], D[nz:, :nw], D[nz:, nw:]
    if D22.shape[0] != D22.shape[1] or np.linalg.cond(D22) > 1e12:
        raise ValueError("inv: the nominal feedthrough must be square and invertible")
    Di = np.linalg.inv(D22)          # u = Di (y - C2 x - D21 w)
    An = A - B2 @ Di @ C2
    Bn = np.hstack([B1 - B2 @ Di @ D21, B2 @ Di])
    Cn = np.vstack([C1 - D12 @ Di @ C2, -Di @ C2])
    Dn = np.block([[D11 - D12 @ Di @ D21, D12 @ Di], [-Di @ D21, Di]])
    return UncertainSystem(ct.ss(An, Bn, Cn, Dn), s.occurrences)


# -- analysis ---------------------------------------------------------------------------

def lftdata(sys, reduce: bool = True):
    """(M, blk, atoms): the system as M (a StateSpace, inputs [w; u], outputs [z; y]) closed by
    Delta = blkdiag(delta_1 I_r1, ...) over ``blk`` (MATLAB rows: ``[-r, 0]`` for a real
    parameter repeated r times, ``[p, q]`` for a p x q LTI block), normalized to
    ||delta_k|| <= 1, in the order of ``atoms`` (first occurrence).

    With ``reduce`` the repetitions of each real parameter are cut to what the system needs
    (MATLAB's ``simplify``, basic): where the channels of delta I_r act on the rest of the
    system through fewer than r directions (columns of [B; D] or rows of [C, D] of rank
    rho < r), they are replaced by rho channels; exact, since delta commutes with any matrix.

    Parameters
    ----------
    sys : UncertainSystem, control.StateSpace, control.TransferFunction, array-like or float
        The system (a certain one has no atoms and an empty ``blk``).
    reduce : bool
        Cut the repetitions of each real parameter to what the system needs.

    Returns
    -------
    M : control.StateSpace
        Inputs [w; u], outputs [z; y], the uncertainty channels in the order of ``blk``.
    blk : numpy.ndarray of int, shape (len(atoms), 2)
        The block structure, one MATLAB row per atom.
    atoms : list of Atom
        The atoms, in the order of first occurrence.

    Raises
    ------
    ValueError
        When an LTI atom occurs more than once (a repeated full block is not a structure
        ``mussv`` handles).

    Examples
    --------
    a^2 b: a twice, b once (blocks in the order of first occurrence: b acts first):

    >>> a, b = ureal("a", 2.0, plusminus=1.0), ureal("b", 1.0, plusminus=0.5)
    >>> M, blk, atoms = lftdata(a * a * b)
    >>> blk.tolist(), [t.name for t in atoms]
    ([[-1, 0], [-2, 0]], ['b', 'a'])
    """
    s = _as_uss(sys)
    atoms = s.atoms
    wpos, zpos = {a.name: [] for a in atoms}, {a.name: [] for a in atoms}
    iw = iz = 0
    for a, nw, nz in s.occurrences:
        wpos[a.name] += list(range(iw, iw + nw))
        zpos[a.name] += list(range(iz, iz + nz))
        iw, iz = iw + nw, iz + nz
    for a in atoms:
        if a.kind != "real" and len(wpos[a.name]) != a.shape[0]:
            raise ValueError(f"lftdata: the LTI uncertainty {a.name!r} occurs more than once")
    worder = [i for a in atoms for i in wpos[a.name]] + list(range(s.nw, s.P.ninputs))
    zorder = [i for a in atoms for i in zpos[a.name]] + list(range(s.nz, s.P.noutputs))
    M = _sub(s.P, zorder, worder)
    widths = [len(wpos[a.name]) if a.kind == "real" else None for a in atoms]
    if reduce:
        M, widths = _reduce(M, atoms, [len(wpos[a.name]) for a in atoms], [len(zpos[a.name]) for a in atoms])
    blk = [[-widths[k], 0] if a.kind == "real" else [a.shape[0], a.shape[1]] for k, a in enumerate(atoms)]
    return M, np.array(blk, dtype=int).reshape(-1, 2), atoms


def _reduce(M: ct.StateSpace, atoms, nws, nzs, sweeps: int = 6, hidden: list | None = None):
    """Fewer channels per repeated real parameter (see :func:`lftdata`).

    For one parameter delta, with its channels w = delta z and z = A_d w + B_d r, the rest of
    the system (states, the other channels, the certain inputs and outputs, all together r)
    sees delta only through s_rest = C_d w + D_rest r: a transfer function in 1 / delta with
    the realization (A_d, B_d, C_d).  Its unobservable and uncontrollable parts (a Kalman
    decomposition in the variable 1 / delta) are dropped, which leaves the map from r to the
    rest's signals unchanged for every delta, the other parameters and s: exact, since delta
    commutes with any matrix.  Three copies of 1 / m in x2' = (u - c x2 - k x1) / m, say,
    become one.  What is dropped can only be an algebraic loop that nothing sees, so the
    LFT loses, at most, a well-posedness condition that the system it represents never had.

    Parameters
    ----------
    M : control.StateSpace
        Inputs [w; u], outputs [z; y], the channels in the order of ``atoms``.
    atoms : list of Atom
        The distinct atoms; only the real ones are reduced.
    nws, nzs : list of int
        Each atom's number of w and z channels.
    sweeps : int
        Passes over the atoms (a reduction of one can expose one of another).
    hidden : list, optional
        When given, (atom index, eigenvalues) of each dropped part's A_d is appended to it:
        the LFT before the reduction is ill-posed at delta = 1 / lambda for each real one,
        which the reduced LFT no longer is (:func:`dexlib.robust.robstab` accounts for it).

    Returns
    -------
    (control.StateSpace, list of int)
        The reduced M and each atom's number of channels.
    """
    A, B, C, D = _mats(M)
    nws, nzs = list(nws), list(nzs)
    scale = max(1.0, np.abs(np.block([[A, B], [C, D]])).max(initial=0.0))
    tol = 1e-11 * scale
    for _ in range(sweeps):
        changed = False
        for k, a in enumerate(atoms):
            if a.kind != "real" or nws[k] == 0:
                continue
            w0, z0 = sum(nws[:k]), sum(nzs[:k])
            r = nws[k]
            w, z = slice(w0, w0 + r), slice(z0, z0 + r)
            for side in ("cols", "rows"):
                Ad = D[z, w]
                notz = list(range(z0)) + list(range(z0 + r, D.shape[0]))
                notw = list(range(w0)) + list(range(w0 + r, D.shape[1]))
                if side == "cols":      # what the rest sees of w: observability of (A_d, C_d)
                    T = _krylov_rows(np.vstack([B[:, w], D[notz][:, w]]), Ad, tol)
                else:                   # what of z the rest drives: controllability of (A_d, B_d)
                    T = _krylov_rows(np.hstack([C[z], D[z][:, notw]]).T, Ad.T, tol)
                rho = T.shape[0]
                if rho >= r:
                    continue
                if hidden is not None:
                    T2 = sla.null_space(T).T if rho else np.eye(r)
                    hidden.append((k, np.linalg.eigvals(T2 @ Ad @ T2.T)))
                # w = T.T v, z' = T z: the part of the channels that matters, in an orthonormal basis
                Tin = np.eye(B.shape[1])[:, list(range(w0)) + list(range(w0 + r, B.shape[1]))]
                Tin = np.hstack([Tin[:, :w0], np.zeros((B.shape[1], rho)), Tin[:, w0:]])
                Tin[w0:w0 + r, w0:w0 + rho] = T.T
                Tout = np.eye(C.shape[0])[list(range(z0)) + list(range(z0 + r, C.shape[0]))]
                Tout = np.vstack([Tout[:z0], np.zeros((rho, C.shape[0])), Tout[z0:]])
                Tout[z0:z0 + rho, z0:z0 + r] = T
                B, C, D = B @ Tin, Tout @ C, Tout @ D @ Tin
                nws[k] = nzs[k] = r = rho
                w, z = slice(w0, w0 + r), slice(z0, z0 + r)
                changed = True
                if r == 0:
                    break
        if not changed:
            break
    return ct.ss(A, B, C, D), nws


def _krylov_rows(X: np.ndarray, Ad: np.ndarray, tol: float) -> np.ndarray:
    """Orthonormal rows spanning the row space of [X; X Ad; X Ad^2; ...] (an observability
    matrix), built a step at a time (at most as many steps as Ad has rows).

    Parameters
    ----------
    X : ndarray (p, r)
    Ad : ndarray (r, r)
    tol : float
        Singular values at or below it count as zero.

    Returns
    -------
    ndarray (rho, r)
    """
    r = Ad.shape[0]

    def orth(Y):
        if Y.shape[0] == 0:
            return np.zeros((0, r))
        _, S_, Vt = np.linalg.svd(Y, full_matrices=False)
        return Vt[: int((S_ > tol).sum())]
    V = orth(X)
    for _ in range(r):
        V2 = orth(np.vstack([V, V @ Ad]))
        if V2.shape[0] == V.shape[0]:
            break
        V = V2
    return V


def _delta_matrix(s: UncertainSystem, values: dict) -> np.ndarray:
    """Delta in channel order (w = Delta z) for normalized values per atom name."""
    rows = []
    for a, nw, nz in s.occurrences:
        v = values[a.name]
        rows.append(np.eye(nw) * float(v) if a.kind == "real" else np.real_if_close(np.asarray(v)).reshape(nw, nz))
    if any(np.iscomplexobj(r) for r in rows):
        raise ValueError("close: a complex LTI value gives a complex system; pass a real matrix")
    return _bd([np.asarray(r, float) for r in rows])


def close(sys, normalized: dict) -> ct.StateSpace:
    """The certain system for normalized values of the atoms (real delta in [-1, 1]; an LTI
    atom as a constant matrix of norm <= 1).

    Raises
    ------
    ValueError
        When an atom has no value, or the LFT is ill-posed for these values.

    Examples
    --------
    >>> a = ureal("a", 2.0, plusminus=1.0)
    >>> float(close(a * a, {"a": -1.0}).D[0, 0])            # a = 1
    1.0
    """
    s = _as_uss(sys)
    missing = [a.name for a in s.atoms if a.name not in normalized]
    if missing:
        raise ValueError(f"no value for the uncertain element(s) {missing}")
    Dl = _delta_matrix(s, normalized)
    K = np.zeros((s.P.ninputs, s.P.noutputs))
    K[:s.nw, :s.nz] = Dl
    S = _static_feedback(s.P, K)
    return _sub(S, range(s.nz, s.P.noutputs), range(s.nw, s.P.ninputs))


def usubs(sys, **values) -> ct.StateSpace:
    """The certain system with the real parameters at the given *actual* values (and every
    other atom at its nominal value): ``usubs(loop, k=2.5)``.

    Parameters
    ----------
    sys : UncertainSystem, control.StateSpace, control.TransferFunction, array-like or float
        The uncertain system.
    **values : float
        Actual values of real parameters, by name.

    Returns
    -------
    control.StateSpace
        The certain system, u -> y.

    Raises
    ------
    ValueError
        For a name that is not an atom of the system, a value for LTI dynamics (give those to
        :func:`close`), or values at which the LFT is ill-posed.

    Examples
    --------
    >>> a = ureal("a", 2.0, plusminus=1.0)
    >>> float(usubs(a * a + 1.0, a=3.0).D[0, 0])
    10.0
    """
    s = _as_uss(sys)
    names = {a.name: a for a in s.atoms}
    bad = [k for k in values if k not in names]
    if bad:
        raise ValueError(f"usubs: {bad} are not uncertain elements of this system ({sorted(names)})")
    norm = {}
    for a in s.atoms:
        if a.name in values:
            if a.kind != "real":
                raise ValueError(f"usubs: {a.name!r} is LTI dynamics; pass it to close() as a matrix")
            norm[a.name] = (float(values[a.name]) - a.nominal) / a.half_width
        else:
            norm[a.name] = 0.0 if a.kind == "real" else np.zeros(a.shape)
    return close(s, norm)


def usample(sys, n: int = 1, seed: int = 0) -> list:
    """``n`` certain instances (MATLAB's ``usample``): real parameters uniform over their range,
    each LTI atom a random constant real matrix of norm uniform in [0, bound] (a static sample
    of the dynamics).  Returns a list of (StateSpace, normalized values).

    Parameters
    ----------
    sys : UncertainSystem, control.StateSpace, control.TransferFunction, array-like or float
        The uncertain system.
    n : int
        Number of instances.
    seed : int
        Seed of the random generator (``numpy.random.default_rng``).

    Returns
    -------
    list of (control.StateSpace, dict)
        Each instance, and the normalized values by atom name that give it (a float for a real
        parameter, a matrix for an LTI atom).

    Examples
    --------
    >>> a = ureal("a", 2.0, plusminus=1.0)
    >>> [round(float(S.D[0, 0]), 3) for S, _ in usample(a, 3, seed=1)]
    [2.024, 2.901, 1.288]
    """
    s = _as_uss(sys)
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(int(n)):
        vals = {}
        for a in s.atoms:
            if a.kind == "real":
                vals[a.name] = float(rng.uniform(-1.0, 1.0))
            else:
                X = rng.normal(size=a.shape)
                vals[a.name] = X / np.linalg.norm(X, 2) * rng.uniform()
        out.append((close(s, vals), vals))
    return out


def as_m_delta(M, blk, who: str):
    """(M, blk) for the analysis functions: an :class:`UncertainSystem` gives its loop seen by
    Delta (w -> z of :func:`lftdata`) and its block structure; anything else passes through.

    Raises
    ------
    ValueError
        When an uncertain system is given together with a ``blk`` that differs from its own.
    """
    if not isinstance(M, UncertainSystem):
        return M, blk
    P, b, _ = lftdata(M)
    if blk is not None and not np.array_equal(np.asarray(blk), b):
        raise ValueError(f"{who}: the uncertain system has the structure {b.tolist()}; do not pass another blk")
    # stability is the loop seen by Delta (w -> z); the certain channels take no part in it
    nw, nz = dims(parse_blk(b))
    return _sub(P, range(nz), range(nw)), b
