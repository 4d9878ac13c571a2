"""design and dk_fixed take their settings as a record (DesignOptions, DKFixedOptions) or as
its keywords, the same call either way."""
import pytest

from dexlib.model import lft
from dexlib.paths import MODELS
from dexlib.synthesis import design as dz
from dexlib.synthesis import plant as pl


class _Stop(Exception):
    pass


@pytest.fixture
def dksyn_calls(monkeypatch):
    """The keywords each dk_fixed passes to dksyn (which then stops the call)."""
    calls = []

    def fake(P, nmeas, ncon, blk, **kw):
        calls.append({k: v for k, v in kw.items() if k != "omega"})    # the grid is P's, every time
        raise _Stop
    monkeypatch.setattr(dz, "dksyn", fake)
    return calls


def _P():
    return pl.generalized_plant(lft.load_plant(MODELS / "controllers" / "plant_2d.npz"))


def test_dk_fixed_is_quiet_by_default_and_a_keyword_equals_the_record(dksyn_calls):
    P = _P()
    blk = [[-1, 0], [-1, 0], [-1, 0]]
    for call in (lambda: dz.dk_fixed(P, blk),
                 lambda: dz.dk_fixed(P, blk, fit_order=3, verbose=True),
                 lambda: dz.dk_fixed(P, blk, options=dz.DKFixedOptions(fit_order=3, verbose=True)),
                 lambda: dz.dk_fixed(P, blk, options=dz.DKFixedOptions(fit_order=3), verbose=True)):
        with pytest.raises(_Stop):
            call()
    first, *same = dksyn_calls
    assert (first["fit_order"], first["max_iter"], first["progress"], first["verbose"]) == (2, 4, False, False)
    assert same[0] == same[1] == same[2]
    assert (same[0]["fit_order"], same[0]["progress"], same[0]["verbose"]) == (3, False, True)


def test_design_hands_dk_fixed_its_iteration_settings():
    o = dz.DesignOptions(fit_order=3, max_iter=2, progress=False)
    assert o.iteration == dz.DKFixedOptions(fit_order=3, max_iter=2, progress=False, verbose=True)


def test_a_setting_dk_fixed_does_not_have_is_refused(dksyn_calls):
    with pytest.raises(TypeError, match=r"dk_fixed\(\) got an unexpected keyword argument 'order'"):
        dz.dk_fixed(_P(), [[-1, 0]], order=10)
    assert dksyn_calls == []


def test_design_refuses_a_misspelt_setting_before_any_work(dksyn_calls):
    with pytest.raises(TypeError, match=r"design\(\) got an unexpected keyword argument 'ordr'"):
        dz.design(None, ordr=13)
    with pytest.raises(TypeError, match="options must be a DesignOptions"):
        dz.design(None, options={"order": 13})
    with pytest.raises(TypeError):
        dz.design(None, None)                  # the old positional order: refused, not read as options
    assert dksyn_calls == []


def test_design_without_fl_carries_the_records_weights(monkeypatch):
    seen = {}
    monkeypatch.setattr(dz, "plant_without_fl", lambda plant: "converted")
    monkeypatch.setattr(dz, "weights_without_fl", lambda plant, w: ("converted", w))
    monkeypatch.setattr(dz, "design", lambda plant, options: seen.update(plant=plant, options=options))
    dz.design_without_fl("plant", options=dz.DesignOptions(weights={"W": 1}, order=13))
    assert seen["options"].weights == ("converted", {"W": 1}) and seen["options"].order == 13
    dz.design_without_fl("plant", weights={"W": 2})
    assert seen["options"].weights == ("converted", {"W": 2})
