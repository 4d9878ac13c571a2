"""The settings records of dksyn, DKIteration.synthesize and rp_table: a keyword override and
the equivalent record give the same result, a misspelt keyword fails by name before any work,
and the records check their values with dksyn's messages.  The D-step's fit (fit_dscales)
takes the channels and the DScaleFit strategy as d_step passes them."""
import numpy as np
import pytest
from same_result import assert_same

from dexlib.robust import dk
from dexlib.robust.dk import (
    Channels,
    DKIteration,
    DKRunOptions,
    DksynOptions,
    DScaleFit,
    RpTableOptions,
    dksyn,
    fit_dscales,
    rp_table,
)
from dexlib.robust.examples import distillation_column
from dexlib.robust.hinf import hinfsyn
from dexlib.robust.lti import lft_lower
from dexlib.robust.mu import freqresp, mussv

BLK = [[1, 0], [1, 0]]


def test_dksyn_keywords_and_the_options_record_are_the_same_call():
    """The first K-step only (max_iter=0), as keywords, as a record, and as a record with a
    keyword on top (the keyword wins)."""
    P = distillation_column()
    kw = dksyn(P, 2, 2, BLK, max_iter=0, progress=False, verbose=False)
    rec = dksyn(P, 2, 2, BLK, options=DksynOptions(max_iter=0, progress=False, verbose=False))
    over = dksyn(P, 2, 2, BLK, options=DksynOptions(max_iter=5, progress=False), max_iter=0, verbose=False)
    assert_same(kw, rec)
    assert_same(kw, over)


def test_rp_table_keywords_and_the_options_record_are_the_same_call():
    P = distillation_column()
    K = {"H-infinity": hinfsyn(P, 2, 2).K}
    om = np.logspace(-2, 1, 7)
    a = rp_table(P, K, 2, 2, BLK, omega=om)
    b = rp_table(P, K, 2, 2, BLK, options=RpTableOptions(omega=om))
    assert a.equals(b)


@pytest.mark.parametrize("call, name", [
    (lambda P: dksyn(P, 2, 2, BLK, max_iters=1), "dksyn() got an unexpected keyword argument 'max_iters'"),
    (lambda P: dksyn(P, 2, 2, BLK, progres=False), "dksyn() got an unexpected keyword argument 'progres'"),
    (lambda P: DKIteration().synthesize(P, 2, 2, BLK, verbos=False),
     "DKIteration.synthesize() got an unexpected keyword argument 'verbos'"),
    (lambda P: DKIteration().synthesize(P, 2, 2, BLK, max_iter=1),
     "DKIteration.synthesize() got an unexpected keyword argument 'max_iter'"),
    (lambda P: rp_table(P, {}, 2, 2, BLK, certfy=True), "rp_table() got an unexpected keyword argument 'certfy'"),
])
def test_a_misspelt_keyword_fails_by_name(call, name):
    with pytest.raises(TypeError) as e:
        call(distillation_column())
    assert str(e.value).startswith(name)


def test_an_options_record_of_another_type_fails():
    with pytest.raises(TypeError, match="dksyn: options must be a DksynOptions, got RpTableOptions"):
        dksyn(distillation_column(), 2, 2, BLK, options=RpTableOptions())


@pytest.mark.parametrize("kw, message", [
    (dict(max_iter=-1), "dksyn: max_iter must be an integer >= 0, got -1"),
    (dict(fit_order=1.5), "dksyn: fit_order must be an integer >= 0, got 1.5"),
    (dict(window=0), "dksyn: window must be an integer >= 1, got 0"),
    (dict(g_order=True), "dksyn: g_order must be an integer >= 0, got True"),
    (dict(tol=np.nan), "dksyn: tol must be a non-negative number, got nan"),
    (dict(d_fit="chebyshev"), "dksyn: d_fit must be one of ('lsq', 'magfit'), got 'chebyshev'"),
])
def test_the_record_checks_its_settings_with_dksyns_messages(kw, message):
    with pytest.raises(ValueError) as e:
        DksynOptions(**kw)
    assert str(e.value) == message
    with pytest.raises(ValueError) as e:          # the same through a keyword, before any work
        dksyn(None, 2, 2, BLK, **kw)
    assert str(e.value) == message


def test_from_settings_builds_the_strategies_of_the_record():
    it = DKIteration.from_settings(DksynOptions(max_iter=4, fit_order=3, fit_tol=0.05, g_order=1, lower=True))
    assert it.stopping == dk.Plateau(4, 0.005, 3) and it.structured_singular_value.lower
    assert it.d_scale_fit == DScaleFit(3, True, 0.05, "lsq", exact_jac=True, check=True, g_order=1)
    assert it.gain_search and it == DKIteration(stopping=dk.Plateau(max_iter=4), d_scale_fit=it.d_scale_fit,
                                                structured_singular_value=dk.MuStep(lower=True))
    saved = DKIteration.from_settings(DksynOptions(verify=False))
    assert not (saved.gain_search or saved.d_scale_fit.exact_jac or saved.d_scale_fit.check
                or saved.controller_synthesis.verify)
    assert not DKIteration.from_settings(DksynOptions(mixed=True)).gain_search
    assert DKIteration.from_settings() == DKIteration.from_settings(DksynOptions())
    assert DKIteration.from_settings(max_iter=4, lower=True) == DKIteration.from_settings(
        DksynOptions(max_iter=4, lower=True))
    with pytest.raises(TypeError, match="unexpected keyword argument 'max_iters'"):
        DKIteration.from_settings(max_iters=4)
    assert DksynOptions(perf_block=True, verbose=False).run == DKRunOptions(True, True, False)


def test_fit_dscales_takes_the_channels_and_the_fit_strategy():
    """The fixed-order fits of the column's first closed loop: one per uncertainty block, of
    the order the strategy names; the defaults are DScaleFit()'s."""
    P = distillation_column()
    ch = Channels.of(P, BLK, 2, 2)
    CL = lft_lower(P, hinfsyn(P, 2, 2).K, 2, 2)
    om = np.logspace(-2, 2, 21)
    mu = mussv(CL, dk.analysis_blk(ch.unc, ch.nd, ch.ne), om, refine=False, lower=False)
    H = freqresp(CL, om)
    fits, orders = fit_dscales(om, mu.dscales, mu.upper, H, ch, DScaleFit(order=1, auto_order=False))
    assert orders == [1, 1] and [f.nstates for f in fits] == [1, 1]
    auto = fit_dscales(om, mu.dscales, mu.upper, H, ch)
    same = fit_dscales(om, mu.dscales, mu.upper, H, ch, DScaleFit())
    assert auto[1] == same[1] and all(o <= 5 for o in auto[1])
