"""The uncertain-model layer (issue 18, item 5): ureal / ultidyn / uss arithmetic, lftdata,
usample, and the analysis functions taking an uncertain system directly."""
import control as ct
import numpy as np
import pytest

from dexlib.model import lft
from dexlib.paths import MODELS
from dexlib.robust import dksyn, mussv, robstab
from dexlib.robust import uncertain as U


def _tf_coeffs(S):
    tf = ct.tf(S)
    num, den = np.asarray(tf.num[0][0], float), np.asarray(tf.den[0][0], float)
    return np.trim_zeros(num / den[0], "f"), den / den[0]


def _mathworks_loop():
    """MathWorks, robstab reference page ("Robust stability of uncertain system"), as
    :func:`dexlib.robust.examples.mathworks_robstab_loop` builds it: (G, its unit feedback loop)."""
    from dexlib.robust.examples import mathworks_robstab_loop
    return mathworks_robstab_loop(open_loop=True), mathworks_robstab_loop()


@pytest.mark.slow
def test_mathworks_example_structure_values_and_margin():
    G, loop = _mathworks_loop()
    M, blk, atoms = U.lftdata(loop)
    # q2 enters bilinearly (2 q1 q2): repeated twice; q1 once, after the reduction
    assert blk.tolist() == [[-1, 0], [-2, 0]] and [a.name for a in atoms] == ["q1", "q2"]
    assert U.lftdata(loop, reduce=False)[1].tolist() == [[-4, 0], [-4, 0]]
    num, den = _tf_coeffs(U.usubs(G, q1=2.0, q2=0.5))
    np.testing.assert_allclose(num, [1.0, 3.0, 1.01], rtol=1e-12)
    np.testing.assert_allclose(den, [1.0, 2.5, 2.5, 6 * 2 + 6 * 0.5 + 2 * 2 * 0.5], rtol=1e-12)
    # exact margin 3/11 (Hurwitz: unstable only inside (q1 - 1)^2 + (q2 - 1)^2 < 0.01); the
    # destabilizing Delta is found exactly, at q1 = 1.1, q2 = 1.0
    res = robstab(loop, certify=False)
    assert res.upper == pytest.approx(3 / 11, rel=1e-9)
    d = np.diag(res.delta)
    assert 1.4 + 1.1 * d[0] == pytest.approx(1.1, abs=1e-9) and 0.85 + 0.85 * d[1] == pytest.approx(1.0, abs=1e-6)


def test_textbook_margins_real_and_dynamic():
    """1 / (s + 1 + k), k = 2 +- 50%: the pole -(3 + delta) reaches 0 at |delta| = 3; the same
    with multiplicative LTI uncertainty 0.5 (1 + D) / (s + 1), ||D|| <= 1."""
    k = U.ureal("k", 2.0, percentage=50)
    r = robstab(U.feedback(k * ct.tf([1.0], [1.0, 1.0]), 1))
    assert r.certified and r.lower <= 3.0 <= r.upper and r.upper == pytest.approx(3.0, rel=1e-9)
    D = U.ultidyn("D", (1, 1))
    loop = U.feedback(ct.tf([0.5], [1.0, 1.0]) @ (1 + D), 1)
    assert U.lftdata(loop)[1].tolist() == [[1, 1]]
    r = robstab(loop)
    assert r.lower <= 3.0 and r.upper == pytest.approx(3.0, rel=1e-9)
    mu = mussv(loop, omega=[0.0, 1.0, 10.0])
    assert mu.peak_upper == pytest.approx(1 / 3, rel=1e-3)        # 0.5 / |j w + 1.5| at w = 0


def test_paper_lft_rebuilt_from_the_physics_matches_the_saved_plants():
    """Notebook 01's Eq. (15), written by hand, and the same model from ureal mass and moments:
    the same closed system for every Delta of the box (vertices and 20 random), to 1e-12."""
    for name in ("plant_2d", "plant_3d"):
        G = lft.load_plant(MODELS / "controllers" / f"{name}.npz")
        unc = G.uncertainty()
        model = lft.uncertain_model(G.M_nom, unc, G.x_eq[3:6] if name == "plant_3d" else None)
        assert U.lftdata(model)[1].tolist() == G.blk.tolist()
        assert lft.lft_agreement(G, model) < 1e-12
        # and the agreement test can fail: 41% mass instead of 40%
        wrong = lft.uncertain_model(G.M_nom, lft.Uncertainty(unc.m_nom, unc.I_nom, 0.41, unc.frac_I),
                                    G.x_eq[3:6] if name == "plant_3d" else None)
        assert lft.lft_agreement(G, wrong) > 1e-6


def test_arithmetic_is_exact_lft_algebra():
    a = U.ureal("a", 2.0, plusminus=1.0)
    b = U.ureal("b", -1.0, percentage=20)
    G = ct.tf([1.0], [1.0, 2.0])
    cases = {"a*b": (a * b, lambda x, y: x * y), "a-b": (a - b, lambda x, y: x - y),
             "a/b": (a / b, lambda x, y: x / y), "3a+1": (3 * a + 1, lambda x, y: 3 * x + 1),
             "a*a*b": (a * a * b, lambda x, y: x * x * y)}
    for av in (1.0, 2.5, 3.0):
        for bv in (-1.2, -0.8):
            for name, (expr, f) in cases.items():
                S = U.usubs(expr, **{k: v for k, v in (("a", av), ("b", bv)) if k in {t.name for t in expr.atoms}})
                assert float(np.asarray(S.D)[0, 0]) == pytest.approx(f(av, bv), rel=1e-12), name
            # feedback and connect give the same loop as the closed form a G / (1 + a G)
            fb = U.usubs(U.feedback(a * G, 1), a=av)
            cn = U.usubs(U.connect([a * G], [[1, -1]], inputs=[1], outputs=[1]), a=av)
            for S in (fb, cn):
                np.testing.assert_allclose(np.sort(S.poles().real), [-2 - av], rtol=1e-12)
    _, blk, atoms = U.lftdata(a * a * b)          # blocks in the order of first occurrence: b acts first
    assert {t.name: -int(r[0]) for t, r in zip(atoms, blk)} == {"a": 2, "b": 1}
    x = U.inv(U.inv(a + 3))
    assert float(np.asarray(U.usubs(x, a=1.5).D)[0, 0]) == pytest.approx(4.5, rel=1e-12)


def test_usample_stays_in_the_ranges_and_is_seeded():
    a = U.ureal("a", 2.0, range=(1.0, 3.0))
    D = U.ultidyn("D", (2, 2), bound=0.5)
    sys = a * np.eye(2) + D
    s1, s2 = U.usample(sys, 20, seed=3), U.usample(sys, 20, seed=3)
    for (S, v), (S2, v2) in zip(s1, s2):
        assert -1 <= v["a"] <= 1 and np.linalg.norm(v["D"], 2) <= 1 + 1e-12
        np.testing.assert_array_equal(np.asarray(S.D), np.asarray(S2.D))
        np.testing.assert_allclose(np.asarray(S.D), (2 + v["a"]) * np.eye(2) + 0.5 * v["D"], rtol=1e-12)


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="not symmetric about the nominal"):
        U.ureal("q", 1.0, range=(0.0, 3.0))
    with pytest.raises(ValueError, match="positive width"):
        U.ureal("q", 1.0, plusminus=0.0)
    with pytest.raises(ValueError, match="exactly one of"):
        U.ureal("q", 1.0)
    with pytest.raises(ValueError, match="both named 'q'"):
        U.lftdata(U.ureal("q", 1.0, plusminus=0.1) + U.ureal("q", 2.0, plusminus=0.1))
    _, loop = _mathworks_loop()
    with pytest.raises(ValueError, match="do not pass another blk"):
        robstab(loop, [[-3, 0]])
    with pytest.raises(ValueError, match="give the block structure"):
        mussv(ct.tf([1.0], [1.0, 1.0]))
    with pytest.raises(ValueError, match="not uncertain elements"):
        U.usubs(loop, q3=1.0)
    with pytest.raises(ValueError, match="carries its block structure"):
        dksyn(U.uss(ct.tf([1.0], [1.0, 1.0])), 1, 1, [[-1, 0]])


def test_the_layer_is_exported_and_the_readme_example_runs():
    """README's example, imported from dexlib.robust itself: k in [1, 3] puts the pole of
    1 + k / (s + 1) at -(1 + k), so the margin is exactly 3 (k = -1 at 3x the range)."""
    import control as ct

    from dexlib.robust import (  # noqa: F401
        append,
        block,
        connect,
        feedback,
        hstack,
        inv,
        parallel,
        robstab,
        series,
        state_space,
        ureal,
        vstack,
    )
    k = ureal("k", 2.0, percentage=50)
    r = robstab(feedback(k * ct.tf([1.0], [1.0, 1.0]), 1))
    assert r.certified and 0.99 * 3 <= r.lower <= 3.0 <= r.upper <= 3.0 * (1 + 1e-9)
