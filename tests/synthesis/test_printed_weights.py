"""D-K on the weights as printed: read from the designs table, or computed when it is missing."""
import pandas as pd
import pytest

from dexlib.io import artifacts
from dexlib.model import lft
from dexlib.paths import DATA, MODELS
from dexlib.synthesis import design as dz
from dexlib.synthesis import plant as pl

CTRL = MODELS / "controllers"


def test_the_printed_weights_read_the_designs_table_row(monkeypatch):
    monkeypatch.delenv("DEXROBUST_FULL", raising=False)
    got = dz.printed_weights(None, CTRL / "K_2d_printed.npz")
    row = pd.read_csv(DATA / "designs_2d.csv").set_index("design").loc[dz.PRINTED_ROW]
    assert (got.rp_mu, got.margin_lower) == (row["rp_mu"], row["margin_lower"])
    assert got.design is None and got.note == ""
    # pinned at the floor no controller can get below (notebook 03): the recorded mu is that floor
    floor = dz.nominal_floor(pl.generalized_plant(lft.load_plant(CTRL / "plant_2d.npz")))
    assert got.rp_mu == pytest.approx(floor, rel=1e-3)


class _Computed(Exception):
    pass


def test_a_missing_table_is_computed_with_the_weights_unnormalized(monkeypatch, tmp_path):
    monkeypatch.delenv("DEXROBUST_FULL", raising=False)
    monkeypatch.setattr(dz, "DATA", tmp_path)
    monkeypatch.setattr(artifacts, "DATA", tmp_path)
    seen = {}

    def fake_design(plant, **kw):
        seen.update(kw)
        raise _Computed

    monkeypatch.setattr(dz, "design", fake_design)
    with pytest.raises(_Computed):
        dz.printed_weights(None, tmp_path / "K.npz")
    assert seen["normalize"] is False and seen["order"] is None
    assert not (tmp_path / "K.npz").exists()
