"""dexlib.robust against answers known independently of this code."""
import control as ct
import numpy as np
import pytest

from dexlib.robust import (
    AssumptionError,
    balred,
    check_assumptions,
    closed_loop,
    dksyn,
    freqresp,
    hinfsyn,
    load_controller,
    mussv,
    parse_blk,
    robstab,
    save_controller,
    spectral_abscissa,
    uncertain_closed_loop,
)
from dexlib.robust import blocks as bl
from dexlib.robust.dk import Channels, scaled_plant, search_gain
from dexlib.robust.dscale import fit_magnitude
from dexlib.robust.examples import distillation_column
from dexlib.robust.hinf import HinfResult, hinfnorm
from dexlib.robust.lti import lft_lower


def test_parse_blk_matlab_rows():
    b = parse_blk([[-2, 0], [3, 0], [2, 4]])
    assert [(x.kind, x.rows, x.cols) for x in b] == [("real", 2, 2), ("complex", 3, 3), ("full", 2, 4)]
    for bad in ([[0, 0]], [[-1, 2]], [[1.5, 0]], np.zeros((0, 2))):
        with pytest.raises(ValueError):
            parse_blk(bad)


def test_real_and_complex_mu_differ_rank_one():
    """M = a b^H: det(I - M Delta) = 1 - sum_i conj(b_i) a_i delta_i.  With c = (1, j):
    complex mu = |c_1| + |c_2| = 2; real delta must cancel Im, so delta = (1, 0): real mu = 1."""
    M = np.outer([1, 1j], [1, 1]).astype(complex)
    r = mussv(M, [[-1, 0], [-1, 0]])
    c = mussv(M, [[1, 0], [1, 0]])
    assert r.peak_upper == pytest.approx(1.0, rel=1e-3) and r.peak_lower == pytest.approx(1.0, rel=1e-6)
    assert c.peak_upper == pytest.approx(2.0, rel=1e-3) and c.peak_lower == pytest.approx(2.0, rel=1e-6)


def test_real_mu_of_a_complex_scalar_is_zero():
    r = mussv(np.array([[2j]]), [[-1, 0]])
    assert r.peak_upper < 1e-6 and r.peak_lower == 0.0


def test_full_block_is_max_singular_value(rng):
    A = rng.normal(size=(4, 3)) + 1j * rng.normal(size=(4, 3))
    r = mussv(A, [[3, 4]])
    s = np.linalg.svd(A, compute_uv=False)[0]
    assert r.peak_upper == pytest.approx(s, rel=1e-9)
    assert r.peak_lower == pytest.approx(s, rel=1e-6)


def test_diagonal_D_gives_spectral_radius():
    """D = diag(1, 10) makes D M D^-1 = [[1, 1], [1, 1]] normal: mu = rho(M) = 2."""
    M = np.array([[1, 10], [0.1, 1]], complex)
    r = mussv(M, [[1, 0], [1, 0]])
    assert r.peak_upper == pytest.approx(2.0, rel=1e-6)
    assert r.peak_lower == pytest.approx(2.0, rel=1e-6)


@pytest.mark.slow
def test_lower_never_above_upper_and_delta_is_singular(rng):
    for blk in ([[-2, 0], [-1, 0]], [[-1, 0], [1, 0], [1, 1]], [[2, 0], [1, 2]]):
        nr, nc = bl.dims(parse_blk(blk))
        for _ in range(4):
            M = rng.normal(size=(nc, nr)) + 1j * rng.normal(size=(nc, nr))
            r = mussv(M, blk)
            assert r.peak_lower <= r.peak_upper * (1 + 1e-9)
            if r.peak_lower > 0:
                D = r.delta
                assert abs(np.linalg.det(np.eye(nc) - M @ D)) < 1e-7
                assert bl.norm(parse_blk(blk), _block_values(D, blk)) == pytest.approx(1 / r.peak_lower, rel=1e-6)
                # real blocks stay real
                for b, (rr, cc) in zip(parse_blk(blk), bl.ranges(parse_blk(blk))):
                    if b.kind == "real":
                        assert np.allclose(D[rr, cc].imag, 0)


def _block_values(D, blk):
    out = []
    for b, (r, c) in zip(parse_blk(blk), bl.ranges(parse_blk(blk))):
        out.append(D[r, c][0, 0] if b.scalar else D[r, c])
    return out


def test_robstab_textbook_loop():
    """M(s) = 3 / (s + 1)^3 with one real delta: 1 - delta M has a root on the axis at w = 0
    for delta = 1/3 and at w = sqrt(3) for delta = -8/3: the margin is 1/3, at w = 0."""
    M = ct.ss(ct.tf([3.0], np.polymul([1, 1], np.polymul([1, 1], [1, 1]))))
    r = robstab(M, [[-1, 0]])
    assert r.certified and r.lower <= 1 / 3 <= r.upper * (1 + 1e-9)
    assert r.gap <= 1.01
    assert r.upper == pytest.approx(1 / 3, rel=2e-3)
    assert r.critical_frequency == pytest.approx(0.0, abs=1e-3)
    # the destabilizing perturbation: marginal at the margin, unstable just beyond
    assert spectral_abscissa(M, 1.01 * r.delta.real) > 0
    assert spectral_abscissa(M, 0.99 * r.delta.real) < 0


def test_robstab_finite_frequency_crossing():
    """With delta restricted by sign... use -M: now delta M = -delta 3/(s+1)^3 crosses at
    w = sqrt(3) for delta = -1/(-0.375 * -1) ... closed form: margin 8/3 at w = sqrt(3)."""
    M = ct.ss(ct.tf([-3.0], np.polymul([1, 1], np.polymul([1, 1], [1, 1]))))
    # 1 - delta M(s) = 0 at s = 0 needs delta = -1/3; the margin is still 1/3 at w = 0
    r = robstab(M, [[-1, 0]])
    assert r.upper == pytest.approx(1 / 3, rel=2e-3)
    # a loop whose real crossing is only at w = sqrt(3): M(s) = 3 s^2 / (s + 1)^3 ... use
    # M(s) = 3 / (s + 1)^3 - 3 / 1 shifted: G(s) = 3/(s+1)^3 - 3 has G(0) = 0, G(j sqrt3) = -3.375
    G = ct.ss(ct.tf([3.0], np.polymul([1, 1], np.polymul([1, 1], [1, 1])))) + ct.ss([], [], [], [[-3.0]])
    r = robstab(G, [[-1, 0]])
    assert r.upper == pytest.approx(1 / 3.375, rel=2e-3)
    assert r.critical_frequency == pytest.approx(np.sqrt(3), rel=2e-3)
    assert r.lower <= r.upper * (1 + 1e-9)
    H = freqresp(G, [r.critical_frequency])[0]
    assert abs(np.linalg.det(np.eye(1) - H @ r.delta)) < 1e-3


def test_hinfsyn_agrees_with_python_control_and_achieves_gamma():
    """Mixed sensitivity for G = 1/(s+1): z = [r - G u; 0.1 u], y = r - G u.  Our bounded
    synthesis (balanced plant, SB10AD bisection from a finite gamma) and python-control's
    hinfsyn must agree on the optimal gamma, and the closed loop must achieve it."""
    P = ct.ss([[-1.0]], [[0.0, 1.0]], [[-1.0], [0.0], [-1.0]], [[1.0, 0.0], [0.0, 0.1], [1.0, 0.0]])
    r = hinfsyn(P, 1, 1, gtol=1e-6)
    Kc, CLc, gam_c, _ = ct.hinfsyn(P, 1, 1)
    from dexlib.robust import hinfnorm
    assert r.gamma == pytest.approx(gam_c, rel=1e-3)
    assert hinfnorm(r.CL)[0] <= r.gamma * (1 + 1e-3)
    assert 0.5 < r.gamma < 2.0   # |S| <= 1 is not beatable at high frequency (z1 -> r)


def test_assumption_checks_name_the_failure():
    P = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 0.0], [1.0, 0.0]])
    with pytest.raises(AssumptionError, match=r"\(A2\) D12"):
        check_assumptions(P, 1, 1)
    # a zero of (A, B2, C1, D12) on the imaginary axis: C1 sees nothing at w = 0
    P = ct.ss([[0.0, 1.0], [-1.0, 0.0]], [[0.0, 0.0], [1.0, 1.0]], [[1.0, 0.0], [1.0, 0.0]],
              [[0.0, 0.0], [1.0, 0.0]])
    with pytest.raises(AssumptionError):
        check_assumptions(P, 1, 1)


#: Skogestad & Postlethwaite (2005), Table 8.2: peak mu after K-steps 1, 2, 3 (4th-order D-fits).
#: dkpy's documented example of the same problem stops at 1.0368, which this test once called
#: "Table 8.2"; the book prints these.
SP_TABLE_8_2 = (1.1818, 1.0238, 1.0189)
#: The gamma the book prints for its first K-step (the mu toolbox's hinfsyn stops its bisection
#: within a tolerance of 0.01 above the optimum, 1.1798).
SP_GAMMA_1 = 1.1823


@pytest.mark.slow
def test_dk_iteration_skogestaddistillation_column():
    """Table 8.2 with the book's settings, to 0.5% at every K-step: 4th-order D-scale fits on
    61 frequencies, the classical iteration (no gain search), the D-scales fitted as the mu
    toolbox fits them (musynflp -> fitmaglp -> magfit(d, [.26, .1, 4, 4]): an unweighted
    Chebyshev LP, ``d_fit="magfit"``); measured 1.1792, 1.0253, 1.0199.  Most of the gap was the
    fit: this package's weighted least squares gives 1.0345 and 1.0297 (1.0% and 1.1% above)."""
    P = distillation_column()
    kw = dict(omega=np.logspace(-3, 3, 61), max_iter=2, fit_order=4, auto_order=False, tol=0.0,
              progress=False, verbose=False, gain_search=False)
    r = dksyn(P, 2, 2, [[1, 0], [1, 0]], d_fit="magfit", **kw)
    mu = r.history["mu_upper"].to_numpy()
    assert len(mu) == 3 and r.history["K_order"].tolist() == [6, 22, 22]   # 22 states, as the book
    for got, book in zip(mu, SP_TABLE_8_2):
        assert got == pytest.approx(book, rel=0.005)
    assert r.mu_peak == pytest.approx(mu.min())
    assert np.all(r.history["d_gain"] == 1.0)
    lsq = dksyn(P, 2, 2, [[1, 0], [1, 0]], **kw).history["mu_upper"].to_numpy()
    assert lsq[0] == pytest.approx(mu[0], rel=1e-9)                        # same first K-step
    assert lsq[1] > SP_TABLE_8_2[1] * 1.008 and lsq[2] > SP_TABLE_8_2[2] * 1.008


def test_magfit_lp_fit_recovers_a_known_scaling():
    """fit_magnitude_lp (the mu toolbox's Chebyshev LP): a known stable minimum-phase D with
    lightly damped complex zeros is recovered from its magnitude with a tight bracket; with the
    toolbox's coarse one (htol 0.1) the fit stays inside the band it reports; the fit is stable
    and minimum phase either way."""
    from dexlib.robust.dscale import fit_magnitude_lp
    om = np.logspace(-2, 2, 50)
    target = np.abs((-om ** 2 + 0.2j * om + 1) / (-om ** 2 + 6j * om + 9)) * 0.5
    for htol, band in ((0.1, 0.26), (1e-6, 1e-4)):
        D = fit_magnitude_lp(om, target, 2, htol=htol)
        g = np.abs(freqresp(D, om)[:, 0, 0])
        assert np.max(np.abs(g ** 2 / target ** 2 - 1)) < band
        assert np.linalg.eigvals(D.A).real.max() < 0
        z = np.asarray(D.A - D.B @ np.linalg.inv(D.D) @ D.C)
        assert np.linalg.eigvals(z).real.max() < 0
    zeros = np.linalg.eigvals(z)
    assert np.allclose(sorted(zeros, key=lambda c: c.imag), [-0.1 - 0.995j, -0.1 + 0.995j], atol=1e-3)
    with pytest.raises(ValueError, match="positive and finite"):
        fit_magnitude_lp(om, -target, 2)
    with pytest.raises(ValueError, match="d_fit must be one of"):
        dksyn(distillation_column(), 2, 2, [[1, 0], [1, 0]], d_fit="chebyshev", progress=False, verbose=False)


def test_magfit_lp_fit_where_the_lp_crosses_zero():
    """Data the order-2 LP first fits with a |D|^2 that crosses zero between grid points (a
    positive real root in omega^2): points are added there and the fit that comes back is a
    stable minimum-phase D inside the band it reports on the data."""
    import dexlib.robust.dscale as ds
    from dexlib.robust.dscale import fit_magnitude_lp
    om = np.logspace(-2, 2, 60)
    mag = np.abs(1 / (1j * om + 1)) ** 5 + 1e-4
    calls = []
    real_roots = np.roots

    def roots(p):
        r = real_roots(p)
        calls.append(any(abs(c.imag) == 0 and c.real > 0 for c in r))
        return r
    ds.np.roots = roots
    try:
        D = fit_magnitude_lp(om, mag, 2)
    finally:
        ds.np.roots = real_roots
    assert any(calls)                                   # the crossing branch ran
    g = np.abs(freqresp(D, om)[:, 0, 0])
    band = np.max(np.maximum(g ** 2 / mag ** 2, mag ** 2 / g ** 2) - 1)
    assert np.isfinite(band) and band < 20
    assert np.linalg.eigvals(D.A).real.max() < 0
    z = np.asarray(D.A - D.B @ np.linalg.inv(D.D) @ D.C)
    assert np.linalg.eigvals(z).real.max() < 0


def test_table_8_2_first_k_step_is_the_central_controller_at_the_printed_gamma():
    """The book's first controller is the central controller at the gamma it prints, not the
    gamma-optimal one: at 1.1823 (``gamma_try``) the peak mu on the book's 61-point grid is
    1.18176, the book's 1.1818 to its printed digits; the optimal controller's is 1.1792."""
    P = distillation_column()
    r = hinfsyn(P, 2, 2, gamma_try=SP_GAMMA_1)
    assert r.K.nstates == 6 and r.gamma <= SP_GAMMA_1
    blk = [[1, 1], [1, 1], [2, 2]]
    mu = mussv(lft_lower(P, r.K, 2, 2), blk, np.logspace(-3, 3, 61), refine=False, lower=False)
    assert mu.peak_upper == pytest.approx(SP_TABLE_8_2[0], abs=1e-4)
    opt = mussv(lft_lower(P, hinfsyn(P, 2, 2).K, 2, 2), blk, np.logspace(-3, 3, 61), refine=False, lower=False)
    assert opt.peak_upper < SP_TABLE_8_2[0] - 2e-3
    with pytest.raises(RuntimeError, match="gamma_try = 1.1 is not reachable"):
        hinfsyn(P, 2, 2, gamma_try=1.1)


@pytest.mark.slow
def test_gain_search_never_worsens_the_k_step():
    """The D-scales' common gain is searched before each K-step (dksyn's default): c = 1, the
    classical iteration's K-step, is one of the candidates and wins ties, so the K-step's gamma
    is never above the classical one's; on the book's settings it lowers K-step 2's gamma from
    1.035 to 0.995 (gain 0.87).  The gamma it reports is the closed loop's norm on the scaled
    plant, computed again here; a c = 1 result better than any other gain is kept."""
    P = distillation_column()
    kw = dict(omega=np.logspace(-3, 3, 61), max_iter=1, fit_order=4, auto_order=False, tol=0.0,
              progress=False, verbose=False)
    on = dksyn(P, 2, 2, [[1, 0], [1, 0]], **kw)
    off = dksyn(P, 2, 2, [[1, 0], [1, 0]], gain_search=False, **kw)
    assert on.history["gamma"].iloc[0] == pytest.approx(off.history["gamma"].iloc[0], rel=1e-9)
    assert on.history["gamma"].iloc[1] < off.history["gamma"].iloc[1] - 0.02
    assert 0.5 < on.history["d_gain"].iloc[1] < 0.95
    ch = Channels.of(P, [[1, 0], [1, 0]], 2, 2)
    assert (ch.nd, ch.ne, ch.nmeas, ch.ncon) == (2, 2, 2, 2)
    c, syn, Pk, fits = search_gain(P, off.fits, ch)
    one = hinfsyn(scaled_plant(P, off.fits, ch), 2, 2)
    assert syn.gamma <= one.gamma
    assert hinfnorm(lft_lower(Pk, syn.K, 2, 2))[0] == pytest.approx(syn.gamma, rel=1e-5)
    # a c = 1 K-step that beats every other gain (its gamma set below any reachable one) is kept
    best = HinfResult(one.K, one.CL, 0.5, one.rcond)
    c1, syn1, _, fits1 = search_gain(P, off.fits, ch, syn_one=best)
    assert c1 == 1.0 and syn1 is best
    assert all(np.array_equal(a.D, b.D) for a, b in zip(fits1, off.fits))


@pytest.mark.slow
def test_dk_defaultsdistillation_column():
    """At its defaults (grid from the closed loop, fit orders chosen per block and checked off
    the grid, the D-scales' gain searched before each K-step, a relative stopping tolerance over
    three K-steps) dksyn reaches robust performance on the column, peak mu <= 1.00 (0.978 here;
    S&P's mu-optimal controller 0.9737): the classical iteration stopped at 1.015, the old
    defaults at 1.0675, dkpy at its documented settings 1.036.  The controller returned is the
    best iterate, and the table says which."""
    P = distillation_column()
    r = dksyn(P, 2, 2, [[1, 0], [1, 0]], progress=False, verbose=False)
    assert r.mu_peak <= 1.00
    h = r.history
    assert r.mu_peak == pytest.approx(h["mu_upper"].min())
    assert int(h.loc[h["best"], "iteration"].iloc[0]) == r.best_iteration
    assert np.all(r.omega[1:] >= 1e-4)   # not pulled decades down by W_p's pole at 1e-6 rad/s


def test_hinfsyn_gamma_is_the_closed_loop_norm():
    """hinfsyn's gamma is the H-infinity norm of the closed loop it returns, computed
    independently (AB13DD on F_l(P, K)), not SLICOT's word for it."""
    P = distillation_column()
    r = hinfsyn(P, 2, 2)
    assert r.gamma == pytest.approx(hinfnorm(lft_lower(P, r.K, 2, 2))[0], rel=1e-5)  # AB13DD tol 1e-6
    assert r.gamma == pytest.approx(1.18, rel=0.01)       # Table 8.2, first K-step


@pytest.mark.slow
def test_dk_accepts_the_performance_block_last():
    """dkpy / mu-toolbox users write blk with the performance block last; the sizes tell, and
    the result is the same as with the uncertainty blocks alone.  A blk that fits neither
    convention names the fix."""
    P = distillation_column()
    kw = dict(max_iter=1, progress=False, verbose=False, omega=np.logspace(-3, 3, 41))
    a = dksyn(P, 2, 2, [[1, 0], [1, 0]], **kw)
    b = dksyn(P, 2, 2, [[1, 1], [1, 1], [2, 2]], **kw)
    assert a.mu_peak == pytest.approx(b.mu_peak, rel=1e-9)
    with pytest.raises(ValueError, match="performance block"):
        dksyn(P, 2, 2, [[2, 2], [2, 2], [2, 2]], **kw)


def test_dscale_fit_is_stable_minimum_phase():
    om = np.logspace(-2, 2, 50)
    target = np.abs((1j * om + 0.5) / (1j * om + 5.0)) * 3.0
    D = fit_magnitude(om, target, 1)
    assert np.linalg.eigvals(D.A).real.max() < 0
    z = np.asarray(D.A - D.B @ np.linalg.inv(D.D) @ D.C)
    assert np.linalg.eigvals(z).real.max() < 0
    assert np.allclose(np.abs(freqresp(D, om)[:, 0, 0]), target, rtol=1e-4)


def test_balred_matches_full_and_keeps_unstable_part(rng):
    A = np.diag([-1.0, -2.0, -50.0, -80.0, 0.5])
    B = rng.normal(size=(5, 2))
    C = rng.normal(size=(2, 5))
    C[:, 2:4] *= 1e-4   # two weak fast modes
    K = ct.ss(A, B, C, np.zeros((2, 2)))
    red = balred(K, 3)
    assert red.n_unstable == 1
    assert np.sum(np.linalg.eigvals(red.K.A).real > 0) == 1
    om = np.logspace(-2, 3, 100)
    Gs_err = np.abs(freqresp(K, om) - freqresp(red.K, om)).max()
    assert Gs_err <= red.bound * 1.01 + 1e-12
    with pytest.raises(ValueError, match="unstable"):
        balred(K, 0)


def test_controller_file_rebuilds_the_loop(tmp_path):
    P = ct.ss([[-1.0]], [[1.0, 1.0, 1.0]], [[1.0], [1.0], [1.0]],
              [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
    K = ct.ss([[-3.0]], [[1.0]], [[-2.0]], [[0.0]])
    sizes = dict(nw=1, nd=1, nu=1, nz=1, ne=1, ny=1)
    save_controller(tmp_path / "K.npz", K, P, sizes, [[-1, 0]], (1.5, 1.6))
    assert (tmp_path / "K.mat").exists() and not list(tmp_path.glob("*.tmp*"))
    f = load_controller(tmp_path / "K.npz")
    CL = closed_loop(f)
    from dexlib.robust.lti import lft_lower
    ref = lft_lower(P, K, 1, 1)
    om = [0.0, 1.0, 10.0]
    assert np.allclose(freqresp(CL, om), freqresp(ref, om))
    # F_u with Delta = 0 is the performance part of the closed loop
    assert np.allclose(freqresp(uncertain_closed_loop(f, np.zeros((1, 1))), om), freqresp(CL[1:, 1:], om))


@pytest.mark.slow
def test_paper_controller_file_is_robustly_stable():
    """K_2d.npz (notebook 03) rebuilds the loop from the file alone and is robustly stable
    for the full 40% / 50% box: margin >= 1, by a fresh analysis and at the box's vertices."""
    from dexlib.paths import MODELS
    from dexlib.synthesis.design import brute_force, uncertainty_loop
    f = load_controller(MODELS / "controllers" / "K_2d.npz")
    sizes = {k: f[k] for k in ("nw", "nd", "nu", "nz", "ne", "ny")}
    M = uncertainty_loop(f["P"], f["K"], sizes)
    r = robstab(M, f["blk"])
    assert r.lower >= 1.0 and float(f["margin_lower"]) >= 1.0
    assert r.lower == pytest.approx(float(f["margin_lower"]), rel=1e-3)
    bf = brute_force(M, f["blk"], 1.0, n_random=50, seed=1)
    assert bf["vertices"] == bf["n_vertices"] and bf["random"] == bf["n_random"]
    # and the destabilizing perturbation found really destabilizes
    assert spectral_abscissa(M, 1.01 * r.delta.real) > 0


def test_hinfsyn_is_time_bounded(monkeypatch):
    """A SLICOT call that spins (simulated: it sleeps) is killed and reported."""
    import time

    import slycot
    monkeypatch.setattr(slycot, "sb10ad", lambda *a, **k: time.sleep(30))
    P = ct.ss([[-1.0]], [[0.0, 1.0]], [[-1.0], [0.0], [-1.0]], [[1.0, 0.0], [0.0, 0.1], [1.0, 0.0]])
    t0 = time.perf_counter()
    with pytest.raises(TimeoutError, match="did not return within"):
        hinfsyn(P, 1, 1, timeout=0.5)
    assert time.perf_counter() - t0 < 10
