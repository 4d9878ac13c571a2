"""Performance metrics used across the paper's figures (one home each)."""
from __future__ import annotations

import numpy as np

#: Footnote 1 of the paper: "5% threshold is used for all settling time calculations".
SETTLING_THRESHOLD = 0.05


def settling_time(t, y, y_final=None, y_start=None, threshold: float = SETTLING_THRESHOLD) -> float:
    """Time after which |y - y_final| stays within ``threshold`` of the step size.

    Parameters
    ----------
    t : array (N,)
    y : array (N,) or (N, k)
        Response(s); with k columns the largest settling time of all channels is returned
        ("the maximum settling time of all channels", Sec. VI-D).
    y_final, y_start : optional
        Final and initial values (default: the last and first samples).

    Returns
    -------
    float
        Settling time in the units of ``t`` (``t[0]`` if always settled, ``inf`` if the
        response never settles within the record).
    """
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    if y.ndim == 2:
        yf = y[-1] if y_final is None else np.broadcast_to(y_final, y.shape[1])
        ys = y[0] if y_start is None else np.broadcast_to(y_start, y.shape[1])
        return max(settling_time(t, y[:, i], yf[i], ys[i], threshold) for i in range(y.shape[1]))
    yf = y[-1] if y_final is None else float(y_final)
    ys = y[0] if y_start is None else float(y_start)
    band = threshold * abs(yf - ys)
    if band == 0:
        return float(t[0])
    outside = np.nonzero(np.abs(y - yf) > band)[0]
    if outside.size == 0:
        return float(t[0])
    k = outside[-1]
    return float(t[k + 1]) if k + 1 < len(t) else np.inf
