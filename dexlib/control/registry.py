"""The one list of controllers: name -> how to build it for a run.

A controller is anything with the :class:`Controller` protocol.  Each controller module
registers its variants here (``register``) when :mod:`dexlib.control` is imported; the
simulation, the comparison, the atlas and the report ask this registry, so a new controller is
one new file that calls :func:`register` (and an import line in ``dexlib/control/__init__``).

>>> from dexlib.control import registry
>>> registry.get("dual_stage").family
'dual_stage'
"""
from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass, replace
from dataclasses import fields as dataclass_fields
from pathlib import Path
from typing import Callable, Protocol

import numpy as np

from dexlib.io.artifacts import retuned_gains
from dexlib.paths import CONTROLLERS

from .base import Measurement, Reference


class Controller(Protocol):
    """What the simulation calls every control step."""

    #: whether the simulation hands it the object velocity (``Measurement.xd_o``)
    needs_velocity: bool
    reference: Reference

    def reset(self, x_o0) -> None:
        """Clear the controller's state before a run starting at pose ``x_o0``."""

    def step(self, t: float, meas: Measurement, terms) -> np.ndarray:
        """The desired object wrench F from a measurement and the nominal grasp terms."""


@dataclass(frozen=True)
class Build:
    """What a factory gets: the run's reference and control period, the hand's suffix for
    design files ("2d" / "3d"), the nominal grasp terms at the start, and the scenario's
    ``gains`` split per pose coordinate (rows of ``n_x`` values; empty when there are none)."""

    reference: Reference
    dt: float
    suffix: str
    terms0: object
    gains: np.ndarray

    def design(self, variant: str = "") -> Path:
        """The design file ``models/controllers/K_<suffix>[_<variant>].npz``: ``design()`` is
        K_2d.npz on the planar hand, ``design("nofl")`` K_2d_nofl.npz."""
        return CONTROLLERS / f"K_{self.suffix}{'_' + variant if variant else ''}.npz"


@dataclass(frozen=True)
class Spec:
    """One registered controller; :func:`register` takes its fields as keywords.

    Attributes
    ----------
    name : str
        The key in ``Scenario.controller`` and in every data file (a plain identifier: it
        becomes part of file names and row keys).
    factory : callable
        ``factory(build)`` -> the controller, from a :class:`Build` (the reference, the control
        period, the hand's suffix, the nominal terms at the start, the gains).
    family : str
        The controller it is a variant of ("dual_stage", "dob", ...; the comparison compares
        families).
    label : str
        The name tables and figures show.
    change : str
        What it changes from the paper's configuration as printed ("" for the paper's own).
    gain_groups : int
        How many gains per pose coordinate ``Scenario.gains`` must hold (0: none; the retuned
        baselines take theirs from the search of :mod:`dexlib.experiments.baselines`).
    paper : bool
        Whether the row belongs to the comparison of Sec. VI (False: beyond the paper).
    default_gains : callable, optional
        For a controller with gains, ``default_gains() -> tuple``: the gains a scenario gets
        when it names none (the retuned baselines: the stated search's choice).
    """

    name: str
    factory: Callable[[Build], Controller]
    family: str
    label: str
    change: str = ""
    gain_groups: int = 0
    paper: bool = True
    default_gains: Callable[[], tuple] | None = None


_REGISTRY: dict[str, Spec] = {}


def register(name: str, factory, **fields) -> Spec:
    """Add a controller (or replace the one of that name); returns its :class:`Spec`.

    Parameters
    ----------
    name : str
        The controller's name (Scenario.controller).
    factory : callable
        ``factory(build)`` -> the controller, from a :class:`Build`.
    **fields
        The other fields of :class:`Spec`, by keyword: ``family`` and ``label`` (required),
        ``change``, ``gain_groups``, ``paper``, ``default_gains``.

    Returns
    -------
    Spec
        The registered entry.

    Raises
    ------
    ValueError
        When the name is not a plain identifier (it becomes part of file names and row keys) or
        the factory is not callable.
    TypeError
        When ``family`` or ``label`` is missing, or a keyword is not a field of :class:`Spec`.
    """
    if not (isinstance(name, str) and name.isidentifier()):
        raise ValueError(f"a controller name must be a plain identifier, got {name!r}")
    if not callable(factory):
        raise ValueError(f"the factory of {name!r} must be callable, got {factory!r}")
    known = [f.name for f in dataclass_fields(Spec)][2:]
    problems = [f"unexpected keyword argument {k!r}" for k in fields if k not in known]
    problems += [f"missing {k}" for k in ("family", "label") if k not in fields]
    if problems:
        raise TypeError(f"register({name!r}): {'; '.join(problems)} (the fields of Spec are: {', '.join(known)})")
    spec = Spec(name, factory, **fields)
    spec = replace(spec, gain_groups=int(spec.gain_groups), paper=bool(spec.paper))
    _REGISTRY[name] = spec
    return spec


def unregister(name: str) -> None:
    """Remove a controller (tests register and remove their own)."""
    _REGISTRY.pop(name, None)


@contextmanager
def temporary(name: str, factory, **spec):
    """A controller registered only inside a ``with`` block (an experiment's own design that is
    not saved to a file); ``spec`` as :func:`register`'s keywords.

    Raises
    ------
    ValueError
        When ``name`` is already registered (it would be replaced, then removed).
    """
    if name in _REGISTRY:
        raise ValueError(f"a controller named {name!r} is already registered")
    register(name, factory, **spec)
    try:
        yield _REGISTRY[name]
    finally:
        unregister(name)


def names(paper_only: bool = False) -> tuple:
    """Every registered controller, in registration order (``paper_only``: those of Sec. VI)."""
    return tuple(k for k, s in _REGISTRY.items() if s.paper or not paper_only)


def get(name: str) -> Spec:
    """The :class:`Spec` of a controller.

    Raises
    ------
    ValueError
        When no controller of that name is registered (the message lists those that are).
    """
    try:
        return _REGISTRY[name]
    except KeyError:
        raise ValueError(f"unknown controller {name!r}; the registered ones are {names()}") from None


def searched_gains(name: str):
    """``default_gains`` of a retuned baseline: the gains the stated search chose
    (:func:`dexlib.io.artifacts.retuned_gains`, read when first asked)."""
    def gains():
        return retuned_gains(name)
    return gains


def gains_for(name: str) -> tuple:
    """The gains a scenario of controller ``name`` gets when it names none: the searched ones
    of a controller that takes gains (``Spec.default_gains``), else none."""
    spec = get(name)
    return spec.default_gains() if spec.gain_groups and spec.default_gains else ()


def build(name: str, b: Build) -> Controller:
    """The controller ``name`` for one run."""
    return get(name).factory(b)
