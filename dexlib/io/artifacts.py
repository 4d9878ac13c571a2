"""The package's data files: figure data tables, saved runs, and the baselines' retuned gains
(the row the stated search chose in ``baseline_search.csv``)."""
from __future__ import annotations

import os
from functools import lru_cache
from pathlib import Path

import numpy as np
import pandas as pd

from dexlib.io.atomic import atomic_write
from dexlib.paths import DATA, RUNS, output

#: The baselines' gain search (notebook 04): one row per candidate, the chosen one ``best``.
SEARCH_CSV = "baseline_search.csv"


def save_data(df: pd.DataFrame, name: str, directory: str | Path | None = None) -> Path:
    """Write ``<directory>/<name>.csv`` atomically.

    Parameters
    ----------
    df : pandas.DataFrame
        The table; written without its index.
    name : str
        The file's stem.
    directory : str or Path, optional
        Where it goes; by default ``paths.output("data")`` (``figures/data`` under ``make``).

    Returns
    -------
    Path
        The written file.
    """
    directory = output("data") if directory is None else Path(directory)
    return atomic_write(directory / f"{name}.csv", lambda p: df.to_csv(p, index=False))


#: Set to "1" by ``make figures``: every stored table and run set is computed again, not read.
RECOMPUTE_ENV = "DEXROBUST_FULL"


def recompute_requested() -> bool:
    """Whether ``make figures`` asks for every stored table to be computed again
    (``DEXROBUST_FULL=1``); under ``make test`` the notebooks read them instead.

    Returns
    -------
    bool
        True when ``$DEXROBUST_FULL`` is ``"1"``.
    """
    return os.environ.get(RECOMPUTE_ENV) == "1"


def must_compute(name: str) -> bool:
    """Whether the stored table ``figures/data/<name>.csv`` is computed rather than read: when
    a recompute is requested (:func:`recompute_requested`) or it was never saved.

    Parameters
    ----------
    name : str
        The table's stem.

    Returns
    -------
    bool
        True when the table must be computed.
    """
    return recompute_requested() or not (DATA / f"{name}.csv").exists()


def stored_table(name: str, compute, **read_kw) -> pd.DataFrame:
    """The table ``figures/data/<name>.csv``: computed by ``compute()`` and saved when a
    recompute is requested or it was never saved, else read; either way the table is what the
    CSV holds, so both ways print the same numbers.

    Parameters
    ----------
    name : str
        The table's stem.
    compute : callable
        Returns the table (a DataFrame); called only when the table is computed.
    **read_kw
        Passed to ``pandas.read_csv`` (``dtype=``, say).

    Returns
    -------
    pandas.DataFrame
        The table, as read from its CSV.
    """
    saved = save_data(compute(), name) if must_compute(name) else DATA / f"{name}.csv"
    return pd.read_csv(saved, **read_kw)


def load_run(run_id: str, directory: str | Path = RUNS) -> pd.DataFrame:
    """A saved run's CSV (``figures/data/runs/<run_id>.csv`` by default).

    Parameters
    ----------
    run_id : str
        The scenario's ``run_id``.
    directory : str or Path
        The runs' folder.

    Returns
    -------
    pandas.DataFrame
        One row per 2 ms step.
    """
    return pd.read_csv(Path(directory) / f"{run_id}.csv")


def best_gains(table: pd.DataFrame) -> tuple:
    """The gains of the chosen row of a gain-search table (or of the saved CSV).

    Parameters
    ----------
    table : pandas.DataFrame
        A search table with ``best``, ``objective_s`` and ``gains`` (space-separated) columns.

    Returns
    -------
    tuple of float
        The chosen gains.

    Raises
    ------
    ValueError
        When no candidate finished (every objective infinite): the search found nothing.
    """
    row = table[table["best"].astype(bool)].iloc[0]
    if not np.isfinite(row["objective_s"]):
        raise ValueError("the search found no candidate that settles at the nominal object")
    return tuple(float(v) for v in str(row["gains"]).split())


def retuned_gains(controller: str, directory: str | Path = DATA) -> tuple:
    """The gains the stated search chose for ``controller`` (``baseline_search.csv``,
    notebook 04).

    Parameters
    ----------
    controller : str
        A baseline's registry name, e.g. ``"dob_retuned"``.
    directory : str or Path
        The folder of ``baseline_search.csv``.

    Returns
    -------
    tuple of float
        The chosen gains.

    Raises
    ------
    FileNotFoundError
        When the search has not been run (``make figures``).
    """
    path = Path(directory) / SEARCH_CSV
    if not path.exists():
        raise FileNotFoundError(f"{path.name} is missing: run notebook 04 (make figures) for the retuned gains")
    st = path.stat()
    return _searched(controller, str(path), st.st_mtime_ns, st.st_size)


@lru_cache(maxsize=16)
def _searched(controller: str, path: str, mtime_ns: int, size: int) -> tuple:
    """The search's choice, read once per version of the file (its time stamp and size key it)."""
    tab = pd.read_csv(path)
    return best_gains(tab[tab["controller"] == controller].reset_index(drop=True))
