"""The one runner and the one row schema: the comparison's run sets and the atlas's sweep
give the same row for the same scenario, wherever the runs execute, and a CSV store resumes."""
import numpy as np
import pandas as pd
import pytest

from dexlib import sim
from dexlib.experiments import atlas, comparison
from dexlib.experiments.runner import CsvStore, Execution, MemoryStore, execute, run_scenarios


def _square(x):
    return x * x


def _scenarios():
    hold = sim.Scenario(duration=0.8, goal=sim.Scenario().start, wrench=(0.5, 0.1, 0.0, -1.0, 0.02))
    return sim.grid(sim.Scenario(duration=0.1), {"mass_scale": [0.8, 1.2]}) + [hold]


def test_execute_yields_every_index_once_serial_and_pooled():
    items = list(range(7))
    for how in (Execution(progress=False), Execution(workers=2, progress=False)):
        got = dict(execute(_square, items, how))
        assert got == {i: i * i for i in items}


def test_the_comparison_and_the_atlas_give_one_row_schema(tmp_path):
    """Same scenario, same row: run_many (comparison) and sweep (atlas, Parquet) agree column by
    column and value by value, for steps and for a hold under a wrench."""
    scs = _scenarios()
    a = comparison.run_many(scs, save_runs=False, progress=False)
    b = atlas.sweep(scs, "t", store=tmp_path, workers=1, progress=False)
    assert list(a.columns) == list(b.columns)
    assert list(a.columns[:4]) == ["run_id", "row", "controller", "model"]
    pd.testing.assert_frame_equal(a, b, check_exact=True, check_dtype=False)
    hold = a.iloc[-1]
    assert hold["disturbance"] == "pulse" and np.isfinite(hold["peak_dev_y"])
    assert np.isnan(hold["settling_time_s"])           # a hold has no step to settle


def test_csv_store_reuses_its_rows_and_writes_only_when_it_changes(tmp_path, monkeypatch):
    scs = _scenarios()[:2]
    path = tmp_path / "t.csv"
    first = comparison.run_many(scs, save_runs=False, progress=False, cache=path, rerun=False)
    stamp = path.stat().st_mtime_ns
    ran = []
    monkeypatch.setattr(sim, "run", lambda sc: ran.append(sc) or pytest.fail("ran a stored scenario"))
    again = comparison.run_many(scs, save_runs=False, progress=False, cache=path, rerun=False)
    assert ran == [] and path.stat().st_mtime_ns == stamp
    pd.testing.assert_frame_equal(pd.read_csv(path), again, check_dtype=False)   # what the CSV holds
    num = first.select_dtypes("number").columns
    pd.testing.assert_frame_equal(first[num], again[num], check_exact=True, check_dtype=False)
    assert set(CsvStore(path, reuse=True).held()) == {s.run_id for s in scs}
    assert CsvStore(path, reuse=False).held() == set()


def test_a_duplicate_run_id_runs_once_and_keeps_its_place():
    calls = []

    def task(sc):
        calls.append(sc.run_id)
        return {"run_id": sc.run_id, "status": "ok"}
    a, b = _scenarios()[:2]
    out = run_scenarios([a, b, a], task, MemoryStore(), Execution(progress=False))
    assert calls == [a.run_id, b.run_id]
    assert list(out["run_id"]) == [a.run_id, b.run_id, a.run_id]


def test_options_records_and_keywords_are_one_call(tmp_path):
    """``run_many(scs, options=RunManyOptions(...))`` and ``sweep(scs, ..., options=SweepOptions(...))`` are
    the keyword calls above; a misspelt keyword fails by name before anything runs."""
    scs = _scenarios()[:1]
    by_kw = comparison.run_many(scs, save_runs=False, progress=False)
    by_rec = comparison.run_many(scs, options=comparison.RunManyOptions(save_runs=False, progress=False))
    pd.testing.assert_frame_equal(by_kw, by_rec, check_exact=True)
    rec = atlas.sweep(scs, "t", tmp_path / "a", options=atlas.SweepOptions(workers=1, progress=False))
    pd.testing.assert_frame_equal(by_kw, rec, check_exact=True, check_dtype=False)
    with pytest.raises(TypeError, match="run_many\\(\\) got an unexpected keyword argument 'save_run'"):
        comparison.run_many(scs, save_run=False)
    with pytest.raises(TypeError, match="sweep\\(\\) got an unexpected keyword argument 'worker'"):
        atlas.sweep(scs, "t", tmp_path / "b", worker=1)
    assert not (tmp_path / "b").exists()
