"""Small systems, tight answers: a mass-spring-damper with uncertain mass and stiffness,
built with the uncertain layer as a state space (x1' = x2, x2' = (u - c x2 - k x1) / m, the
1 / m written with ``ureal`` and ``inv``), under a filtered PID (case A) and a static gain
(case B), whose exact margins follow from the characteristic polynomial.

Case A: m = 1 +- 20 %, k = 4 +- 30 %, c = 0.5, C(s) = 20 + 10 / s + 5 s / (0.01 s + 1):

    p(s) = 0.01 m s^4 + (m + 0.005) s^3 + (5.7 + 0.01 k) s^2 + (k + 20.1) s + 10.

At scale t of the box, m = 1 - 0.2 t at its lowest and k >= 4 - 1.2 t; for t < 5 every
coefficient is positive and both Hurwitz determinants are too (checked below on a grid of
the box at 0.999 x 5), and at t = 5 the mass reaches 0: the loop loses well-posedness, and
past it a4 < 0 puts a root in the right half plane.  Exact margin 5.

Case B: m = 1 +- 10 %, k = 4 +- 30 %, gain 2: p(s) = m s^2 + 0.5 s + k + 2, stable exactly
while m > 0 and k > -2; k = 4 - 1.2 t reaches -2 at t = 5 (a real root through s = 0) first,
m = 1 - 0.1 t reaches 0 only at t = 10.  Exact margin 5, so the real-mu peak is 1 / 5 = 0.2,
at w = 0 (for w > 0 the imaginary part 0.5 w of p(jw) never vanishes)."""
import control as ct
import numpy as np
import pytest

from dexlib.robust import mussv, robstab, spectral_abscissa
from dexlib.robust import uncertain as U
from dexlib.robust.mu import FrequencyResponse, _FullScaling, _Scaling, _upper_fast, _upper_full

KP, KI, KD, TAU, C = 20.0, 10.0, 5.0, 0.01, 0.5


def _plant(m_pct):
    """1 / (m s^2 + c s + k) as the uncertain state space x1' = x2, x2' = (u - c x2 - k x1) / m."""
    m = U.ureal("m", 1.0, percentage=m_pct)
    k = U.ureal("k", 4.0, percentage=30)
    A = U.block([[0.0, 1.0], [-1.0 * k / m, -C / m]])
    B = U.block([[0.0], [1.0 / m]])
    return U.state_space(A, B, np.array([[1.0, 0.0]]), 0.0)


def case_a():
    s = ct.tf("s")
    pid = KP + KI / s + KD * s / (TAU * s + 1)
    return U.feedback(_plant(20) * pid, 1)


def case_b():
    return U.feedback(_plant(10) * 2.0, 1)


def _poly_a(m, k):
    return np.array([TAU * m, m + C * TAU, C + k * TAU + KP * TAU + KD, k + KP + KI * TAU, KI])


def _stable_poly(p):
    return p[0] > 0 and np.roots(p).real.max() < 0


def test_the_exact_margins_are_what_the_polynomials_say():
    """Independent of robstab: the polynomials on a grid of 0.999 x the exact box are stable,
    the layer's closed loops have the same poles there, and just past 5 they are not."""
    la, lb = case_a(), case_b()
    for t in (0.999 * 5.0,):
        for dm in np.linspace(-1, 1, 21):
            for dk in np.linspace(-1, 1, 21):
                m, k = 1.0 + 0.2 * t * dm, 4.0 + 1.2 * t * dk
                assert _stable_poly(_poly_a(m, k))
                mb = 1.0 + 0.1 * t * dm
                assert _stable_poly(np.array([mb, C, k + 2.0]))
    # the layer's loop is the polynomial's (poles compared at a few points of the box)
    for m, k in ((0.2, -1.0), (1.5, 9.0), (0.05, 4.0)):
        poles = np.sort_complex(U.usubs(la, m=m, k=k).poles())
        np.testing.assert_allclose(poles, np.sort_complex(np.roots(_poly_a(m, k))), rtol=1e-7)
    # past the margin: A with the mass through zero, B with the stiffness below -2
    assert U.usubs(la, m=-0.001, k=4.0).poles().real.max() > 0
    assert U.usubs(lb, m=1.0, k=-2.001).poles().real.max() > 0


def test_case_a_is_certified_within_one_percent():
    r = robstab(case_a())
    assert r.certified
    assert r.lower <= 5.0 <= r.upper * (1 + 1e-9), str(r)
    assert r.gap <= 1.01, str(r)
    # the lower bound never exceeds a destabilizing perturbation: the witness, a little
    # enlarged, is unstable or ill-posed (m at or below 0)
    M, _, _ = U.lftdata(case_a())
    assert spectral_abscissa(_m_delta(case_a()), 1.001 * r.delta.real) >= 0
    assert r.lower <= np.abs(r.delta).max() * (1 + 1e-9)
    assert M.nstates == 4


def _m_delta(loop):
    from dexlib.robust.uncertain import as_m_delta
    return as_m_delta(loop, None, "test")[0]


def test_case_b_certified_bound_and_mussv_peak_agree_with_the_exact_value():
    r = robstab(case_b())
    assert r.certified and r.lower <= 5.0 <= r.upper * (1 + 1e-9), str(r)
    assert 1.0 / r.lower == pytest.approx(0.2, rel=0.01)       # certified mu <= 1 / lower
    mu = mussv(case_b())
    assert mu.peak_upper >= 0.2 * (1 - 1e-6)                    # a bound, never below mu
    assert mu.peak_upper == pytest.approx(0.2, rel=0.01), str(mu)
    assert mu.peak_lower == pytest.approx(0.2, rel=1e-6), str(mu)
    # no frequency's upper bound sits near the complex one (the scalar scalings alone give
    # 0.947 at 2.95 rad/s on the repeated m; see the next test)
    assert mu.upper.max() <= 0.2 * 1.01


def test_mussv_lower_bound_at_zero_does_not_depend_on_the_grid():
    alone = mussv(case_b(), omega=[0.0]).lower[0]
    for grid in ([0.0, 1.0, 2.0, 3.0], [0.0, 0.5, 1.0, 1.5]):
        assert mussv(case_b(), omega=grid).lower[0] == pytest.approx(alone, rel=1e-9)
    assert alone == pytest.approx(0.2, rel=1e-9)


def test_full_scalings_on_a_repeated_block_are_valid_and_tight():
    """With m kept repeated (lftdata without reduction: 1 / m three times), real mu is 0.1 at
    every w > 0 (the repeated LFT is ill-posed at m = 0, 10 x the 10 %, at every frequency).
    The scalar scalings' bound at 2.95 rad/s is 0.947, near the complex one; the full ones
    (from the scalar ones, alone) are below it and above 0.1, and along a grid through 2.94
    and 2.95 rad/s mussv's bound stays within 20 % of 0.1, never below its lower bound."""
    from dexlib.robust import blocks as bl
    P, blk, _ = U.lftdata(case_b(), reduce=False)
    blocks = bl.parse_blk(blk)
    assert any(b.rows > 1 for b in blocks)
    nw, nz = bl.dims(blocks)
    M = U._sub(P, range(nz), range(nw))
    H = FrequencyResponse(M)(2.95)
    sc, fs = _Scaling(blocks), _FullScaling(blocks)
    b_scalar, x = _upper_fast(H, sc)
    b_full, _ = _upper_full(H, fs, [fs.from_scalar(x, sc)])
    assert b_scalar > 0.9 and 0.1 * (1 - 1e-6) <= b_full < 0.5 * b_scalar
    grid = np.linspace(2.9, 3.0, 11)
    mu = mussv(M, blk, omega=grid)
    assert np.all(mu.upper >= mu.lower) and np.all(mu.lower <= 0.1 * (1 + 1e-6))
    assert mu.lower.max() == pytest.approx(0.1, rel=1e-6)
    assert mu.upper.max() <= 0.12, mu.upper


def test_progress_changes_nothing():
    a = robstab(case_b(), progress=True)
    b = robstab(case_b())
    assert (a.lower, a.upper) == (b.lower, b.upper)


def test_local_guardian_fits_never_prove_a_box_past_the_margin():
    """The pieces' fits (hurwitz.certify_local) decide what the whole box's fit leaves open
    near m = 0; a box past the exact margin 5, where m < 0 somewhere, must never be proven,
    and the guardians' lower bound on case A stays at or below 5 whatever the range."""
    from dexlib.robust import blocks as bl
    from dexlib.robust import hurwitz
    M = _m_delta(case_a())
    _, blk, _ = U.lftdata(case_a())
    blocks = bl.parse_blk(blk)
    signs = np.sign(hurwitz.guardians(M, blocks, np.zeros(len(blocks))))
    for k in (5.001, 5.05, 6.0):
        v = hurwitz.certify_local(M, blocks, (-np.full(2, k), np.full(2, k)), signs, max_fits=256)
        assert not v.proved
    assert hurwitz.certify_local(M, blocks, (-np.full(2, 4.97), np.full(2, 4.97)), signs).proved
    for k_hi in (5.0, 8.0):
        hm = hurwitz.margin_lower(M, blocks, (0.0, k_hi), tol=1e-3)
        assert hm.lower <= 5.0
        if hm.witness is not None:
            assert spectral_abscissa(M, bl.assemble(blocks, hm.witness).real) >= 0


def test_case_a_given_as_m_and_blk_with_m_repeated_is_certified_within_one_percent():
    """The loop of case A as (M, blk) with 1 / m three times (lftdata without reduction):
    robstab analyses it with the channels the loop sees, and says its answer of the loop
    given (delta in its structure, destabilizing it)."""
    from dexlib.robust import blocks as bl
    P, blk, _ = U.lftdata(case_a(), reduce=False)
    assert blk.tolist()[0] == [-3, 0]
    nw, nz = bl.dims(bl.parse_blk(blk))
    M = U._sub(P, range(nz), range(nw))
    r = robstab(M, blk)
    assert r.certified and r.lower <= 5.0 <= r.upper * (1 + 1e-9) and r.gap <= 1.01, str(r)
    assert r.delta.shape == (nw, nz)
    assert spectral_abscissa(M, 1.001 * r.delta) >= 0


def test_a_hidden_ill_posed_channel_bounds_the_margin():
    """delta I_2 on [2 / (s + 1), 0; 0, 4]: the second channel is an algebraic loop that
    nothing sees, ill-posed at delta = 1/4, before the pole -1 + 2 delta crosses at 1/2.
    The reduction drops the channel; the margin of the loop given stays 1/4, and the
    witness makes it ill-posed.  Without the isolated loop's gain above 2 it is 1/2."""
    G = ct.ss(ct.tf([2.0], [1.0, 1.0]))
    for d, true in ((4.0, 0.25), (0.25, 0.5)):
        M = ct.ss(G.A, np.hstack([G.B, [[0.0]]]), np.vstack([G.C, [[0.0]]]),
                  [[float(G.D[0, 0]), 0.0], [0.0, d]])
        r = robstab(M, [[-2, 0]])
        assert r.certified and r.lower <= true <= r.upper * (1 + 1e-9) and r.gap <= 1.01, str(r)
        assert spectral_abscissa(M, r.delta * (1 + 1e-3 * (true == 0.5))) >= 0
