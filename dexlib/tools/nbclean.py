"""Make an executed notebook reproducible: ``python -m dexlib.tools.nbclean NB.ipynb ...``.

Progress bars (tqdm's ipywidgets) are stored as widget views whose model ids are random on
every run and whose text carries wall times; they say nothing once the run is over.  This
removes those outputs and the notebook's widget state, and joins the stream outputs that a
kernel split by timing, so that rerunning a notebook without a
change in its inputs leaves the file byte-identical.  Everything else is left as it is.

``python -m dexlib.tools.nbclean --execute NB.ipynb ...`` runs each notebook first and writes it
atomically (what ``make figures`` uses).
"""
from __future__ import annotations

import sys
from pathlib import Path

import nbformat

from dexlib.io.atomic import atomic_write

WIDGET = "application/vnd.jupyter.widget-view+json"


def _coalesced(outputs) -> list:
    """``outputs`` with each run of consecutive stream outputs to one stream joined into one:
    where the kernel flushes a cell's printing depends on timing, not on what it printed."""
    merged = []
    for o in outputs:
        prev = merged[-1] if merged else None
        if (o.get("output_type") == "stream" and prev is not None
                and prev.get("output_type") == "stream" and prev.get("name") == o.get("name")):
            prev["text"] = "".join(prev["text"]) + "".join(o["text"])
        else:
            merged.append(o)
    return merged


def clean(nb) -> bool:
    """Strip widget views and widget state from ``nb`` in place and join split stream outputs;
    True when something changed."""
    changed = nb.metadata.pop("widgets", None) is not None
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        keep = _coalesced([o for o in cell.outputs if WIDGET not in o.get("data", {})])
        if len(keep) != len(cell.outputs):
            cell.outputs = keep
            changed = True
    return changed


def execute(path, timeout: int = 1200) -> None:
    """Run a notebook top to bottom in its own folder, clean it (:func:`clean`), and write it
    back atomically: a run that fails or is killed leaves the committed notebook as it was."""

    from nbconvert.preprocessors import ExecutePreprocessor  # optional: the notebooks extra
    path = Path(path)
    nb = nbformat.read(path, as_version=4)
    ExecutePreprocessor(timeout=timeout, record_timing=False).preprocess(
        nb, {"metadata": {"path": str(path.parent)}})
    clean(nb)
    atomic_write(path, lambda p: nbformat.write(nb, p))


def main(paths) -> None:
    if paths and paths[0] == "--execute":
        for path in paths[1:]:
            execute(path)
        return
    for path in paths:
        nb = nbformat.read(path, as_version=4)
        if clean(nb):
            atomic_write(path, lambda p: nbformat.write(nb, p))


if __name__ == "__main__":
    main(sys.argv[1:])
