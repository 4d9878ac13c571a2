"""hinfsyn's gamma is its own closed loop's H-infinity norm (never below it, to rounding) and
sits within gtol of the optimum: Skogestad & Postlethwaite's D-scaled distillation column,
Eq. (8.144).

Its closed loop keeps W_p's pole at -1e-6 rad/s, nearly cancelled by the controller, and there
AB13DD (and so ``control``'s ``norm(sys, 'inf')``) answers up to 0.1% high, differently for each
realization of the same system and each BLAS thread count.  The closed loop's norm is measured
here independently of both: its DC gain in exact rational arithmetic, and a sweep of the
frequency response solved directly in the state coordinates given."""
from fractions import Fraction

import control as ct
import numpy as np
import pytest

from dexlib.robust import hinfsyn
from dexlib.robust.examples import distillation_column
from dexlib.robust.hinf import hinfnorm
from dexlib.robust.lti import lft_lower

GTOL = 1e-3


def _dpd() -> ct.StateSpace:
    """D P D^-1 with S&P's scalar d(s) of Eq. (8.144) on both input-uncertainty channels, 1 on
    the performance channels, identity on y and u."""
    P = distillation_column()
    s = ct.tf("s")
    d = 2e-3 * (s + 1000) * (s + 0.25) * (s + 0.054) / ((s + 0.013) * (s ** 2 + 1.34 * s + 0.7625))
    one = ct.ss([], [], [], [[1.0]])
    L = ct.append(ct.ss(d), ct.ss(d), one, one, one, one)
    R = ct.append(ct.ss(1 / d), ct.ss(1 / d), one, one, one, one)
    return ct.ss(L * P * R)


def _dc_gain_exact(sys: ct.StateSpace) -> float:
    """sigma_max(D - C A^-1 B) with A^-1 B by Gauss-Jordan elimination in exact rationals."""
    A, B, C, D = (np.asarray(M, float) for M in (sys.A, sys.B, sys.C, sys.D))
    n, m = B.shape
    M = [[Fraction(x) for x in np.concatenate([A[i], B[i]])] for i in range(n)]
    for c in range(n):
        piv = max(range(c, n), key=lambda r: abs(M[r][c]))
        M[c], M[piv] = M[piv], M[c]
        row = [x / M[c][c] for x in M[c]]
        M[c] = row
        for r in range(n):
            if r != c and M[r][c] != 0:
                f = M[r][c]
                M[r] = [a - f * b for a, b in zip(M[r], row)]
    H = [[float(Fraction(D[i, j]) - sum(Fraction(C[i, k]) * M[k][n + j] for k in range(n)))
          for j in range(m)] for i in range(C.shape[0])]
    return float(np.linalg.svd(np.array(H), compute_uv=False)[0])


def _sweep_max(sys: ct.StateSpace, w: np.ndarray) -> float:
    A, B, C, D = (np.asarray(M, float) for M in (sys.A, sys.B, sys.C, sys.D))
    n = A.shape[0]
    return max(np.linalg.svd(C @ np.linalg.solve(1j * x * np.eye(n) - A, B) + D, compute_uv=False)[0]
               for x in w)


@pytest.fixture(scope="module")
def dpd():
    P = _dpd()
    gam_ct = ct.hinfsyn(P, 2, 2)[2]    # SLICOT's bisection to sqrt(eps): a level at or below the optimum
    return P, gam_ct


@pytest.mark.parametrize("gamma0", [None, 1.1])
def test_gamma_bounds_the_closed_loop_and_is_near_optimal(dpd, gamma0):
    """From both starts: gamma >= the closed loop F_l(DPD, K)'s exact DC gain and its swept
    peak (rounding allowed: the sweep's, ~3e-8 below 1e-3 rad/s), and gamma <= the level
    python-control's hinfsyn reaches (0.97344; its own closed loop is not stable there, so the
    optimum is above it) + gtol.  AB13DD on this other realization now agrees with gamma."""
    P, gam_ct = dpd
    r = hinfsyn(P, 2, 2, gamma0=gamma0, gtol=GTOL)
    CL = lft_lower(P, r.K, 2, 2)
    assert np.linalg.eigvals(CL.A).real.max() < 0
    dc = _dc_gain_exact(CL)
    swept = _sweep_max(CL, np.logspace(-7, 4, 1500))
    assert r.gamma >= dc * (1 - 1e-12)
    assert r.gamma >= swept * (1 - 1e-7)
    assert r.gamma <= gam_ct + GTOL
    assert 0.9734 < r.gamma < 0.9745                       # S&P's bisection at tolerance 1e-3: 0.9737
    assert hinfnorm(CL)[0] == pytest.approx(r.gamma, rel=1e-6)


def test_hinfnorm_is_the_same_on_every_realization(dpd):
    """The closed loop as SB10AD returns it, as F_l(DPD, K) and balanced: one norm, the exact
    DC gain (where this loop peaks) to 1e-8, where AB13DD alone answered 0.97373, 0.97382 and
    0.97485."""
    from dexlib.robust.hinf import balance
    P, _ = dpd
    r = hinfsyn(P, 2, 2, gtol=GTOL)
    CL = lft_lower(P, r.K, 2, 2)
    dc = _dc_gain_exact(CL)
    for sys in (r.CL, CL, balance(CL)):
        assert hinfnorm(sys)[0] == pytest.approx(dc, rel=1e-8)
