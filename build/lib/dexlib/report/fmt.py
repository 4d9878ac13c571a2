"""Printing numbers for notebooks: stable under nbval's output check.

Entries below ``zero`` (relative to the largest) print as 0, so that round-off that differs
between BLAS builds (1e-12 here, -3e-13 there) cannot change a checked output.
"""
from __future__ import annotations

import numpy as np


def fmt(a, digits: int = 4, zero: float = 1e-7) -> str:
    """Format a scalar or array with ``digits`` significant digits and tiny entries zeroed."""
    a = np.asarray(a, float)
    scale = np.abs(a).max() if a.size else 0.0
    a = np.where(np.abs(a) <= zero * max(scale, 1e-300), 0.0, a) + 0.0
    return np.array2string(a, formatter={"float_kind": lambda v: f"{v:.{digits}g}"},
                           max_line_width=110)
