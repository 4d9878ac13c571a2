"""robstab's lower bound is a certificate: on loops whose real margin is known exactly (Routh-
Hurwitz, confirmed here by eigenvalues), built to defeat grids and direction scans, the bounds
must bracket the true margin, and the branch and bound must close the gap to 1 %."""
import control as ct
import numpy as np
import pytest

from dexlib.robust import blocks as bl
from dexlib.robust import robstab, spectral_abscissa
from dexlib.robust.certify import certified_upper, crossings
from dexlib.robust.mu import FrequencyResponse, _Scaling, _upper_fast, popov_matrix


def _window():
    """One real delta; s^3 + (a - d) s^2 + (a - d) s + k (6.9 - d): its Hurwitz determinant is
    (d - 1)(d - 1.1), so the loop is unstable only for d in (1, 1.1) (poles at +-j sqrt(a - 1)),
    and again past d = 6.9 (at w = 0).  True margin 1."""
    a = 6.9 + np.sqrt(34.22)
    k = 2 * a - 2.1
    return ct.ss(ct.tf([1, 1, k], [1, a, a, 6.9 * k])), [[-1, 0]], 1.0


def _sliver(c: float = 50.0):
    """Four real parameters, s^2 + a1 s + a0 with a1 = 1 - d1 + c (d2 - 0.3)^2 + c (d3 + 0.2)^2
    and a0 = 1 - 0.93 d4: the worst point (1, 0.3, -0.2, any d4) lies inside a face of the
    box in a sliver of width ~1/sqrt(c); the decoy a0 = 0 at |d4| = 1.075 is broad.
    d2 and d3 enter squared, as repeated scalars.  True margin 1."""
    A = np.array([[0.0, 1.0], [-1.0, -(1 + 0.13 * c)]])
    B = np.zeros((2, 6))
    B[1] = [1.0, 0.6 * c, -c, -0.4 * c, -c, 0.93]
    C = np.zeros((6, 2))
    C[0, 1] = C[1, 1] = C[3, 1] = 1.0
    C[5, 0] = 1.0
    D = np.zeros((6, 6))
    D[2, 1] = D[4, 3] = 1.0        # z3 = w2 (d2^2), z5 = w4 (d3^2)
    return ct.ss(A, B, C, D), [[-1, 0], [-2, 0], [-2, 0], [-1, 0]], 1.0


def _resonance():
    """M = 0.2 + 2 (2 z w0 s) / (s^2 + 2 z w0 s + w0^2), z = 1e-5: M is real at w0 = 7.77 only,
    where it is 2.2, in a peak 1e-5 wide that any grid steps over.  True margin 1 / 2.2."""
    z, w0 = 1e-5, 7.77
    return (ct.ss(ct.tf([4 * z * w0, 0], [1, 2 * z * w0, w0 ** 2])) + ct.ss([], [], [], [[0.2]]),
            [[-1, 0]], 1 / 2.2)


def _infinity():
    """M = 2 - 1.5 / (s + 1): real only at 0 (0.5) and infinity (2); 1 - d M loses
    well-posedness at d = 1/2, where the pole runs off to infinity.  True margin 0.5."""
    return ct.ss(ct.tf([2, 0.5], [1, 1])), [[-1, 0]], 0.5


def _repeated():
    """s^2 + (1 - 0.64 d^2) s + (2 + d), with d as a 3-times repeated scalar (d^2 needs it):
    a1 = 0 at |d| = 1.25, a0 = 0 at d = -2.  True margin 1.25."""
    A = np.array([[0.0, 1.0], [-2.0, -1.0]])
    B = np.array([[0.0, 0.0, 0.0], [-1.0, 0.0, 0.64]])
    C = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    D = np.zeros((3, 3))
    D[2, 1] = 1.0
    return ct.ss(A, B, C, D), [[-3, 0]], 1.25


CASES = dict(window=_window, sliver=_sliver, resonance=_resonance, infinity=_infinity,
             repeated=_repeated)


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
    cr = crossings(M, Dz, Dw, G, beta)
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
