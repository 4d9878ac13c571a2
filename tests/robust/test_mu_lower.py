"""mussv's lower bound for complex structures (the power iteration, polished where it stops
short): every bound is an actual Delta, and where mu is known it is found.

Known answers, independent of the code under test:
- with at most three complex full blocks, mu equals its D-scaling upper bound (Doyle 1982),
  so the lower bound must meet the upper bound;
- a rank-one M = u v^H has mu = sum_i ||u_i|| ||v_i|| over the blocks (Packard & Doyle
  1993, Sec. 9.2), for complex scalar and full blocks alike."""
import numpy as np
import pytest

from dexlib.robust import blocks as bl
from dexlib.robust import mussv


def _random(rng, n):
    return rng.normal(size=(n, n)) + 1j * rng.normal(size=(n, n))


def _check_delta(M, r):
    """The lower bound's Delta is in the structure's ball of radius 1 / lower and makes
    I - M Delta singular."""
    D = r.delta
    assert D is not None
    smin = np.linalg.svd(np.eye(M.shape[0]) - M @ D, compute_uv=False)[-1]
    assert smin < 1e-7 * max(1.0, np.linalg.norm(M, 2))
    assert np.linalg.norm(D, 2) <= (1 + 1e-9) / r.peak_lower


@pytest.mark.parametrize("blk", [[[2, 2], [1, 1], [2, 2]], [[1, 0], [2, 2], [2, 0]], [[3, 3], [2, 2]]])
def test_lower_meets_upper_where_mu_is_the_d_bound(blk):
    rng = np.random.default_rng(11)
    n = bl.dims(bl.parse_blk(blk))[0]
    full = all(b[1] > 0 for b in blk)
    for _ in range(10):
        M = _random(rng, n)
        r = mussv(M, blk)
        _check_delta(M, r)
        assert r.peak_lower <= r.peak_upper * (1 + 1e-9)
        if full:   # three full blocks or fewer: mu is the D bound
            assert r.peak_lower >= r.peak_upper * (1 - 1e-6), (r.peak_lower, r.peak_upper)


def test_rank_one_matrices_reach_the_closed_form():
    rng = np.random.default_rng(5)
    blk = [[1, 1], [2, 2], [2, 2], [1, 1], [1, 1]]
    ranges = bl.ranges(bl.parse_blk(blk))
    for _ in range(10):
        u, v = rng.normal(size=(2, 7)) + 1j * rng.normal(size=(2, 7))
        M = np.outer(u, v.conj())
        exact = sum(np.linalg.norm(u[c]) * np.linalg.norm(v[r]) for r, c in ranges)
        res = mussv(M, blk)
        np.testing.assert_allclose([res.peak_lower, res.peak_upper], [exact, exact], rtol=1e-6)
        _check_delta(M, res)


def test_five_block_random_matrices_bracket_within_one_percent():
    """The issue's structure: 60 random 7x7 matrices, seed 7; every Delta is checked and the
    bracket is at most 1% wide (the searches' stopping rule, POWER_GAP)."""
    rng = np.random.default_rng(7)
    blk = [[1, 1], [2, 2], [2, 2], [1, 1], [1, 1]]
    for _ in range(60):
        M = _random(rng, 7)
        r = mussv(M, blk)
        _check_delta(M, r)
        assert r.peak_lower >= 0.99 * r.peak_upper, (r.peak_lower, r.peak_upper)


def test_constant_upper_bound_is_the_lmi_optimum_to_its_stated_tolerance():
    """Where the bracket stays open, the constant-matrix upper bound is the D-G LMI's optimum
    to 1e-4 relative (dkpy's default bisection tolerance): the same LMI bisected 100x more
    finely is no more than that below it.  Matrix 8 of the bench's draw is the one whose
    bracket stays widest (0.64%); at a tolerance of 1e-3 this fails."""
    from dexlib.robust.mu import CONSTANT_RTOL, upper_lmi
    from dexlib.tools.dkpy_peer import RANDOM_BLK, random_matrices
    M = random_matrices(7, 9)[8]
    r = mussv(M, RANDOM_BLK)
    assert r.peak_upper - r.peak_lower > 1e-3 * r.peak_upper     # the LMI ran
    fine = upper_lmi(M, bl.parse_blk(RANDOM_BLK), rtol=CONSTANT_RTOL / 100)
    assert fine <= r.peak_upper * (1 + 1e-9)
    assert r.peak_upper <= fine * (1 + 1e-4)
