"""Hang guards.

A computation whose answer depends on how far it got (a certificate's frequency cover, a
branch and bound, a search) is bounded by counts -- intervals, boxes, iterations -- so that a
busy machine gives the same answer later, never a weaker one.  Seconds only guard against a
hang: when a :class:`Deadline` runs out it raises :class:`ComputationTimeout`, it never
returns what it has so far.
"""
from __future__ import annotations

import time

import numpy as np


class ComputationTimeout(TimeoutError):
    """A hang guard ran out: the computation was stopped, not given a weaker answer."""


def clock() -> float:
    """The one clock every hang guard reads (tests replace it to fake a slow machine)."""
    return time.perf_counter()


class Deadline:
    """A wall-clock hang guard for one call.

    Parameters
    ----------
    seconds : float or None
        Seconds from now; None (or inf) never runs out.
    what : str
        The computation, named in the error.

    Examples
    --------
    >>> g = Deadline(None, "a cover")
    >>> g.check()          # never raises
    >>> g.left() == float("inf")
    True
    """

    def __init__(self, seconds: float | None, what: str):
        if seconds is not None and not (seconds > 0):
            raise ValueError(f"timeout must be a positive number of seconds or None, got {seconds!r}")
        self.seconds = float("inf") if seconds is None else float(seconds)
        self.what = what
        self.t_end = clock() + self.seconds

    def left(self) -> float:
        """Seconds left (inf without a limit)."""
        return self.t_end - clock() if self.seconds != float("inf") else float("inf")

    def check(self) -> None:
        """Raise :class:`ComputationTimeout` once the time is up.

        Raises
        ------
        ComputationTimeout
            Naming the computation and the limit.
        """
        if self.seconds != float("inf") and clock() > self.t_end:
            raise ComputationTimeout(
                f"{self.what} did not finish within its {self.seconds:g} s hang guard; its result "
                f"is bounded by counts, so a larger timeout gives the same answer later")


def as_deadline(guard: Deadline | float | None, what: str) -> Deadline:
    """A :class:`Deadline` from seconds, None, or an existing guard (shared by nested calls)."""
    return guard if isinstance(guard, Deadline) else Deadline(guard, what)


def require_count(who: str, name: str, value, minimum: int = 0) -> int:
    """``value`` as an int if it is an integer count >= ``minimum`` (a budget, an order, a
    number of channels).

    Raises
    ------
    ValueError
        Naming the function, the argument and the allowed values.

    Examples
    --------
    >>> require_count("dksyn", "max_iter", 3)
    3
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{who}: {name} must be an integer >= {minimum}, got {value!r}")
    return int(value)
