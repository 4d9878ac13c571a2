"""Mixed-mu synthesis (D-G-K): the G-scaling algebra, the scaled plant, and a textbook
problem with a real parameter where D-G-K reaches robust performance and D-K does not."""
import numpy as np
import pytest

from dexlib.robust import blocks as bl
from dexlib.robust import dk, dksyn, freqresp, gscale, mussv
from dexlib.robust.certify import certified_upper
from dexlib.robust.examples import two_mass_spring
from dexlib.robust.hinf import hinfsyn
from dexlib.robust.lti import lft_lower
from dexlib.robust.mu import _Scaling, _upper_fast

MIXED = [[-1, 0], [2, 2]]      # the real stiffness, then the performance block


def test_b_over_a_is_minus_j_g():
    """a is all-pass and stable, b stable, and b / a = -j g~ on the axis (f = X - X~)."""
    p, r = np.array([0.3, 4.0]), np.array([0.8, -1.5])
    a, b = gscale.allpass_and_b(p, r)
    om = np.logspace(-3, 3, 41)
    fa, fb = freqresp(a, om)[:, 0, 0], freqresp(b, om)[:, 0, 0]
    assert np.abs(fa) == pytest.approx(np.ones_like(om), rel=1e-10)
    assert np.linalg.eigvals(a.A).real.max() < 0 and np.linalg.eigvals(b.A).real.max() < 0
    assert fb / fa == pytest.approx(-1j * gscale.g_values(om, p, r), rel=1e-8, abs=1e-12)


def test_level_scalings_are_young_form():
    """The D-G scalings found at a level beta satisfy Young's normalized test
    ||(N - j G~)(I + G~^2)^-1/2|| <= 1 exactly when their Popov-form bound is <= beta, and
    with a small penalty the bound is the scalar D-G upper bound of mixed mu (mussv, which
    also tries full scalings on the repeated real block, is never above it)."""
    rng = np.random.default_rng(3)
    blk = [[-2, 0], [1, 0], [2, 2]]
    blocks = bl.parse_blk(blk)
    M = rng.normal(size=(5, 5)) + 1j * rng.normal(size=(5, 5))
    mu_up = _upper_fast(M, _Scaling(blocks))[0]
    assert mussv(M, blk, lower=False, refine=False).peak_upper <= mu_up * (1 + 1e-9)
    unc = blocks[:-1]
    for f in (1.02, 0.98):
        beta = f * mu_up
        d, gt, bound = gscale.scalings_at_level(M[None], blocks, beta, rho=1e-6)
        gv = [np.array([gt[0, 0]]), np.zeros(1)]
        cm = [np.sqrt(1 + gv[0] ** 2), np.ones(1)]
        mags = dk._DGMagnitudes([np.sqrt(d[:, 0]), np.sqrt(d[:, 1])], gv, cm)
        S = dk._dg_fitted_bound(M[None], beta, mags, dk.Channels(unc, 2, 2, 0, 0))[0]
        assert bound[0] == pytest.approx(mu_up, rel=1e-3)
        assert (S <= 1.0) == (bound[0] <= beta)


@pytest.mark.slow
def test_mixed_upper_bound_never_above_the_complex_one():
    """The D-G bound includes G = 0, so for real blocks it can only be lower than the
    complex-mu bound; a warm start with a large G once left it 3% above at 17 rad/s."""
    P = two_mass_spring(0.4)
    r = dksyn(P, 1, 1, [[1, 0]], progress=False, verbose=False)
    CL = lft_lower(P, r.K, 1, 1)
    om = r.omega
    mixed = mussv(CL, MIXED, om, lower=False, refine=False)
    cplx = mussv(CL, [[1, 0], [2, 2]], om, lower=False, refine=False)
    assert np.all(mixed.upper <= cplx.upper * (1 + 1e-6))


def test_dg_scaled_plant_matches_the_fitted_bound():
    """The state-space scaled plant of the D-G step (all-pass a, b, c^-1, fitted D) closed
    with the current K has, at every grid frequency, the singular value that the fitted
    scalings give in the frequency domain: two independent computations of one quantity."""
    P = two_mass_spring()
    K = hinfsyn(P, 1, 1).K
    CL = lft_lower(P, K, 1, 1)
    unc = bl.parse_blk([[-1, 0]])
    omega = np.concatenate([[0.0], np.logspace(-2, 2, 60)])
    beta = mussv(CL, MIXED, omega, lower=False, refine=False).peak_upper
    Pk, orders, fitted = dk.dg_step(P, CL, omega, dk.Channels(unc, 2, 2, 1, 1), beta)
    assert orders[1] > 0                       # a G-scaling was fitted
    S = np.linalg.svd(freqresp(lft_lower(Pk, K, 1, 1), omega[1:]), compute_uv=False)[:, 0]
    assert S == pytest.approx(fitted, rel=1e-6)


@pytest.mark.slow
def test_dgk_reaches_robust_performance_where_dk_does_not():
    """Two masses, real uncertain stiffness (+-60%): D-G-K's controller is certified
    (whole frequency axis) to mixed-mu robust performance below 1; D-K's best controller has a
    real perturbation (a mu lower bound above 1) that breaks robust performance."""
    P = two_mass_spring()
    rk = dksyn(P, 1, 1, [[1, 0]], progress=False, verbose=False)
    rg = dksyn(P, 1, 1, [[-1, 0]], mixed=True, progress=False, verbose=False)
    om = np.union1d(rk.omega, rg.omega)
    lo_dk = mussv(lft_lower(P, rk.K, 1, 1), MIXED, om, refine=False).peak_lower
    assert lo_dk > 1.03
    cov = certified_upper(lft_lower(P, rg.K, 1, 1), MIXED, beta=0.95)
    assert cov.certified
    assert rg.mu_peak < 0.95
