"""The tree: where the models, the designed controllers, the figure data, the runs, the atlas
and the report live, and where the package writes.  The only module that knows these paths.

Reading: the models and controllers ship with the package (:data:`MODELS`); the committed
figure data, runs and atlas are read from the checkout (:data:`DATA`, :data:`RUNS`,
:data:`ATLAS`).

Writing: a library call writes only where it is told, and by default under :func:`output`:
``$DEXROBUST_DATA`` when set, else the user's cache folder (``platformdirs``), never into the
checkout.  ``make`` sets ``DEXROBUST_DATA`` to the checkout's ``figures/``, so the pipeline
writes the figures there and the tables under ``figures/data``.
"""
from __future__ import annotations

import os
from pathlib import Path

import platformdirs

#: The checkout's root (``figures/``, ``REPRODUCTION.md``); meaningful only in a checkout.
ROOT = Path(__file__).resolve().parent.parent
#: MuJoCo models of the two hands (``planar_hand.xml``, ``hand3d.xml``) and the designed
#: controllers: the checkout's ``models/``, shipped in the wheel as package data
#: (``dexlib/models`` links to it in the checkout).
MODELS = ROOT / "models" if (ROOT / "models").is_dir() else Path(__file__).resolve().parent / "models"
#: Designed systems: ``plant_2d.npz``, ``K_2d.npz`` and their ``.mat`` twins.
CONTROLLERS = MODELS / "controllers"
#: Paper figures, ``figNN_<what>.png`` and ``.pdf``.
FIGURES = ROOT / "figures"
#: Every number a figure or a table is drawn from (CSV).
DATA = FIGURES / "data"
#: One CSV per saved closed-loop run.
RUNS = DATA / "runs"
#: The robustness atlas's store (Parquet, one file per section).
ATLAS = DATA / "atlas"
#: The generated report, and the README whose headline it keeps.
REPORT = ROOT / "REPRODUCTION.md"
README = ROOT / "README.md"
#: The environment variable that names the folder the package writes into.
OUTPUT_ENV = "DEXROBUST_DATA"


def output(*parts: str) -> Path:
    """The folder a library call writes into when it is given none.

    Parameters
    ----------
    *parts : str
        A sub-folder: ``"data"`` (tables), ``"data", "runs"`` (run CSVs), ``"data", "atlas"``.

    Returns
    -------
    Path
        ``$DEXROBUST_DATA/<parts>`` when the variable is set (``make`` sets it to the checkout's
        ``figures/``), else ``<user cache>/dexrobust/<parts>``.  Not created here.
    """
    root = os.environ.get(OUTPUT_ENV)
    base = Path(root) if root else Path(platformdirs.user_cache_dir("dexrobust"))
    return base.joinpath(*parts)


def shown(path: str | Path) -> Path:
    """A written file as printed: relative to the checkout when inside it, else its name alone
    (a notebook's committed output never shows an absolute path).

    Parameters
    ----------
    path : str or Path
        A file.

    Returns
    -------
    Path
        ``figures/data/x.csv`` for a file of the checkout, ``x.csv`` for one elsewhere.
    """
    path = Path(path)
    return path.relative_to(ROOT) if path.resolve().is_relative_to(ROOT) else Path(path.name)
