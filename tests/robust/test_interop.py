"""dexlib.robust beside python-control: uncertain transfer functions written the natural way,
the lower LFT of uncertain plants, DKResult unpacking, and the named errors.

The references are independent of the code under test: the characteristic polynomials and
frequency responses computed by numpy from the coefficients, python-control's own
``StateSpace.lft``, and the hand-built state space of tests/robust/test_small_systems.py."""
import control as ct
import numpy as np
import pytest

import dexlib.robust as R
from dexlib.robust import uncertain as U
from dexlib.robust.lti import lft_lower

C = 0.5


def _mk():
    return U.ureal("m", 1.0, percentage=20), U.ureal("k", 4.0, percentage=30)


def _box(n=5):
    for m in np.linspace(0.8, 1.2, n):
        for k in np.linspace(2.8, 5.2, n):
            yield m, k


def _response(sys, w):
    return np.array([complex(np.squeeze(sys(1j * x))) for x in w])


@pytest.mark.parametrize("variable", ["dexlib", "python-control"])
def test_mass_spring_damper_written_the_natural_way(variable):
    """1 / (m s^2 + c s + k), with either library's s: each parameter enters once, and at
    every point of the box the frequency response is numpy's polynomial ratio."""
    m, k = _mk()
    s = R.tf("s") if variable == "dexlib" else ct.tf("s")
    G = 1 / (m * s**2 + C * s + k)
    _, blk, atoms = R.lftdata(G)
    assert blk.tolist() == [[-1, 0], [-1, 0]] and sorted(a.name for a in atoms) == ["k", "m"]
    w = np.array([0.0, 0.3, 2.0, 7.0])
    for mv, kv in _box():
        got = _response(R.usubs(G, m=mv, k=kv), w)
        np.testing.assert_allclose(got, 1.0 / np.polyval([mv, C, kv], 1j * w), rtol=1e-12)
    same = R.tf(1.0, [m, C, k])                         # MATLAB's tf(1, [m c k])
    np.testing.assert_allclose(_response(R.usubs(same, m=0.9, k=5.0), w),
                               _response(R.usubs(G, m=0.9, k=5.0), w), rtol=1e-12)


def test_case_a_written_the_natural_way_is_certified_within_one_percent():
    """The issue's case A, end to end from ``1/(m*s**2 + c*s + k)`` and a PID in s: the exact
    margin is 5 (the mass reaches 0; test_small_systems derives it from the polynomial)."""
    m, k = _mk()
    s = R.tf("s")
    pid = 20 + 10 / s + 5 * s / (0.01 * s + 1)
    r = R.robstab(R.feedback(1 / (m * s**2 + C * s + k) * pid, 1))
    assert r.certified and r.lower <= 5.0 <= r.upper * (1 + 1e-9), str(r)
    assert r.upper / r.lower <= 1.01, str(r)


def test_rational_arithmetic_agrees_with_python_control_at_the_nominal():
    """Sums, products, quotients and negative powers of uncertain rationals: at the nominal
    values each equals python-control's arithmetic on the nominal transfer functions."""
    m, k = _mk()
    s, sc = R.tf("s"), ct.tf("s")
    G, Gc = (m * s + 2.0) / (s**2 + k * s + 1.0), (1.0 * sc + 2.0) / (sc**2 + 4.0 * sc + 1.0)
    H, Hc = 3.0 / (s + m), 3.0 / (sc + 1.0)
    w = np.array([0.1, 1.0, 10.0])
    for ours, theirs in ((G + H, Gc + Hc), (G - H, Gc - Hc), (G * H, Gc * Hc), (G / (s + 3.0), Gc / (sc + 3.0)),
                         (-G, -Gc), (H**2, Hc**2), ((s + k)**-2, (sc + 4.0)**-2), (np.float64(2.0) * G, 2.0 * Gc)):
        np.testing.assert_allclose(_response(ours.nominal, w), _response(theirs, w), rtol=1e-12)
        np.testing.assert_allclose(_response(R.uss(ours).nominal, w), _response(theirs, w), rtol=1e-10)


def test_a_dynamic_uncertain_system_meets_a_rational_through_the_state_space():
    m, _ = _mk()
    G = m * ct.tf([1.0], [1.0, 1.0])                   # dynamic: not a coefficient
    s = R.tf("s")
    loop = R.feedback(G * (1 / (s + 2.0)), 1)
    np.testing.assert_allclose(np.sort(R.usubs(loop, m=1.1).poles().real),
                               np.sort(np.roots(np.polyadd(np.polymul([1, 1], [1, 2]), [1.1])).real), rtol=1e-10)


def test_improper_and_bad_rationals_are_named():
    m, _ = _mk()
    s = R.tf("s")
    with pytest.raises(ValueError, match="improper"):
        R.uss(m * s**2 + 1.0)
    with pytest.raises(ValueError, match="only variable is 's'"):
        R.tf("z")
    with pytest.raises(ValueError, match="denominator"):
        R.tf([1.0])
    with pytest.raises(ValueError, match="coefficient"):
        R.tf([m * ct.tf([1.0], [1.0, 1.0])], [1.0, 1.0])
    with pytest.raises(ValueError, match="exponent"):
        s**0.5
    with pytest.raises(ValueError, match="leading denominator coefficient is 0"):
        R.uss(1 / ((m - 1.0) * s + 1.0))                  # m - 1 is 0 at the nominal


def test_lft_of_certain_systems_is_python_controls():
    rng = np.random.default_rng(4)
    P = ct.rss(4, 3, 3, strictly_proper=False)
    P = ct.ss(P.A - 5 * np.eye(4), P.B, P.C, 0.1 * rng.normal(size=(3, 3)))
    K = ct.ss([[-2.0]], [[1.0]], [[0.5]], [[0.2]])
    w = [0.2, 3.0]
    ours = R.lft(P, K).nominal
    theirs = P.lft(K, nu=1, ny=1)
    for x in w:
        np.testing.assert_allclose(ours(1j * x), theirs(1j * x), rtol=1e-10)


def test_lft_of_an_uncertain_plant_is_the_lft_of_each_instance():
    a = U.ureal("a", 1.0, plusminus=0.5)
    P = R.block([[0.0, 1.0], [1.0, a * ct.tf([1.0], [1.0, 1.0])]])
    K = ct.tf([-2.0], [0.1, 1.0])
    CL = R.lft(P, K)
    for av in (0.5, 1.0, 1.5):
        inst = ct.ss(R.usubs(P, a=av)).lft(ct.ss(K), nu=1, ny=1)
        np.testing.assert_allclose(R.usubs(CL, a=av)(2j), inst(2j), rtol=1e-10)
    with pytest.raises(ValueError, match="K maps"):
        R.lft(P, K, nu=2)


def test_dksyn_result_unpacks_as_musyn():
    from dexlib.robust.examples import distillation_column
    P = distillation_column()
    r = R.dksyn(P, 2, 2, [[1, 0], [1, 0]], max_iter=0, progress=False, verbose=False)
    K, CL, mu, info = r
    assert info is r and K is r.K and mu == r.mu_peak
    ref = lft_lower(P, K, 2, 2)
    for x in (0.01, 1.0):
        np.testing.assert_allclose(CL(1j * x), ref(1j * x), rtol=1e-12)
    assert len(repr(r)) < 200


def test_the_iteration_table_prints_whole_lines_beside_the_bar(capsys):
    from dexlib.robust.examples import distillation_column
    R.dksyn(distillation_column(), 2, 2, [[1, 0], [1, 0]], max_iter=0, progress=True, verbose=True)
    out = capsys.readouterr().out.splitlines()
    assert out[0].split()[:2] == ["Iter", "gamma"] and out[1].split()[0] == "1"
    assert out[-1].startswith("best controller: iteration 1")


def test_named_errors():
    unstable = ct.tf([1.0], [1.0, -2.0])
    with pytest.raises(R.UnstableError, match="pole at 2"):
        R.hinfnorm(unstable)
    g, w = R.hinfnorm(unstable, unstable="inf")
    assert g == np.inf and np.isnan(w)
    certain = R.uss(ct.tf([1.0], [1.0, 1.0]))
    k = U.ureal("k", 1.0, plusminus=1.0)
    for f in (R.robstab, R.mussv):
        with pytest.raises(R.NoUncertaintyError, match="no loop through Delta"):
            f(certain)
        with pytest.raises(R.NoUncertaintyError, match="no loop through Delta"):
            f(R.feedback(0.0 * k + ct.tf([1.0], [1.0, 1.0]), 1))      # k drops out
    with pytest.raises(R.NoUncertaintyError, match="blk is empty"):
        R.robstab(ct.tf([1.0], [1.0, 1.0]), np.zeros((0, 2)))
    P = ct.rss(3, 3, 2, strictly_proper=True)
    with pytest.raises(ValueError, match="3 outputs: nmeas = 4"):
        R.hinfsyn(P, 4, 1)
    with pytest.raises(ValueError, match="2 inputs: ncon = 3"):
        R.hinfsyn(P, 1, 3)
    with pytest.raises(ValueError, match="2-D matrix"):
        R.mussv(np.ones(3), [[1, 0], [1, 0], [1, 0]])
    d = U.ultidyn("D", (1, 1))
    with pytest.raises(ValueError, match="enters once"):
        R.lftdata(d * ct.tf([1.0], [1.0, 1.0]) + d)


def test_interconnect_by_signal_names_equals_the_algebra():
    """A loop joined by names (python-control's interconnect, one atom in two systems) equals
    the same loop written with feedback and series, at every instance."""
    k, m = U.ureal("k", 2.0, plusminus=1.0), U.ureal("m", 1.0, percentage=20)
    G = 1 / (m * R.tf("s") + 1.0)
    P = R.uss(k * G, name="P", inputs="u", outputs="y")
    F = R.uss(k * ct.tf([1.0], [0.1, 1.0]), name="F", inputs="y", outputs="ym")
    Kc = ct.tf([3.0], [1.0], inputs="e", outputs="u", name="C")
    e = ct.summing_junction(inputs=["r", "-ym"], output="e")
    loop = R.interconnect([P, F, Kc, e], inplist=["r"], outlist=["y"])
    ref = R.feedback(k * G * 3.0, k * ct.tf([1.0], [0.1, 1.0]))
    assert R.lftdata(loop)[1].tolist() == [[-2, 0], [-1, 0]]      # k twice, m once
    for kv, mv in ((1.0, 0.8), (2.0, 1.0), (3.0, 1.2)):
        np.testing.assert_allclose(np.sort_complex(R.usubs(loop, k=kv, m=mv).poles()),
                                   np.sort_complex(R.usubs(ref, k=kv, m=mv).poles()), rtol=1e-9)
    with pytest.raises(ValueError, match="no signal names"):
        R.interconnect([k * G, e], inplist=["r"], outlist=["y"])
    with pytest.raises(ValueError, match="2 names for 1 inputs"):
        R.uss(k * G, name="P", inputs=["a", "b"], outputs="y")


def test_lft_lower_is_python_controls_lft():
    """The hand-written lower LFT that D-K uses is python-control's StateSpace.lft."""
    rng = np.random.default_rng(7)
    P = ct.rss(5, 4, 3)
    P = ct.ss(P.A - 3 * np.eye(5), P.B, P.C, 0.2 * rng.normal(size=(4, 3)))
    K = ct.rss(2, 1, 2)
    K = ct.ss(K.A - 2 * np.eye(2), K.B, K.C, 0.1 * rng.normal(size=(1, 2)))
    ours, theirs = lft_lower(P, K, 2, 1), P.lft(K, nu=1, ny=2)
    for x in (0.0, 0.5, 4.0):
        np.testing.assert_allclose(ours(1j * x), theirs(1j * x), rtol=1e-10, atol=1e-12)


def test_dk_iteration_with_strategies_is_dksyn():
    """DKIteration built by hand (dkpy's way: strategies passed in) and dksyn with the same
    settings give the same iteration, bit for bit; an unknown setting is named."""
    from dexlib.robust.examples import distillation_column
    P, om = distillation_column(), np.logspace(-3, 3, 41)
    it = R.DKIteration(stopping=R.Plateau(max_iter=1), d_scale_fit=R.DScaleFit(order=2, auto_order=False))
    a = it.synthesize(P, 2, 2, [[1, 0], [1, 0]], omega=om, progress=False, verbose=False)
    b = R.dksyn(P, 2, 2, [[1, 0], [1, 0]], omega=om, max_iter=1, fit_order=2, auto_order=False,
                progress=False, verbose=False)
    assert a.history.equals(b.history)
    for X, Y in zip((a.K.A, a.K.B, a.K.C, a.K.D), (b.K.A, b.K.B, b.K.C, b.K.D)):
        assert np.array_equal(X, Y)
    with pytest.raises(TypeError, match="max_iters"):
        R.dksyn(P, 2, 2, [[1, 0], [1, 0]], max_iters=1)
