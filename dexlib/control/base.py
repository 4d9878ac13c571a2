"""What every controller sees: the measurement and the reference."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dexlib.model.reference import min_jerk


@dataclass
class Measurement:
    """One sample of the sensors, at time ``t`` (s).

    ``x_o``: object pose from the vision system (noise added by the simulation when asked);
    ``q``: joint encoders; ``contacts``: fingertip contact points and frames (the tactile
    sensors); ``xd_o``: object velocity, which only the full-state baselines (DOB, MIC) read,
    taken from the simulator (the paper's hands measure no velocity).

    Attributes
    ----------
    t : float
        Time, s.
    x_o : numpy.ndarray
        The object pose from the vision system (m, rad).
    q : numpy.ndarray
        The joint angles, rad.
    contacts : list
        The fingertip contacts (points and frames).
    xd_o : numpy.ndarray or None
        The object velocity, for the full-state baselines only.
    """

    t: float
    x_o: np.ndarray
    q: np.ndarray
    contacts: list
    xd_o: np.ndarray | None = None


class Reference:
    """Desired object pose r(t), with its first two derivatives."""

    def __call__(self, t: float):
        """(r, r_dot, r_ddot) at time t."""
        raise NotImplementedError


@dataclass
class StepReference(Reference):
    """A step from ``start`` to ``goal`` at t = 0 (Sec. VI-D), or, with ``T`` > 0, a
    minimum-jerk move over T seconds (the smoothed step).

    Attributes
    ----------
    start, goal : numpy.ndarray
        The object poses (m, rad).
    T : float
        0 for the step; the duration of the minimum-jerk move otherwise, s.
    """

    start: np.ndarray
    goal: np.ndarray
    T: float = 0.0

    def __post_init__(self):
        self._goal = np.asarray(self.goal, float)
        self._zero = np.zeros_like(self._goal)

    def __call__(self, t: float):
        if self.T <= 0 or t >= self.T:
            return self._goal, self._zero, self._zero
        p, v, a = min_jerk(self.start, self._goal, self.T, np.array([t]))
        return p[0], v[0], a[0]


def state_errors(meas: Measurement, reference: Reference, t: float, who: str):
    """(e, e_dot, r_ddot) with e = x - r, for the full-state baselines (DOB, MIC), which read
    the object velocity that the paper's hands do not measure (taken from the simulator).

    Raises
    ------
    ValueError
        When the measurement carries no velocity.
    """
    if meas.xd_o is None:
        raise ValueError(f"{who} needs the object velocity (Measurement.xd_o)")
    r, rd, rdd = reference(t)
    return meas.x_o - r, meas.xd_o - rd, rdd
