"""Make an executed notebook reproducible: ``python -m dexlib.nbclean NB.ipynb ...``.

Progress bars (tqdm's ipywidgets) are stored as widget views whose model ids are random on
every run and whose text carries wall times; they say nothing once the run is over.  This
removes those outputs and the notebook's widget state, so that rerunning a notebook without a
change in its inputs leaves the file byte-identical.  Everything else is left as it is.
"""
from __future__ import annotations

import sys

import nbformat

WIDGET = "application/vnd.jupyter.widget-view+json"


def clean(nb) -> bool:
    """Strip widget views and widget state from ``nb`` in place; True when something changed."""
    changed = nb.metadata.pop("widgets", None) is not None
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        keep = [o for o in cell.outputs if WIDGET not in o.get("data", {})]
        if len(keep) != len(cell.outputs):
            cell.outputs = keep
            changed = True
    return changed


def main(paths) -> None:
    for path in paths:
        nb = nbformat.read(path, as_version=4)
        if clean(nb):
            nbformat.write(nb, path)


if __name__ == "__main__":
    main(sys.argv[1:])
