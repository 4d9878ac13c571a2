"""robstab's lower bound is a certificate: on loops whose real margin is known exactly (Routh-
Hurwitz, confirmed here by eigenvalues), built to defeat grids and direction scans, the bounds
must bracket the true margin, and the branch and bound must close the gap to 1 %."""
import control as ct
import numpy as np
import pytest
from known_margins import CASES, _resonance, _sliver

from dexlib.robust import blocks as bl
from dexlib.robust import robstab, spectral_abscissa
from dexlib.robust.certify import DGScaling, certified_upper, crossings
from dexlib.robust.mu import FrequencyResponse, _Scaling, _upper_fast, popov_matrix


def _stable(M, blk, p):
    Delta = np.diag(np.concatenate([np.full(b.rows, v) for b, v in zip(bl.parse_blk(blk), p)]))
    return spectral_abscissa(M, Delta) < 0


@pytest.mark.parametrize("name", list(CASES))
def test_true_margin_is_what_the_construction_says(name):
    """Independent of robstab: stable on a fine sample of 0.999 x the box, unstable just
    beyond the true margin at the known worst point."""
    M, blk, k = CASES[name]()
    n = len(bl.parse_blk(blk))
    rng = np.random.default_rng(0)
    if n == 1:
        pts = np.linspace(-0.999, 0.999, 4001)[:, None]
    else:
        pts = rng.uniform(-0.999, 0.999, size=(4000, n))
        pts[:, 0] = 0.999   # on the face that holds the sliver
    assert all(_stable(M, blk, k * p) for p in pts)
    worst = dict(window=[1.01], sliver=[1.001, 0.3, -0.2, 0.0], resonance=[1.0001 / 2.2],
                 infinity=[0.5001], repeated=[1.2501])[name]
    assert not _stable(M, blk, worst)


@pytest.mark.parametrize("name", list(CASES))
def test_robstab_brackets_the_true_margin(name):
    """The bracket holds in every case.  The gap closes to 1 % within the box budget in all
    but the sliver, where the D-G bound of the squared parameters stays loose and the branch
    and bound runs out of boxes (50 here, to keep the test short); there the gap is reported
    as it is (not 1)."""
    M, blk, k = CASES[name]()
    r = robstab(M, blk, max_boxes=50 if name == "sliver" else 200)
    assert r.certified
    assert r.lower <= k <= r.upper * (1 + 1e-6), str(r)
    if name != "sliver":
        assert r.gap <= 1.01 + 1e-9, str(r)
    # the perturbation behind the upper bound really puts a pole on the axis or beyond
    assert spectral_abscissa(M, 1.001 * r.delta.real) >= 0


def test_crossings_are_where_phi_turns_singular():
    """The Hamiltonian's imaginary eigenvalues are the sign changes of lambda_max(Phi(w))
    on a dense grid, for an arbitrary fixed scaling."""
    M, blk, _ = _sliver()
    sc = _Scaling(bl.parse_blk(blk))
    fr = FrequencyResponse(M)
    b, x = _upper_fast(fr(1.0), sc)
    Dz, Dw, G = sc.matrices(x)
    beta = 1.3 * b
    ws = np.linspace(0, 5, 20001)
    import scipy.linalg as sla
    lam = np.array([sla.eigh(popov_matrix(fr(w), Dz, Dw, G, beta), Dw, eigvals_only=True)[-1] for w in ws])
    changes = ws[np.nonzero(np.diff(np.sign(lam)))[0]]
    cr = crossings(M, DGScaling(Dz, Dw, G), beta)
    cr = cr[(cr >= 0) & (cr <= 5)]
    assert changes.size > 0
    for w in changes:   # every sign change has a crossing next to it
        assert np.min(np.abs(cr - w)) < 1e-3


def test_a_level_below_the_peak_is_refused():
    """Asked to prove a level below the true real-mu peak, the cover must fail, whatever the
    grid; the resonance's peak 2.2 sits between any two grid points."""
    M, blk, k = _resonance()
    assert not certified_upper(M, blk, beta=0.98 / k).certified
    assert certified_upper(M, blk, beta=1.05 / k).certified


def test_complex_block_margin_is_one_over_hinf_norm():
    """A full complex block: mu = sigma_max, so the margin is 1 / ||M||_inf exactly (a
    textbook answer); the certificate may not claim more."""
    from dexlib.robust import hinfnorm
    M = ct.ss(ct.tf([1.0], [1, 0.02, 4.0])) * 3.0
    r = robstab(M, [[1, 1]])
    true = 1.0 / hinfnorm(M)[0]
    assert r.certified and r.lower <= true <= r.upper * (1 + 1e-6)
    assert r.lower >= true / 1.02
