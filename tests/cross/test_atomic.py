"""Issue 16: every file is written atomically, and ``make figures`` notices a damaged output."""
import json
import subprocess

import matplotlib
import numpy as np
import pandas as pd
import pytest

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from dexlib.io.atomic import atomic_write  # noqa: E402
from dexlib.tools import outputs  # noqa: E402


class Killed(RuntimeError):
    pass


def _half_then_die(p):
    p.write_bytes(b"\x89PNG\r\n half a file")
    raise Killed


def test_a_write_killed_half_way_leaves_the_old_file(tmp_path):
    target = tmp_path / "fig.png"
    target.write_bytes(b"old contents")
    with pytest.raises(Killed):
        atomic_write(target, _half_then_die)
    assert target.read_bytes() == b"old contents"
    assert [p.name for p in tmp_path.iterdir()] == ["fig.png"]     # no temporary left behind


def test_figures_save_is_atomic(tmp_path, monkeypatch):
    """figures.save: a savefig that dies half-way leaves both old files whole."""
    from dexlib import figures
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    figures.save(fig, "x", tmp_path)
    old = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    assert set(old) == {"x.png", "x.pdf"}
    real = fig.savefig

    def dying(path, **kw):
        real(path, **kw)
        with open(path, "r+b") as f:
            f.truncate(10)
        raise Killed
    monkeypatch.setattr(fig, "savefig", dying)
    with pytest.raises(Killed):
        figures.save(fig, "x", tmp_path)
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == old
    plt.close(fig)


def test_run_csv_and_controller_files_are_atomic(tmp_path, monkeypatch):
    import control as ct

    from dexlib import sim
    from dexlib.robust import save_controller
    r = sim.Run(sim.Scenario(), pd.DataFrame({"t": [0.0, 0.002]}), "ok")
    path = sim.save_run(r, tmp_path)
    before = path.read_bytes()
    monkeypatch.setattr(pd.DataFrame, "to_csv", lambda self, p, **k: (open(p, "w").write("t\n0"), _die())[0])
    with pytest.raises(Killed):
        sim.save_run(r, tmp_path)
    assert path.read_bytes() == before
    K = ct.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]])
    P = ct.ss([[-1.0]], [[1.0, 1.0, 1.0]], [[1.0], [1.0], [1.0]], np.zeros((3, 3)))
    sizes = dict(nw=1, nd=1, nu=1, nz=1, ne=1, ny=1)
    save_controller(tmp_path / "K.npz", K, P, sizes, [[-1, 0]], (1.0, 1.0))
    npz = (tmp_path / "K.npz").read_bytes()
    monkeypatch.setattr(np, "savez", lambda p, **k: (open(p, "wb").write(b"PK"), _die()))
    with pytest.raises(Killed):
        save_controller(tmp_path / "K.npz", K, P, sizes, [[-1, 0]], (1.0, 1.0))
    assert (tmp_path / "K.npz").read_bytes() == npz


def _die():
    raise Killed


def test_damage_check_repairs_and_marks_for_rebuild(tmp_path):
    """A truncated notebook is restored from git; an empty PNG, a truncated PDF and a broken
    CSV are deleted and the stamp of the notebook that writes them removed."""
    root = tmp_path / "repo"
    for d in ("notebooks", "figures/data/runs", "models/controllers"):
        (root / d).mkdir(parents=True)
    nb = {"cells": [{"cell_type": "code", "id": "c1", "source": "figures.save(fig, 'fig99_x')", "metadata": {},
                     "outputs": [], "execution_count": None}],
          "metadata": {}, "nbformat": 4, "nbformat_minor": 5}
    (root / "notebooks" / "07_x.ipynb").write_text(json.dumps(nb))
    git = lambda *a: subprocess.run(["git", "-C", str(root), *a], check=True, capture_output=True)  # noqa: E731
    git("init", "-q")
    git("-c", "user.email=a@b", "-c", "user.name=t", "add", ".")
    git("-c", "user.email=a@b", "-c", "user.name=t", "commit", "-qm", "x")
    good = (root / "notebooks" / "07_x.ipynb").read_bytes()
    (root / "notebooks" / "07_x.ipynb").write_bytes(good[:20])          # truncated
    (root / "figures" / "fig99_x.png").write_bytes(b"")                 # empty
    (root / "figures" / "fig99_x.pdf").write_bytes(b"%PDF-1.4 trunc")   # truncated
    (root / "figures" / "data" / "ok.csv").write_text("a,b\n1,2\n")
    (root / "figures" / "data" / ".done-07").write_text("")
    acts = outputs.check(root, verbose=False)
    assert (root / "notebooks" / "07_x.ipynb").read_bytes() == good
    assert not (root / "figures" / "fig99_x.png").exists()
    assert not (root / "figures" / "fig99_x.pdf").exists()
    assert not (root / "figures" / "data" / ".done-07").exists()
    assert (root / "figures" / "data" / "ok.csv").exists()
    assert len(acts) == 2     # the PDF went with its PNG
    assert outputs.check(root, verbose=False) == []      # nothing left to repair


def test_every_committed_output_is_readable():
    """The outputs in the repository parse (the check reports nothing to do)."""
    from dexlib.paths import ROOT
    bad = [p for folder, pats in outputs.OUTPUTS for pat in pats for p in (ROOT / folder).glob(pat)
           if not outputs.readable(p)]
    assert bad == []


def test_atomic_files_get_ordinary_permissions(tmp_path):
    """mkstemp's 0600 must not leak into the outputs: a new file gets what open() would give."""
    import os
    umask = os.umask(0)
    os.umask(umask)
    p = atomic_write(tmp_path / "a.csv", lambda t: t.write_text("a\n1\n"))
    assert p.stat().st_mode & 0o777 == 0o666 & ~umask


def test_a_writer_that_renames_its_output_is_caught(tmp_path):
    """np.savez adds .npz to a name without it: the target must not become an empty file."""
    with pytest.raises(FileNotFoundError, match="wrote nothing"):
        atomic_write(tmp_path / "K", lambda t: np.savez(t, a=np.zeros(2)))
    assert not (tmp_path / "K").exists()


def test_damage_check_deletes_temporaries_of_killed_writes(tmp_path):
    root = tmp_path / "repo"
    (root / "notebooks").mkdir(parents=True)
    (root / "figures" / "data").mkdir(parents=True)
    (root / "notebooks" / ".03_x.abcd.tmp.ipynb").write_text("{trunc")
    acts = outputs.check(root, verbose=False)
    assert acts and not (root / "notebooks" / ".03_x.abcd.tmp.ipynb").exists()
