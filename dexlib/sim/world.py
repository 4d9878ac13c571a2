"""The simulated truth: the object's mass and inertia, friction and contact softness, changed in
the MuJoCo model (never in the controller, which keeps the nominal object)."""
from __future__ import annotations

import mujoco

from dexlib.model import hand as hand_mod


def set_true_object(h: hand_mod.Hand, mass_scale: float, moi_scale: float) -> None:
    """Change the object's mass and inertia in the MuJoCo model (the simulated truth).

    Parameters
    ----------
    h : dexlib.model.hand.Hand
        Edited in place.
    mass_scale, moi_scale : float
        The true mass and moments of inertia as multiples of the model's.

    Raises
    ------
    ValueError
        For a scale that is not positive.
    """
    if not (mass_scale > 0 and moi_scale > 0):
        raise ValueError(f"mass and MoI scales must be positive, got {mass_scale}, {moi_scale}")
    scale_true_mass(h, mass_scale)
    scale_true_inertia(h, moi_scale)


def scale_true_mass(h: hand_mod.Hand, scale: float) -> None:
    """The object's true mass times ``scale`` (and MuJoCo's derived constants with it)."""
    h.model.body_mass[h.object_body] *= scale
    mujoco.mj_setConst(h.model, h.data)


def scale_true_inertia(h: hand_mod.Hand, scale: float) -> None:
    """The object's true moments of inertia times ``scale`` (and MuJoCo's derived constants)."""
    h.model.body_inertia[h.object_body] *= scale
    mujoco.mj_setConst(h.model, h.data)


def set_true_friction(h: hand_mod.Hand, mu: float) -> None:
    """Set the friction coefficient of every contact pair with the object (the simulated truth;
    the force optimizer keeps its design value).

    Parameters
    ----------
    h : dexlib.model.hand.Hand
        Edited in place.
    mu : float
        The friction coefficient (both tangential directions).

    Raises
    ------
    ValueError
        For a coefficient that is not positive.
    """
    if not mu > 0:
        raise ValueError(f"friction coefficient must be positive, got {mu}")
    for i in _object_pairs(h):
        h.model.pair_friction[i, :2] = mu


def _object_pairs(h: hand_mod.Hand) -> list:
    """The contact pairs (indices into MuJoCo's ``pair_*``) with the object on one side."""
    m, (obj, _) = h.model, h.geom_lookup()
    return [i for i in range(m.npair) if m.pair_geom1[i] in obj or m.pair_geom2[i] in obj]


def set_contact_softness(h: hand_mod.Hand, impratio: float = 0.0, timeconst: float = 0.0) -> None:
    """The true world's soft contacts: MuJoCo's ``impratio`` and the time constant of ``solref``
    of every contact pair with the object (0 keeps the model's value).

    Parameters
    ----------
    h : dexlib.model.hand.Hand
        Edited in place.
    impratio : float
        MuJoCo's ``impratio`` (0: the model's).
    timeconst : float
        The ``solref`` time constant, s (0: the model's).

    Raises
    ------
    ValueError
        For a time constant below two time steps (MuJoCo would silently raise it to that).
    """
    check_timeconst(h, timeconst)
    if impratio:
        set_true_impratio(h, impratio)
    if timeconst:
        set_contact_timeconst(h, timeconst)


def check_timeconst(h: hand_mod.Hand, timeconst: float) -> None:
    """Refuse a contact time constant that MuJoCo would silently raise to two time steps."""
    m = h.model
    if timeconst and timeconst < 2 * m.opt.timestep:
        raise ValueError(f"contact time constant {timeconst:g} s is below two time steps ({2 * m.opt.timestep:g} s), "
                         f"where MuJoCo clamps it")


def set_true_impratio(h: hand_mod.Hand, impratio: float) -> None:
    """MuJoCo's ``impratio`` of the true world."""
    h.model.opt.impratio = impratio


def set_contact_timeconst(h: hand_mod.Hand, timeconst: float) -> None:
    """The time constant of ``solref`` of every contact pair with the object."""
    check_timeconst(h, timeconst)
    for i in _object_pairs(h):
        h.model.pair_solref[i, 0] = timeconst
