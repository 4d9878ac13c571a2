"""Library calls write only where they are told: by default under ``$DEXROBUST_DATA``, else
the user's cache, never into the checkout."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
import platformdirs  # noqa: E402

from dexlib import figures, paths, sim  # noqa: E402
from dexlib.io import artifacts  # noqa: E402


def test_writers_default_to_the_output_folder(tmp_path, monkeypatch):
    monkeypatch.setenv(paths.OUTPUT_ENV, str(tmp_path))
    assert artifacts.save_data(pd.DataFrame({"a": [1]}), "t") == tmp_path / "data" / "t.csv"
    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot([0, 1], [0, 1])
    assert figures.save(fig, "f") == tmp_path / "f.png" and (tmp_path / "f.pdf").exists()
    plt.close(fig)
    r = sim.Run(sim.Scenario(duration=0.01), pd.DataFrame({"t": [0.0]}), "ok")
    assert sim.save_run(r) == tmp_path / "data" / "runs" / f"{r.scenario.run_id}.csv"


def test_without_the_variable_the_user_cache_not_the_checkout(tmp_path, monkeypatch):
    monkeypatch.delenv(paths.OUTPUT_ENV, raising=False)
    monkeypatch.setattr(platformdirs, "user_cache_dir", lambda name: str(tmp_path / name))
    out = artifacts.save_data(pd.DataFrame({"a": [1]}), "t")
    assert out == tmp_path / "dexrobust" / "data" / "t.csv"
    assert not out.resolve().is_relative_to(paths.ROOT)
