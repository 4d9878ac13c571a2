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

Transfer functions with uncertain coefficients are written as in MATLAB: ``s = tf("s")`` (or
python-control's ``tf("s")``) and ``1 / (m*s**2 + c*s + k)``, or ``tf(1, [m, c, k])``
(:class:`UncertainTF`).  Interconnections: :func:`feedback`, :func:`series`, :func:`parallel`,
:func:`lft`, :func:`connect` (by index) and :func:`interconnect` (by signal name, through
python-control's own).

python-control's functions themselves (``ct.feedback``, ``ct.step_response``,
``ct.frequency_response``, ...) take one certain system, and an uncertain system is a set of
them, so they do not take it: give them an instance, ``sys.nominal``, ``usubs(sys, m=1.2)``
or each of ``usample(sys, 20)``.
"""
from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np
import scipy.linalg as sla

from .blocks import NoUncertaintyError, dims, parse_blk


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


def _or_rational(op):
    """An UncertainSystem operator that hands the operation to :class:`UncertainTF` when the
    system is a static scalar and the other operand an UncertainTF or an improper SISO
    transfer function (a polynomial in ``s``)."""
    def wrapped(self, other):
        if _static_scalar(self) and _wants_rational(other):
            return getattr(UncertainTF.of(self), op.__name__)(other)
        return op(self, other)
    wrapped.__name__, wrapped.__doc__ = op.__name__, op.__doc__
    return wrapped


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
    signals : tuple of (str, list of str, list of str), optional
        The system's name and the names of its certain inputs and outputs, for
        :func:`interconnect` (given with :func:`uss`; arithmetic does not carry them).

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

    def __init__(self, P: ct.StateSpace, occurrences: list, signals: tuple | None = None):
        self.P = P
        self.occurrences = list(occurrences)       # [(Atom, nw_k, nz_k)]
        self.signals = signals                     # (name, input names, output names) for interconnect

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
    # With an improper transfer function (``s``, ``s**2``) or an UncertainTF, a static scalar
    # goes through rational arithmetic (:class:`UncertainTF`): ``m*s**2 + c*s + k`` has no
    # state space until it is divided into a proper ratio.
    @_or_rational
    def __add__(self, other):
        return parallel(self, other)

    @_or_rational
    def __radd__(self, other):
        return parallel(other, self)

    @_or_rational
    def __sub__(self, other):
        return parallel(self, -1.0 * _as_uss(other))

    @_or_rational
    def __rsub__(self, other):
        return parallel(other, -1.0 * self)

    def __neg__(self):
        return -1.0 * self

    def __matmul__(self, other):
        return series(other, self)

    def __rmatmul__(self, other):
        return series(self, other)

    @_or_rational
    def __mul__(self, other):
        return series(other, self)

    @_or_rational
    def __rmul__(self, other):
        return series(self, other)

    @_or_rational
    def __truediv__(self, other):
        if np.ndim(other) == 0 and not isinstance(other, (UncertainSystem, ct.LTI)):
            return (1.0 / float(other)) * self
        return self @ inv(other)

    @_or_rational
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


def uss(sys, name: str | None = None, inputs=None, outputs=None) -> UncertainSystem:
    """A certain system (StateSpace, TransferFunction, array or number) as an uncertain one, or
    an uncertain one with signal names for :func:`interconnect`.

    Parameters
    ----------
    sys : UncertainSystem, UncertainTF, control.StateSpace, control.TransferFunction, array-like or float
        Continuous time; a matrix or a number is a static gain.
    name : str, optional
        The system's name (python-control's ``name=``); needed with ``inputs`` and ``outputs``.
    inputs, outputs : str or list of str, optional
        Names of the certain inputs and outputs, as python-control's ``inputs=`` and
        ``outputs=`` (a single name for several channels becomes ``name[0]``, ``name[1]``, ...).

    Returns
    -------
    UncertainSystem
        The same system (with no atoms, for a certain one), carrying the names if given.

    Raises
    ------
    ValueError
        For a discrete-time system, an array that is not a matrix or a number, or names that do
        not match the number of channels.

    Examples
    --------
    >>> import control as ct
    >>> uss(ct.tf([1.0], [1.0, 1.0])).nominal.poles()
    array([-1.+0.j])
    >>> uss(ureal("k", 2.0, plusminus=1.0), name="K", inputs="e", outputs="u").signals
    ('K', ['e'], ['u'])
    """
    s = _as_uss(sys)
    if name is None and inputs is None and outputs is None:
        return s
    if not (isinstance(name, str) and name) or inputs is None or outputs is None:
        raise ValueError("uss: signal names need all three of name, inputs and outputs")
    ins, outs = _labels(inputs, s.ninputs, "inputs"), _labels(outputs, s.noutputs, "outputs")
    return UncertainSystem(s.P, s.occurrences, (name, ins, outs))


def _labels(names, n: int, what: str) -> list:
    if isinstance(names, str):
        return [names] if n == 1 else [f"{names}[{i}]" for i in range(n)]
    names = [str(x) for x in names]
    if len(names) != n:
        raise ValueError(f"uss: {len(names)} names for {n} {what}")
    return names


def interconnect(syslist, connections=None, inplist=(), outlist=(), **kwargs) -> UncertainSystem:
    """python-control's ``interconnect`` (signals joined by name) where some systems are
    uncertain: their uncertainty channels are carried through as extra inputs and outputs of
    python-control's own interconnection, and the result closes over the same atoms.

    Parameters
    ----------
    syslist : list of UncertainSystem or python-control systems
        The systems; an uncertain one carries its names (:func:`uss` with ``name``,
        ``inputs``, ``outputs``), a python-control one its own.
    connections : list, optional
        As in ``control.interconnect``; by default python-control joins equal signal names.
    inplist : sequence of str
        The external inputs, in this order (signal names as in ``control.interconnect``).
    outlist : sequence of str
        The external outputs, in this order.
    **kwargs
        Passed to ``control.interconnect`` (``check_unused=False``, say).

    Returns
    -------
    UncertainSystem
        ``inplist`` -> ``outlist``.

    Raises
    ------
    ValueError
        When an uncertain system has no signal names.

    Examples
    --------
    Unity feedback of k / (s + 1) by name:

    >>> import control as ct
    >>> k = ureal("k", 2.0, plusminus=1.0)
    >>> P = uss(k * ct.tf([1.0], [1.0, 1.0]), name="P", inputs="u", outputs="y")
    >>> e = ct.summing_junction(inputs=["r", "-y"], output="u")
    >>> loop = interconnect([P, e], inplist=["r"], outlist=["y"])
    >>> usubs(loop, k=3.0).poles()
    array([-4.+0.j])
    """
    parts, occurrences, ws, zs = [], [], [], []
    for i, s in enumerate(syslist):
        if not isinstance(s, (UncertainSystem, UncertainTF)):
            parts.append(s)
            continue
        if not isinstance(s, UncertainSystem) or s.signals is None:
            raise ValueError(f"interconnect: uncertain system {i} has no signal names; give them with "
                             f"uss(sys, name=..., inputs=..., outputs=...)")
        name, ins, outs = s.signals
        w, z = [f"_delta{i}_w{j}" for j in range(s.nw)], [f"_delta{i}_z{j}" for j in range(s.nz)]
        parts.append(ct.ss(s.P, inputs=w + ins, outputs=z + outs, name=name))
        occurrences += s.occurrences
        ws, zs = ws + w, zs + z
    T = ct.interconnect(parts, connections=connections, inplist=ws + list(inplist),
                        outlist=zs + list(outlist), **kwargs)
    return UncertainSystem(_ss(ct.ss(T.A, T.B, T.C, T.D)), occurrences)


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
    if isinstance(x, UncertainTF):
        return x.to_uss()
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
    ``outputs`` (1-based) are the external ones kept.  For signals joined by name,
    :func:`interconnect` (python-control's own ``interconnect``).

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
    return _integrate(H, n)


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


# -- rational functions with uncertain coefficients ----------------------------------------

def _static_scalar(x) -> bool:
    return isinstance(x, UncertainSystem) and x.P.nstates == 0 and _scalar(x)


def _improper_siso(x) -> bool:
    if not (isinstance(x, ct.TransferFunction) and x.issiso()):
        return False
    return len(np.trim_zeros(x.num[0][0], "f")) > len(np.trim_zeros(x.den[0][0], "f"))


def _wants_rational(x) -> bool:
    return isinstance(x, UncertainTF) or _improper_siso(x)


def _coef(c):
    """One coefficient: a float, or a static scalar UncertainSystem (``ureal`` arithmetic)."""
    if isinstance(c, UncertainSystem):
        if not _static_scalar(c):
            raise ValueError(f"tf: a coefficient must be a number or a static scalar uncertain expression, "
                             f"got {c!r}")
        return c
    if isinstance(c, ct.LTI) or np.ndim(c) != 0:
        raise ValueError(f"tf: a coefficient must be a number or a static scalar uncertain expression, got {c!r}")
    return float(c)


def _cadd(a, b):
    if isinstance(a, float) and isinstance(b, float):
        return a + b
    if isinstance(a, float) and a == 0.0:
        return b
    if isinstance(b, float) and b == 0.0:
        return a
    return parallel(a, b)


def _cmul(a, b):
    if isinstance(a, float) and isinstance(b, float):
        return a * b
    for x, y in ((a, b), (b, a)):
        if isinstance(x, float) and x == 0.0:
            return 0.0
        if isinstance(x, float) and x == 1.0:
            return y
    return series(a, b)


def _poly(coefs) -> tuple:
    """Coefficients, highest power first, with leading exact zeros dropped (one kept)."""
    p = [_coef(c) for c in np.atleast_1d(np.asarray(coefs, dtype=object)).tolist()]
    while len(p) > 1 and isinstance(p[0], float) and p[0] == 0.0:
        p = p[1:]
    if not p:
        raise ValueError("tf: a polynomial needs at least one coefficient")
    return tuple(p)


def _padd(p, q) -> tuple:
    n = max(len(p), len(q))
    p, q = (0.0,) * (n - len(p)) + tuple(p), (0.0,) * (n - len(q)) + tuple(q)
    return _poly([_cadd(a, b) for a, b in zip(p, q)])


def _pmul(p, q) -> tuple:
    out = [0.0] * (len(p) + len(q) - 1)
    for i, a in enumerate(p):
        for j, b in enumerate(q):
            out[i + j] = _cadd(out[i + j], _cmul(a, b))
    return _poly(out)


def _same(p, q) -> bool:
    return len(p) == len(q) and all(a is b or (isinstance(a, float) and isinstance(b, float) and a == b)
                                    for a, b in zip(p, q))


def _nominal_coef(c) -> float:
    return c if isinstance(c, float) else float(np.asarray(c.nominal.D)[0, 0])


class UncertainTF:
    """A SISO rational function num(s) / den(s) whose coefficients are numbers or static uncertain
    scalars (MATLAB's ``tf`` with ``ureal`` coefficients): the form in which
    ``1 / (m*s**2 + c*s + k)`` is written.  Made by :func:`tf` and by arithmetic of ``s =
    tf("s")`` (or python-control's ``tf("s")``) with ``ureal`` parameters; every function that
    takes an uncertain system takes it, once it is proper, through :meth:`to_uss`.

    Parameters
    ----------
    num, den : sequence of float or UncertainSystem
        Coefficients, highest power first; an uncertain one is a static scalar expression of
        ``ureal`` parameters.

    Attributes
    ----------
    num, den : tuple
        The coefficients, highest power first (leading exact zeros dropped).

    Examples
    --------
    >>> m, k = ureal("m", 1.0, percentage=20), ureal("k", 4.0, percentage=30)
    >>> s = tf("s")
    >>> G = 1 / (m * s**2 + 0.5 * s + k)
    >>> G
    UncertainTF(numerator degree 0, denominator degree 2; uncertain: m (real), k (real))
    >>> lftdata(G)[1].tolist()                 # each parameter once
    [[-1, 0], [-1, 0]]
    >>> usubs(G, m=2.0, k=8.0).poles().round(6).tolist()
    [(-0.125+1.99609j), (-0.125-1.99609j)]
    """

    __array_ufunc__ = None        # numpy scalars defer to these operators

    def __init__(self, num, den):
        self.num, self.den = _poly(num), _poly(den)
        if len(self.den) == 1 and isinstance(self.den[0], float) and self.den[0] == 0.0:
            raise ValueError("tf: the denominator is zero")

    @classmethod
    def of(cls, x) -> "UncertainTF":
        """``x`` (a number, a static scalar UncertainSystem, a SISO TransferFunction or an
        UncertainTF) as an UncertainTF; raises ValueError for anything else."""
        if isinstance(x, UncertainTF):
            return x
        if isinstance(x, ct.TransferFunction):
            if not x.issiso() or x.dt not in (0, None):
                raise ValueError(f"tf: only continuous-time SISO transfer functions combine with one, got {x!r}")
            return cls(x.num[0][0], x.den[0][0])
        return cls([x], [1.0])

    @property
    def proper(self) -> bool:
        """Whether the numerator's degree is at most the denominator's."""
        return len(self.num) <= len(self.den)

    @property
    def atoms(self) -> list:
        """The distinct atoms of the coefficients, in the order of first occurrence."""
        return _as_uss(append(*[c for c in self.num + self.den if not isinstance(c, float)] or [0.0])).atoms

    @property
    def nominal(self) -> ct.TransferFunction:
        """The transfer function with every parameter at its nominal value."""
        return ct.tf([_nominal_coef(c) for c in self.num], [_nominal_coef(c) for c in self.den])

    def __repr__(self):
        return (f"UncertainTF(numerator degree {len(self.num) - 1}, denominator degree {len(self.den) - 1}; "
                f"uncertain: {', '.join(f'{a.name} ({a.kind})' for a in self.atoms) or 'none'})")

    def to_uss(self) -> UncertainSystem:
        """The controllable canonical realization: den[0] q = u - (den[1:] . x), y = num . x + b0 q,
        with 1 / den[0] entering once and every other coefficient once.

        Raises
        ------
        ValueError
            When the function is improper, or the leading denominator coefficient is 0 at
            the nominal values.
        """
        if not self.proper:
            raise ValueError(f"tf: improper (numerator degree {len(self.num) - 1} > denominator degree "
                             f"{len(self.den) - 1}): it has no state space; divide it into a proper ratio first")
        n = len(self.den) - 1
        a0, a = self.den[0], self.den[1:]
        b = (0.0,) * (n + 1 - len(self.num)) + self.num
        if _nominal_coef(a0) == 0.0:
            raise ValueError("tf: the leading denominator coefficient is 0 at its nominal value")
        ia0 = 1.0 / a0 if isinstance(a0, float) else inv(a0)
        if n == 0:
            return _as_uss(_cmul(b[0], ia0))
        q = series(hstack(*[_cmul(-1.0, c) for c in a[::-1]], 1.0), ia0)       # over [x; u]
        top = np.hstack([np.eye(n, k=1), np.zeros((n, 1))])
        H = parallel(vstack(top, hstack(*b[:0:-1], 0.0)),
                     series(q, vstack(np.eye(n)[:, -1:], b[0])))
        return _integrate(H, n)

    # -- arithmetic ----------------------------------------------------------------------
    def _other(self, x):
        if _static_scalar(x) or isinstance(x, (UncertainTF, ct.TransferFunction)) or np.ndim(x) == 0 \
                and not isinstance(x, (UncertainSystem, ct.LTI)):
            return UncertainTF.of(x)
        return None            # a dynamic or MIMO system: the state-space operators take over

    def _binary(self, other, f, swap=False):
        o = self._other(other)
        if o is None:
            return NotImplemented
        return f(o, self) if swap else f(self, o)

    def __add__(self, other):
        return self._binary(other, _tf_add)

    def __radd__(self, other):
        return self._binary(other, _tf_add, swap=True)

    def __sub__(self, other):
        return self._binary(other, lambda x, y: _tf_add(x, -y))

    def __rsub__(self, other):
        return self._binary(other, lambda x, y: _tf_add(x, -y), swap=True)

    def __neg__(self):
        return UncertainTF([_cmul(-1.0, c) for c in self.num], self.den)

    def __mul__(self, other):
        return self._binary(other, _tf_mul)

    def __rmul__(self, other):
        return self._binary(other, _tf_mul, swap=True)

    def __truediv__(self, other):
        return self._binary(other, lambda x, y: _tf_mul(x, _tf_inv(y)))

    def __rtruediv__(self, other):
        return self._binary(other, lambda x, y: _tf_mul(x, _tf_inv(y)), swap=True)

    def __pow__(self, n):
        if not isinstance(n, (int, np.integer)):
            raise ValueError(f"tf: the exponent must be an integer, got {n!r}")
        base, out = (self if n >= 0 else _tf_inv(self)), UncertainTF([1.0], [1.0])
        for _ in range(abs(int(n))):
            out = _tf_mul(out, base)
        return out


def _tf_add(x: UncertainTF, y: UncertainTF) -> UncertainTF:
    if _same(x.den, y.den):
        return UncertainTF(_padd(x.num, y.num), x.den)
    return UncertainTF(_padd(_pmul(x.num, y.den), _pmul(y.num, x.den)), _pmul(x.den, y.den))


def _tf_mul(x: UncertainTF, y: UncertainTF) -> UncertainTF:
    return UncertainTF(_pmul(x.num, y.num), _pmul(x.den, y.den))


def _tf_inv(x: UncertainTF) -> UncertainTF:
    if len(x.num) == 1 and isinstance(x.num[0], float) and x.num[0] == 0.0:
        raise ValueError("tf: division by zero")
    return UncertainTF(x.den, x.num)


def tf(num, den=None):
    """MATLAB's ``tf`` with uncertain coefficients: ``tf("s")`` is the Laplace variable, and
    ``tf(num, den)`` the ratio of two polynomials (coefficients highest power first, each a
    number or a static ``ureal`` expression).

    Parameters
    ----------
    num : str, float, UncertainSystem or sequence of them
        ``"s"``, or the numerator's coefficients.
    den : float, UncertainSystem or sequence of them, optional
        The denominator's coefficients (required unless ``num`` is ``"s"``).

    Returns
    -------
    UncertainTF
        Arithmetic with numbers, ``ureal`` expressions, SISO transfer functions and other
        UncertainTFs stays rational; with any other system, and in every analysis function,
        a proper one becomes its state-space realization (:meth:`UncertainTF.to_uss`).

    Raises
    ------
    ValueError
        For a string other than ``"s"``, a missing or zero denominator, or a coefficient that is
        not a number or a static scalar.

    Examples
    --------
    MATLAB's ``tf(1, [m c k])``:

    >>> m = ureal("m", 1.0, percentage=20)
    >>> float(usubs(tf(1.0, [m, 0.5, 4.0]), m=1.2).dcgain())
    0.25
    """
    if isinstance(num, str):
        if num != "s" or den is not None:
            raise ValueError(f"tf: the only variable is 's', got tf({num!r}, {den!r})")
        return UncertainTF([1.0, 0.0], [1.0])
    if den is None:
        raise ValueError("tf: give the denominator's coefficients")
    return UncertainTF(num, den)


def _integrate(H: UncertainSystem, n: int) -> UncertainSystem:
    """Close the first n outputs of the static map H over [x; u] -> [x'; y] through n
    integrators back into its first n inputs."""
    integ = _ss(ct.ss(np.zeros((n, n)), np.eye(n), np.eye(n), np.zeros((n, n))))
    nu, ny = H.ninputs - n, H.noutputs - n
    Q = [[i + 1, H.noutputs + i + 1] for i in range(n)] + [[H.ninputs + i + 1, i + 1] for i in range(n)]
    return connect([H, integ], Q, inputs=list(range(n + 1, n + nu + 1)), outputs=list(range(n + 1, n + ny + 1)))


def lft(P, K, nu: int | None = None, ny: int | None = None) -> UncertainSystem:
    """The lower LFT F_l(P, K): the last ``nu`` inputs of P fed by K from the last ``ny``
    outputs of P, u = K y with no sign (python-control's ``StateSpace.lft``, MATLAB's
    ``lft(P, K)``), for uncertain P or K.

    Parameters
    ----------
    P : UncertainSystem, control.StateSpace, control.TransferFunction or UncertainTF
        The plant, inputs [w; u], outputs [z; y] (its certain channels).
    K : UncertainSystem, control.StateSpace, control.TransferFunction, UncertainTF or array-like
        The controller, y -> u.
    nu, ny : int, optional
        The sizes of u and y; by default K's outputs and inputs.

    Returns
    -------
    UncertainSystem
        w -> z, with the atoms of both.

    Raises
    ------
    ValueError
        When K's size is not ny -> nu, or P has fewer channels than that.

    Examples
    --------
    >>> import control as ct
    >>> a = ureal("a", 1.0, plusminus=0.5)
    >>> P = block([[0.0, 1.0], [1.0, a * ct.tf([1.0], [1.0, 1.0])]])    # y = w + a/(s+1) u
    >>> usubs(lft(P, -2.0), a=1.5).poles().real.round(6).tolist()       # 1 + 2 a / (s + 1) = 0
    [-4.0]
    """
    p, k = _as_uss(P), _as_uss(K)
    nu = k.noutputs if nu is None else int(nu)
    ny = k.ninputs if ny is None else int(ny)
    if (k.noutputs, k.ninputs) != (nu, ny):
        raise ValueError(f"lft: K maps {k.ninputs} inputs to {k.noutputs} outputs, not ny = {ny} to nu = {nu}")
    if p.ninputs < nu or p.noutputs < ny:
        raise ValueError(f"lft: P has {p.ninputs} inputs and {p.noutputs} outputs: fewer than nu = {nu}, ny = {ny}")
    nin, nout = p.ninputs - nu, p.noutputs - ny
    Q = [[nin + i + 1, p.noutputs + i + 1] for i in range(nu)] + \
        [[p.ninputs + j + 1, nout + j + 1] for j in range(ny)]
    return connect([p, k], Q, inputs=list(range(1, nin + 1)), outputs=list(range(1, nout + 1)))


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
            raise ValueError(f"lftdata: the LTI uncertainty {a.name!r} occurs more than once, and a repeated "
                             f"full block is not a structure mu handles. Write the system so that it enters "
                             f"once: build the certain part with an input for {a.name!r}'s output and an output "
                             f"for its input (connect, or ct.interconnect), multiply {a.name!r} in there, and "
                             f"close the rest around it with feedback, series or lft")
    worder = [i for a in atoms for i in wpos[a.name]] + list(range(s.nw, s.P.ninputs))
    zorder = [i for a in atoms for i in zpos[a.name]] + list(range(s.nz, s.P.noutputs))
    M = _sub(s.P, zorder, worder)
    widths = [len(wpos[a.name]) if a.kind == "real" else None for a in atoms]
    if reduce:
        M, widths = _reduce(M, atoms, [len(wpos[a.name]) for a in atoms], [len(zpos[a.name]) for a in atoms])
    # a parameter that the reduction shows does not enter the system (0 * k, say) is dropped
    kept = [k for k, a in enumerate(atoms) if a.kind != "real" or widths[k] > 0]
    blk = [[-widths[k], 0] if atoms[k].kind == "real" else list(atoms[k].shape) for k in kept]
    return M, np.array(blk, dtype=int).reshape(-1, 2), [atoms[k] for k in kept]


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
    NoUncertaintyError
        When the system has no uncertainty channels (an empty ``blk``).
    ValueError
        When an uncertain system is given together with a ``blk`` that differs from its own.
    """
    if not isinstance(M, (UncertainSystem, UncertainTF)):
        if blk is not None and np.size(blk) == 0:
            raise NoUncertaintyError(f"{who}: blk is empty: the system has no loop through Delta")
        return M, blk
    P, b, _ = lftdata(M)
    if b.size == 0:
        raise NoUncertaintyError(f"{who}: the system has no loop through Delta (no uncertain element enters it), "
                                 f"so there is nothing to analyse; check its nominal stability instead")
    if blk is not None and not np.array_equal(np.asarray(blk), b):
        raise ValueError(f"{who}: the uncertain system has the structure {b.tolist()}; do not pass another blk")
    # stability is the loop seen by Delta (w -> z); the certain channels take no part in it
    nw, nz = dims(parse_blk(b))
    return _sub(P, range(nz), range(nw)), b
