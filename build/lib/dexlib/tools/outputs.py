"""Damage check before ``make figures``: ``python -m dexlib.tools.outputs``.

Make decides by time stamps alone, so an output that a killed run left empty or truncated
(written before writes were atomic, or by hand) would count as done for good, and a
truncated notebook would stop the pipeline with ``NotJSONError``.  This check opens every
output the pipeline makes:

- a notebook that does not parse is restored from git (HEAD) and so runs again;
- any other damaged output is deleted, and the stamps (``figures/data/.done-NN``) of the
  notebooks that name it are removed, so that ``make`` rebuilds it.
"""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import scipy.io

from dexlib.io.atomic import atomic_write
from dexlib.paths import ROOT

#: (folder, patterns) of what the pipeline writes.
OUTPUTS = (("notebooks", ("*.ipynb",)), ("figures", ("*.png", "*.pdf", "*.gif")),
           ("figures/data", ("*.csv",)), ("figures/data/runs", ("*.csv",)),
           ("figures/data/atlas", ("*.parquet",)), ("figures/data/atlas/parts", ("*.parquet",)),
           ("models/controllers", ("*.npz", "*.mat")), (".", ("REPRODUCTION.md",)))


def readable(path: Path) -> bool:
    """Whether ``path`` is a whole file of its kind (parsed, not just present)."""
    try:
        if path.stat().st_size == 0:
            return False
        suf = path.suffix
        if suf == ".ipynb":
            import nbformat  # optional: the notebooks extra
            nbformat.read(path, as_version=4)
        elif suf in (".png", ".gif"):
            from PIL import Image  # optional: only the image check needs Pillow
            with Image.open(path) as im:
                im.verify()
        elif suf == ".pdf":
            data = path.read_bytes()
            return data.startswith(b"%PDF") and b"%%EOF" in data[-1024:]
        elif suf == ".csv":
            pd.read_csv(path)
        elif suf == ".parquet":
            pd.read_parquet(path)
        elif suf == ".npz":
            with np.load(path) as f:
                for k in f.files:
                    f[k]
        elif suf == ".mat":
            scipy.io.loadmat(path)
        elif suf == ".md":
            path.read_text()
        return True
    except Exception:  # noqa: BLE001 - any failure to parse is damage
        return False


def _source(nb: Path) -> str:
    """The code and text of a notebook's cells ('' when it does not parse)."""
    try:
        return "\n".join("".join(c.get("source", "")) for c in json.loads(nb.read_text())["cells"])
    except Exception:  # noqa: BLE001 - a damaged notebook names nothing; it is restored first
        return ""


def _names(source: str, stem: str) -> bool:
    """Whether a notebook's source names an output by its stem, as a string literal or a file
    name (a bare word such as 'bench' in prose does not count)."""
    return any(f"{q}{stem}{e}" in source for q in ('"', "'", "/") for e in ('"', "'", "."))


def _restore_from_git(path: Path, root: Path) -> bool:
    rel = path.relative_to(root).as_posix()
    out = subprocess.run(["git", "-C", str(root), "show", f"HEAD:{rel}"], capture_output=True)
    if out.returncode != 0:
        return False
    atomic_write(path, lambda p: p.write_bytes(out.stdout))
    return readable(path)


def check(root: Path = ROOT, verbose: bool = True) -> list[str]:
    """Repair what can be repaired and mark for rebuilding what cannot; the actions taken."""
    actions = []
    notebooks = sorted((root / "notebooks").glob("*.ipynb"))
    for folder, patterns in OUTPUTS:
        for pat in patterns:
            for path in sorted((root / folder).glob(pat)):
                if path.name.startswith("."):
                    if ".tmp" in path.name:     # left by a killed atomic write: never an output
                        path.unlink()
                        actions.append(f"{path.relative_to(root)}: temporary of a killed write, deleted")
                    continue
                if readable(path):
                    continue
                if path.suffix == ".ipynb":
                    ok = _restore_from_git(path, root)
                    actions.append(f"{path.relative_to(root)}: damaged, "
                                   + ("restored from git" if ok else "NOT restorable from git"))
                    continue
                path.unlink()
                # the PNG and PDF of a figure go together: a make rule may name only one of them
                if path.suffix in (".png", ".pdf"):
                    for twin in (path.with_suffix(".png"), path.with_suffix(".pdf")):
                        twin.unlink(missing_ok=True)
                named = [nb for nb in notebooks if _names(_source(nb), path.stem)]
                if not named and path.parent.name == "runs":
                    # run files are named by Scenario.run_id in code, not in the notebooks
                    named = [nb for nb in notebooks if nb.name[:2] in ("04", "05")]
                if not named and "atlas" in path.parts:
                    # the atlas's sweep: `make atlas` computes the deleted runs again
                    named = [nb for nb in notebooks if nb.name[:2] == "06"]
                for nb in named:
                    (root / "figures" / "data" / f".done-{nb.name[:2]}").unlink(missing_ok=True)
                actions.append(f"{path.relative_to(root)}: damaged, deleted; rebuilt by "
                               + (", ".join(nb.name for nb in named) if named else "its make rule"))
    if verbose:
        for a in actions:
            print(a)
    return actions


if __name__ == "__main__":
    sys.exit(0 if all("NOT" not in a for a in check()) else 1)
