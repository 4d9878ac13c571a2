"""The one runner of the experiments: a list of independent tasks (scenarios, designs), executed
in this process, on a local process pool or on a Dask cluster, with their rows kept in a store
that lets an interrupted set resume.

- :class:`Execution` says where tasks run; :func:`execute` runs them and yields each result
  with its index as it finishes, behind one tqdm bar.
- A store holds finished rows keyed by ``run_id``: :class:`MemoryStore` (nothing kept),
  :class:`CsvStore` (one CSV table, the comparison's run sets) or :class:`PartStore` (one
  Parquet part per finished run, compacted per section, the atlas's).
- :func:`run_scenarios` runs the scenarios a store does not hold yet and returns every row, in
  the order of the scenarios; :class:`SimTask` is its task for a run set (run, save, summarize).
- :func:`run_design` runs the dual-stage loop with a controller that is not saved to a file.

Every task is seeded by what it is given (a scenario's seed, a design's settings), so the rows
do not depend on where or in which order the tasks run.
"""
from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable, Iterable, Iterator
from concurrent import futures
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import pandas as pd
from tqdm.auto import tqdm

from dexlib import sim
from dexlib.control import DualStage, registry
from dexlib.io.atomic import atomic_write


@dataclass(frozen=True)
class Execution:
    """Where and how tasks run.

    Attributes
    ----------
    workers : int
        Local processes when there is no ``client`` (1: in this process).
    client : dask.distributed.Client, optional
        Run on that cluster instead.
    context : str
        The start method of local processes: ``"fork"`` (they share this process's loaded
        libraries) or ``"spawn"`` (fresh interpreters, which read the environment at start;
        used even for one task, since a fresh process is what it is for).
    progress : bool
        Show a tqdm bar.
    desc : str
        The bar's label.
    """

    workers: int = 1
    client: Any = None
    context: str = "fork"
    progress: bool = True
    desc: str = "runs"


def execute(fn: Callable, items: list, how: Execution = Execution(),
            failed: Callable[[Any], bool] | None = None) -> Iterator[tuple[int, Any]]:
    """Yield ``(i, fn(items[i]))`` for every item, as each finishes.

    Parameters
    ----------
    fn : callable
        The task; module-level (or picklable) when it runs in other processes.
    items : list
        Its arguments, one task each.
    how : dexlib.experiments.runner.Execution
        Where the tasks run.
    failed : callable, optional
        ``failed(result)`` is True for a result the bar counts as an error.

    Yields
    ------
    tuple of (int, object)
        The item's index and its result, in the order the tasks finish.
    """
    bar = tqdm(total=len(items), desc=how.desc, disable=not how.progress or not items, unit="run")
    errors = 0
    try:
        for i, result in _results(fn, items, how):
            if failed is not None:
                errors += bool(failed(result))
                bar.set_postfix(errors=errors, refresh=False)
            bar.update(1)
            yield i, result
    finally:
        bar.close()


def _results(fn, items, how):
    if how.client is not None:
        from distributed import as_completed  # optional: the atlas extra (Dask)
        pending = how.client.map(fn, items, pure=False)
        index = {f.key: i for i, f in enumerate(pending)}
        for f in as_completed(pending):
            yield index[f.key], f.result()
    elif how.context == "spawn" or (how.workers > 1 and len(items) > 1):
        with futures.ProcessPoolExecutor(how.workers, mp_context=mp.get_context(how.context)) as ex:
            index = {ex.submit(fn, item): i for i, item in enumerate(items)}
            for f in futures.as_completed(index):
                yield index[f], f.result()
    else:
        for i, item in enumerate(items):
            yield i, fn(item)


class Store(Protocol):
    """Finished rows keyed by ``run_id``: what :func:`run_scenarios` asks of a store.

    Methods
    -------
    held()
        The run ids whose rows need not be computed again (a set of str).
    add(row)
        Keep one finished row (a dict with ``run_id``).
    finish(run_ids, complete)
        The rows of ``run_ids`` in that order (a pandas.DataFrame), after the set is done
        (``complete``) or stopped early.
    """

    def held(self) -> set:
        """The run ids whose rows need not be computed again."""

    def add(self, row: dict) -> None:
        """Keep one finished row."""

    def finish(self, run_ids: list, complete: bool) -> pd.DataFrame:
        """The rows of ``run_ids`` in that order, after the set is done (``complete``) or
        stopped early."""


@dataclass
class MemoryStore:
    """Rows kept in memory for one call: every run is computed.

    Attributes
    ----------
    rows : dict
        The finished rows, ``run_id`` -> row (a dict), in the order they were added.
    """

    rows: dict = field(default_factory=dict)

    def held(self) -> set:
        return set()

    def add(self, row: dict) -> None:
        self.rows[row["run_id"]] = row

    def finish(self, run_ids: list, complete: bool) -> pd.DataFrame:
        return pd.DataFrame([self.rows[i] for i in run_ids])


class CsvStore(MemoryStore):
    """One CSV table of finished rows: read at the start when ``reuse`` (its run ids are not run
    again), written atomically at the end when a row was computed or the table is new.

    Parameters
    ----------
    path : str or Path
        The CSV table (kept as ``path``, a Path); it need not exist yet.
    reuse : bool
        Read the rows the table holds and do not run their run ids again; False runs every
        scenario and rewrites the table.

    Attributes
    ----------
    rows : dict
        The rows, ``run_id`` -> row (a dict): those read from the table, then those computed.
    """

    def __init__(self, path: str | Path, reuse: bool):
        super().__init__()
        self.path = Path(path)
        if reuse and self.path.exists():
            table = pd.read_csv(self.path).set_index("run_id", drop=False)
            self.rows = {i: table.loc[i].to_dict() for i in table.index}
        self._reused = frozenset(self.rows)

    def held(self) -> set:
        return set(self._reused)

    def finish(self, run_ids: list, complete: bool) -> pd.DataFrame:
        out = super().finish(run_ids, complete)
        if not self._reused or len(self._reused) != len(out):
            atomic_write(self.path, lambda p: out.to_csv(p, index=False))
        return out


@dataclass
class PartStore:
    """A folder of Parquet rows: each finished run is written at once as
    ``parts/<run_id>.parquet``, so an interrupted set resumes where it stopped; a complete set
    folds its rows into ``<section>.parquet``.  With ``retry_errors`` the stored runs whose
    status is ``error`` are run again.

    Attributes
    ----------
    root : str or Path
        The store's folder (the parts under ``root/parts/``).
    section : str
        The name of the compacted file, ``root/<section>.parquet``.
    retry_errors : bool
        Count a stored run whose status is ``error`` as not held, so that it is run again.
    """

    root: Path
    section: str = "sweep"
    retry_errors: bool = False

    def load(self) -> pd.DataFrame:
        """Every stored row (compacted sections and parts of an interrupted set), one per run_id."""
        root = Path(self.root)
        # parts first: a run done again (``retry_errors``) replaces its compacted row
        files = sorted((root / "parts").glob("*.parquet")) + sorted(root.glob("*.parquet"))
        if not files:
            return pd.DataFrame(columns=["run_id"])
        df = pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)
        return df.drop_duplicates("run_id", keep="first").reset_index(drop=True)

    def held(self) -> set:
        done = self.load()
        if self.retry_errors:
            done = done[done["status"] != "error"]
        return set(done["run_id"])

    def add(self, row: dict) -> None:
        parts = Path(self.root) / "parts"
        parts.mkdir(parents=True, exist_ok=True)
        atomic_write(parts / f"{row['run_id']}.parquet", lambda p: pd.DataFrame([row]).to_parquet(p, index=False))

    def finish(self, run_ids: list, complete: bool) -> pd.DataFrame:
        if complete:
            self._compact(run_ids)
        rows = self.load().set_index("run_id", drop=False)
        return rows.loc[[i for i in run_ids if i in rows.index]].reset_index(drop=True)

    def _compact(self, run_ids: list) -> None:
        """Fold the set's rows into ``<section>.parquet`` (atomically) and drop their parts."""
        root = Path(self.root)
        rows = self.load().set_index("run_id", drop=False)
        keep = [r for r in run_ids if r in rows.index]
        out = rows.loc[keep].reset_index(drop=True)
        atomic_write(root / f"{self.section}.parquet", lambda p: out.to_parquet(p, index=False))
        for r in keep:
            (root / "parts" / f"{r}.parquet").unlink(missing_ok=True)


def run_scenarios(scenarios: Iterable[sim.Scenario], task: Callable[[sim.Scenario], dict],
                  store: Store | None = None, how: Execution = Execution(), limit: int | None = None) -> pd.DataFrame:
    """Run the scenarios that ``store`` does not hold, and return every scenario's row.

    Parameters
    ----------
    scenarios : iterable of dexlib.sim.Scenario
        The set; a run id that occurs twice is run once.
    task : callable
        ``task(scenario)`` -> the row (a dict with ``run_id``): :func:`dexlib.sim.summary.summarize_scenario`,
        say.
    store : dexlib.experiments.runner.Store, optional
        Where rows are kept (:class:`MemoryStore` by default: nothing is kept).
    how : dexlib.experiments.runner.Execution
        Where the runs execute.
    limit : int, optional
        Run at most this many new scenarios and return without completing the set (the next
        call resumes).

    Returns
    -------
    pandas.DataFrame
        One row per scenario, in their order (only those with a row when ``limit`` stopped it).
    """
    store = MemoryStore() if store is None else store
    scenarios = list(scenarios)
    unique = list({sc.run_id: sc for sc in scenarios}.values())
    held = store.held()
    missing = [sc for sc in unique if sc.run_id not in held]
    todo = missing if limit is None else missing[:limit]
    for _, row in execute(task, todo, how, failed=lambda r: r.get("status") == "error"):
        store.add(row)
    return store.finish([sc.run_id for sc in scenarios], complete=len(todo) == len(missing))


@dataclass(frozen=True)
class SimTask:
    """One run of a scenario as a task of :func:`run_scenarios`: simulated, saved (its CSV,
    :func:`dexlib.sim.save_run`) when ``save`` is True or holds its run id, and summarized.

    Attributes
    ----------
    save : bool or frozenset of str
        Which runs to save.
    summary : callable, optional
        ``summary(run)`` -> dict; :func:`dexlib.sim.summarize` when None.
    """

    save: bool | frozenset = False
    summary: Callable | None = None

    def __call__(self, sc: sim.Scenario) -> dict:
        r = sim.run(sc)
        if self.save is True or (not isinstance(self.save, bool) and sc.run_id in self.save):
            sim.save_run(r)
        return (self.summary or sim.summarize)(r)


def run_design(K, name: str, label: str, **scenario) -> sim.Run:
    """The dual-stage loop with the controller ``K`` in MuJoCo, for a design that is not saved
    to a file: registered as ``name`` for this run only.

    Parameters
    ----------
    K : control.StateSpace
        The robust controller of the dual-stage loop.
    name : str
        The controller's name in the registry during the run (it starts the run id).
    label : str
        Its label in tables.
    **scenario
        The other fields of :class:`dexlib.sim.Scenario`.

    Returns
    -------
    dexlib.sim.Run
        The run; ``run.scenario`` is the scenario it ran.
    """
    with registry.temporary(name, lambda b: DualStage(K, b.reference, b.dt), family="dual_stage", label=label,
                            paper=False):
        return sim.run(sim.Scenario(controller=name, **scenario))

