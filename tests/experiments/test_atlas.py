"""The atlas's sweep: the same rows on a Dask cluster as in one process, resumption after a
kill, errors recorded, and the boxes."""
import numpy as np
import pandas as pd
import pytest

from dexlib import sim
from dexlib.experiments import atlas


def _grid():
    return sim.grid(sim.Scenario(duration=0.1), {"mass_scale": [0.8, 1.2], "moi_scale": [1.0, 1.5]})


def test_dask_cluster_gives_the_serial_rows_bit_for_bit(tmp_path):
    distributed = pytest.importorskip("distributed")
    scs = _grid()
    serial = atlas.sweep(scs, "t", store=tmp_path / "serial", workers=1, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=50) as lc, distributed.Client(lc) as client:
        dist = atlas.sweep(scs, "t", store=tmp_path / "dask", client=client, progress=False)
    assert list(serial["run_id"]) == [s.run_id for s in scs]
    assert (serial["status"] == "ok").all()
    pd.testing.assert_frame_equal(serial, dist, check_exact=True)
    # compacted: one file, no parts left
    assert (tmp_path / "dask" / "t.parquet").exists() and not list((tmp_path / "dask" / "parts").glob("*"))


def test_killed_sweep_resumes_with_only_the_missing_runs(tmp_path, monkeypatch):
    scs = _grid()
    calls = []
    real = atlas.summary_row

    def dying(sc):
        if len(calls) == 2:
            raise KeyboardInterrupt       # the sweep is killed during its third run
        calls.append(sc.run_id)
        return real(sc)
    monkeypatch.setattr(atlas, "summary_row", dying)
    with pytest.raises(KeyboardInterrupt):
        atlas.sweep(scs, "t", store=tmp_path, workers=1, progress=False)
    assert len(atlas.load(tmp_path)) == 2                 # what was computed is kept
    calls.clear()
    monkeypatch.setattr(atlas, "summary_row", lambda sc: (calls.append(sc.run_id), real(sc))[1])
    rows = atlas.sweep(scs, "t", store=tmp_path, workers=1, progress=False)
    assert calls == [s.run_id for s in scs[2:]]
    assert list(rows["run_id"]) == [s.run_id for s in scs]
    calls.clear()
    atlas.sweep(scs, "t", store=tmp_path, workers=1, progress=False)
    assert calls == []


def test_a_run_that_raises_is_recorded_with_its_error(tmp_path):
    far = sim.Scenario(duration=0.1, goal=(0.30, 0.0, 0.0), ramp=1.0)     # out of the fingers' reach
    rows = atlas.sweep([far] + _grid()[:1], "t", store=tmp_path, workers=1, progress=False)
    assert list(rows["status"]) == ["error", "ok"]
    assert "out of the hand's reach" in rows["error"].iloc[0]
    assert atlas.load(tmp_path).set_index("run_id").loc[far.run_id, "status"] == "error"


def test_boxes_and_shares():
    assert atlas.certified_box(1.0) == pytest.approx(atlas.DESIGN_BOX)
    m0, m1, i0, i1 = atlas.certified_box(1.62)
    assert (m0, m1, i0, i1) == pytest.approx((1 - 0.648, 1 + 0.648, 1 - 0.81, 1 + 0.81))
    rows = pd.DataFrame({"controller": ["dual_stage"] * 3, "mass_scale": [1.0, 1.3, 1.5], "moi_scale": [1.0] * 3,
                         "status": ["ok", "ok", "ok"], "settling_time_s": [0.5, np.inf, 0.7]})
    t = atlas.share_table(rows, margin=1.62)
    # the design box holds m 1.0 and 1.3 (one settles); the certified box all three (two settle)
    assert t.loc["dual_stage", "design box: settled"] == pytest.approx(0.5)
    assert t.loc["dual_stage", "design box: runs"] == 2
    assert t.loc["dual_stage", "certified box (1.62x): settled"] == pytest.approx(2 / 3)


def test_retried_error_replaces_the_stored_row(tmp_path, monkeypatch):
    scs = _grid()[:2]
    real = atlas.summary_row
    monkeypatch.setattr(atlas, "summary_row", lambda sc: {**sim.scenario_columns(sc), "status": "error", "error": "boom"})
    atlas.sweep(scs, "t", store=tmp_path, workers=1, progress=False)
    monkeypatch.setattr(atlas, "summary_row", real)
    rows = atlas.sweep(scs, "t", store=tmp_path, workers=1, progress=False, retry_errors=True)
    assert list(rows["status"]) == ["ok", "ok"]
    assert list(atlas.load(tmp_path)["status"]) == ["ok", "ok"]
