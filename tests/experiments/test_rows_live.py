"""The comparison's rows follow the registry: a controller registered after import is in every
table, not lost to a snapshot taken when the module was imported."""
import numpy as np
import pandas as pd

from dexlib.control import registry
from dexlib.experiments import comparison as cmp


def _grid(rows):
    """A synthetic summary table: every row on two cases, one of them failed."""
    out = []
    for k in rows:
        for m, st in ((0.8, "ok"), (1.2, "dropped")):
            out.append(dict(row=k, mass_scale=m, moi_scale=1.5, status=st,
                            settling_time_s=0.9 if st == "ok" else np.nan, duration_s=6.0))
    return pd.DataFrame(out)


def _factory(b):
    raise AssertionError("never built: the tables read summaries only")


def test_a_controller_registered_late_is_in_every_table():
    before = tuple(cmp.ROWS)
    with registry.temporary("late_paper_row", _factory, family="dual_stage", label="late row"):
        assert "late_paper_row" in cmp.ROWS and cmp.ROWS["late_paper_row"] == ("late row", "")
        assert cmp.FAMILY["late_paper_row"] == "dual_stage"
        g = _grid(["dual_stage", "late_paper_row"])
        assert list(cmp.robustness_table(g).index) == ["dual_stage", "late_paper_row"]
        counts = cmp.robustness_counts(g)
        assert counts.loc["late_paper_row"].tolist() == [1, 1, 2]
    assert tuple(cmp.ROWS) == before        # and gone once unregistered


def test_a_controller_outside_the_paper_is_kept_after_the_paper_rows():
    with registry.temporary("late_extra", _factory, family="dual_stage", label="extra", paper=False):
        assert "late_extra" not in cmp.ROWS
        g = _grid(["late_extra", "mic", "dual_stage"])
        assert list(cmp.robustness_table(g).index) == ["dual_stage", "mic", "late_extra"]
        assert list(cmp.robustness_counts(g).index) == ["dual_stage", "mic", "late_extra"]
