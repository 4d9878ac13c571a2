"""Reference motions of the object (Sec. VI-D)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Sec. VI-D: from (139 mm, 0 mm, 0 deg) to (150 mm, -10 mm, 5 deg) in the planar hand.
PLANAR_START = np.array([0.139, 0.0, 0.0])
PLANAR_GOAL = np.array([0.150, -0.010, np.deg2rad(5.0)])


def min_jerk(x0, x1, T: float, t):
    """Minimum-jerk motion from x0 to x1 in T seconds: position, velocity, acceleration at the
    times ``t`` (held at x1 after T).  Shapes (len(t), len(x0)).

    Parameters
    ----------
    x0, x1 : array_like
        Start and goal pose (m, rad).
    T : float
        Duration, s.
    t : numpy.ndarray
        Times, s, 1-D.

    Returns
    -------
    pos, vel, acc : numpy.ndarray
        Position, velocity and acceleration, each (len(t), len(x0)); the velocity and
        acceleration are zero outside [0, T].

    Raises
    ------
    ValueError
        When T is not positive.
    """
    x0, x1 = np.asarray(x0, float), np.asarray(x1, float)
    if not T > 0:
        raise ValueError(f"duration T must be positive, got {T}")
    s = np.clip(np.asarray(t, float) / T, 0.0, 1.0)[:, None]
    inside = ((np.asarray(t) >= 0) & (np.asarray(t) <= T))[:, None]
    dx = x1 - x0
    pos = x0 + dx * (10 * s**3 - 15 * s**4 + 6 * s**5)
    vel = dx * (30 * s**2 - 60 * s**3 + 30 * s**4) / T * inside
    acc = dx * (60 * s - 180 * s**2 + 120 * s**3) / T**2 * inside
    return pos, vel, acc


@dataclass(frozen=True, eq=False)       # no ==: the fields are arrays
class Motion:
    """A reference motion of the object sampled at the times ``t``: pose, rate and acceleration
    (``Motion(t, *min_jerk(x0, x1, T, t))``).

    Attributes
    ----------
    t : numpy.ndarray
        The times, s, 1-D.
    x, xd, xdd : numpy.ndarray
        The pose, rate and acceleration at ``t``, each (len(t), n_x) (m, rad).
    """

    t: np.ndarray
    x: np.ndarray
    xd: np.ndarray
    xdd: np.ndarray

#: Sec. VI-D, Fig. 12: the 3D hand displaces the object by 4 mm in X, 10 mm in Z and 0.5 rad
#: about Z from the grasp (object centre 100 mm above the hand's base, E = 0).
HAND3D_START = np.array([0.0, 0.0, 0.1, 0.0, 0.0, 0.0])
HAND3D_GOAL = HAND3D_START + np.array([0.004, 0.0, 0.010, 0.0, 0.0, 0.5])
