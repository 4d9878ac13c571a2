"""design and dk_fixed take their settings as one DesignOptions record or as its keywords."""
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
                 lambda: dz.dk_fixed(P, blk, dz.QUIET, fit_order=3, verbose=True),
                 lambda: dz.dk_fixed(P, blk, dz.DesignOptions(fit_order=3, progress=False))):
        with pytest.raises(_Stop):
            call()
    first, kw, rec, explicit = dksyn_calls
    assert (first["fit_order"], first["max_iter"], first["progress"], first["verbose"]) == (2, 4, False, False)
    assert kw == rec and (kw["fit_order"], kw["progress"], kw["verbose"]) == (3, False, True)
    assert explicit == kw                      # a record given whole keeps its own verbose (True)


def test_design_refuses_a_misspelt_setting_before_any_work(dksyn_calls):
    with pytest.raises(TypeError, match=r"design\(\) got an unexpected keyword argument 'ordr'"):
        dz.design(None, ordr=13)
    with pytest.raises(TypeError, match="options must be a DesignOptions"):
        dz.design(None, {"order": 13})
    assert dksyn_calls == []
