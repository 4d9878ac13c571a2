"""A certificate must never claim stability where there is none: the rank-one companion-form
sliver of ``robstab_sliver_decoy.npz`` (tests/data, the exact system given from outside) and
the family around it (:func:`dexlib.robust.examples.companion_sliver`).

Each real parameter enters the last row of a companion form once (rank one, affine, four
non-repeated scalars); the parabola of instability comes from the Hurwitz determinant.  The
frequency cover once proved mu < 1 / 1.0647 on the shared case: at w = 10.662 a D-G scaling
with D_2 = 1.4e-12 and G_2 = 7.5 made the Popov Hamiltonian's norm 6e17, its crossings near
10.68 rad/s were lost in rounding, and the interval [10.662, inf) was accepted although Phi
turns positive at 10.679 rad/s, where a Delta of norm 1.01 destabilizes."""
from pathlib import Path

import control as ct
import numpy as np
import pytest

from dexlib.robust import robstab, spectral_abscissa
from dexlib.robust.certify import DGScaling, certified_upper, crossings
from dexlib.robust.examples import companion_sliver
from dexlib.robust.mu import FrequencyResponse, popov_matrix, scaled_lmax

CASE = Path(__file__).parent.parent / "data" / "robstab_sliver_decoy.npz"
N_MEMBERS = 200


@pytest.fixture(scope="module")
def case():
    f = np.load(CASE)
    return ct.ss(f["A"], f["B"], f["C"], f["D"]), f["blk"], f["witness_delta"]


def test_the_family_generator_rebuilds_the_shared_case(case):
    M, blk, witness = case
    M2, blk2, k, w2 = companion_sliver()
    for X, Y in ((M.A, M2.A), (M.B, M2.B), (M.C, M2.C), (M.D, M2.D)):
        np.testing.assert_allclose(np.asarray(X), np.asarray(Y), rtol=1e-12, atol=1e-12)
    assert np.array_equal(np.asarray(blk), np.asarray(blk2)) and k == 1.0
    assert spectral_abscissa(M, np.diag(witness)) > 0 and spectral_abscissa(M, np.diag(w2)) > 0


def test_shared_case_is_never_certified_above_its_witness(case):
    M, blk, witness = case
    r = robstab(M, blk)
    assert r.certified
    assert r.lower <= 1.0 <= r.upper * (1 + 1e-9) <= np.abs(witness).max(), str(r)
    assert r.gap <= 1.01 + 1e-9, str(r)
    assert spectral_abscissa(M, 1.0001 * r.delta) >= 0


def test_the_scaling_that_overclaimed_proves_no_interval_through_the_crossing(case):
    """The hole itself: the scaling the cover accepted on [10.662, inf).  Phi is positive at
    the witness's crossing frequency, so crossings() must report a crossing before it or
    refuse the Hamiltonian."""
    M, _, _ = case
    d = np.array([2.1144931430717115e+05, 1.3576753600935257e-12, 8.2215492416638736e-01, 1.0])
    g = np.array([0.01081866185572312, 7.5060308075276, -0.5121646948983368, 1.059490280389222])
    Dz = Dw = np.diag(d)
    G = np.diag(g).astype(complex)
    beta, w0, wc = 0.9392317084624777, 10.662174322833106, 10.678873606601217
    fr = FrequencyResponse(M)
    assert scaled_lmax(popov_matrix(fr(w0), Dz, Dw, G, beta), Dw) < 0
    assert scaled_lmax(popov_matrix(fr(wc), Dz, Dw, G, beta), Dw) > 0
    try:
        w, e = crossings(M, DGScaling(Dz, Dw, G), beta, with_error=True)
    except ValueError:
        return
    assert np.any((w + e > w0) & (w - e < wc))


def test_cover_refuses_the_level_the_old_certificate_claimed(case):
    M, blk, _ = case
    assert not certified_upper(M, blk, beta=1 / 1.0647).certified


def _member(rng):
    c, t0, zeta = 10 ** rng.uniform(2, 4), rng.uniform(-0.85, 0.85), 10 ** rng.uniform(-4, -2)
    k_decoy = rng.uniform(1.05, 1.3) if rng.integers(2) else None
    return companion_sliver(c=c, t0=t0, zeta=zeta, k_decoy=k_decoy)


@pytest.mark.slow
def test_robstab_brackets_the_exact_margin_on_200_members():
    """Apex |t0| <= 0.85, curvature 1e2..1e4, damping 1e-4..1e-2, half with a decoy of vertex
    margin 1.05..1.3.  The exact margin is the Hurwitz conditions'; its witness at 1.001
    times it is unstable by eigenvalues.  The lower bound never exceeds it, the upper bound is
    an actual destabilizing Delta, and the bracket closes to tol = 1 % on all but a few
    members (where the guardians' box budget runs out first), never wider than 5 %."""
    rng = np.random.default_rng(2026)
    wrong, wide, sliver = [], [], 0
    for i in range(N_MEMBERS):
        M, blk, k, witness = _member(rng)
        assert spectral_abscissa(M, np.diag(witness)) > 0
        sliver += k == 1.0
        r = robstab(M, blk)
        if not (r.certified and r.lower <= k <= r.upper * (1 + 1e-9)):
            wrong.append((i, k, str(r)))
        elif r.gap > 1.01 + 1e-9:
            wide.append((i, r.gap))
        assert spectral_abscissa(M, 1.0001 * r.delta) >= 0
    assert wrong == []
    assert len(wide) <= 8 and all(g <= 1.05 for _, g in wide), wide   # 5 here, widest 1.044
    assert sliver >= 80          # the apex is the margin on many members (the rest: a coefficient's zero)


@pytest.mark.slow
def test_cover_never_proves_a_level_the_exact_margin_rules_out():
    """The frequency cover alone (the certificate of systems too large for the guardians),
    asked to prove mu < 1 / (1.01 k) on the first 5 members whose margin k is the sliver's
    apex: it must refuse every time.  Before the fix it proved it on draw 3 of this seed (and
    on draws 8 and 11, which the first 8 members would include)."""
    rng = np.random.default_rng(0)
    tried = 0
    while tried < 5:
        M, blk, k, _ = _member(rng)
        if k != 1.0:
            continue
        tried += 1
        assert not certified_upper(M, blk, beta=1 / (1.01 * k)).certified
