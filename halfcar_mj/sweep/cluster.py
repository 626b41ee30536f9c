"""Running a sweep on Dask: the local cluster, Ctrl-C handling, batching, streaming to SQLite."""

from __future__ import annotations

import contextlib
import hashlib
import itertools
import logging
import math
import os
import signal
import sqlite3
import threading
import time
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import halfcar_mj
from halfcar_mj._progress import progress, status
from halfcar_mj.errors import HalfcarError
from halfcar_mj.sweep import store
from halfcar_mj.sweep.spec import COST, STEP_SECONDS, Sweep, canonical, iter_specs, load_sweep
from halfcar_mj.sweep.worker import one_line, run_batch, warm

_TASK_SECONDS = 1.5  # target work per Dask task
#: Local workers allowed per CPU core (more only compete for the cores).
WORKERS_PER_CORE = 2
_LINK_CHUNK = 5000  # skipped runs linked to their sweep per transaction


def cap_workers(workers: int) -> tuple[int, str | None]:
    """Local worker count capped at :data:`WORKERS_PER_CORE` x the CPU cores.

    Parameters
    ----------
    workers : int
        The requested number of local worker processes (>= 0; 0 runs in this
        process, with no Dask cluster, in both ``sweep`` and ``league``).

    Returns
    -------
    tuple
        The count to use and a one-line warning (None when not capped).
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 0:
        raise HalfcarError(f"--workers must be an integer >= 0 (0: in this process), "
                           f"got {workers!r}")
    cores = os.cpu_count() or 1
    cap = WORKERS_PER_CORE * cores
    if workers <= cap:
        return workers, None
    return cap, (f"--workers {workers} is more than {WORKERS_PER_CORE} x {cores} cores; "
                 f"using {cap}")


def batch_size(specs: list[dict], workers: int, requested: int | None = None,
               total: int | None = None) -> int:
    """Runs per Dask task: about 1.5 s of work, but at least 4 tasks per worker.

    Parameters
    ----------
    specs : list of dict
        Run specs (from :func:`halfcar_mj.sweep.expand`), or a sample of them, to size
        the batches from.
    workers : int
        Number of Dask workers.
    requested : int or None
        An explicit batch size (e.g. the sweep's ``batch_size``); returned as is
        when given.
    total : int or None
        Number of runs to be batched (default: ``len(specs)``).
    """
    if requested:
        return int(requested)
    if not specs:
        return 1
    per_run = sum(
        s["duration"] / s["scenario"]["model"]["timestep"] * STEP_SECONDS
        * COST.get(s["controller"], 1.0) for s in specs) / len(specs)
    by_time = max(1, int(_TASK_SECONDS / max(per_run, 1e-6)))
    n = len(specs) if total is None else max(total, len(specs))
    by_spread = max(1, math.ceil(n / (4 * max(1, workers))))
    return max(1, min(by_time, by_spread))


@contextlib.contextmanager
def sigint_ignored():
    """Ignore SIGINT in this process meanwhile (in the main thread; else a no-op).

    Processes started meanwhile inherit the ignored disposition across exec, and
    Python then leaves it ignored, so they are not interrupted by a Ctrl-C sent
    to the terminal's whole process group.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old if old is not None else signal.default_int_handler)


def dask_setup(worker=None) -> None:
    """Dask preload hook of the local workers: ignore SIGINT (Ctrl-C).

    The client process handles Ctrl-C and closes the cluster; a worker (also a
    worker the nanny restarts) must not die of it with a traceback on stderr.

    Parameters
    ----------
    worker : distributed.Worker or None
        The worker being set up (unused).
    """
    with contextlib.suppress(ValueError):  # not the main thread: nothing to do
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def local_cluster(workers: int, quiet: bool = False):
    """A LocalCluster of ``workers`` single-threaded processes that ignore Ctrl-C.

    Its start-up (seconds) shows a status line on a terminal.

    Parameters
    ----------
    workers : int
        Number of worker processes.
    quiet : bool
        No status line.

    Returns
    -------
    tuple
        ``(cluster, client)``; the caller closes both.
    """
    # distributed (Dask) costs ~1 s to import and is kept out of `import halfcar_mj`.
    from distributed import Client, LocalCluster

    with status(f"starting {workers} local Dask worker{'s' if workers != 1 else ''}", quiet), \
            sigint_ignored():  # the worker processes are spawned now and inherit it
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None,
                               silence_logs=logging.CRITICAL, preload=[__name__],
                               # no dashboard; its HTTP server on a free port, not 8787
                               # (no "Port 8787 is already in use" warning on stderr)
                               scheduler_kwargs={"dashboard_address": "127.0.0.1:0"})
    try:
        return cluster, Client(cluster)
    except BaseException:
        cluster.close()
        raise


def _remote_client(address: str, timeout: float = 30.0):
    # distributed (Dask) costs ~1 s to import and is kept out of `import halfcar_mj`.
    from distributed import Client

    try:
        client = Client(address, timeout=f"{timeout}s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise HalfcarError(f"cannot connect to the Dask scheduler at {address}: "
                           f"{one_line(exc)}") from None
    try:
        client.wait_for_workers(1, timeout=timeout)
    except (TimeoutError, OSError):
        client.close()
        raise HalfcarError(f"no Dask worker joined the scheduler at {address} within "
                           f"{timeout:g} s; start some with: dask worker {address}") from None
    return client


def check_workers(client) -> None:
    """Refuse a cluster whose workers run another halfcar_mj version.

    Parameters
    ----------
    client : distributed.Client
        The client of the cluster.
    """
    version = halfcar_mj.__version__
    versions = client.run(warm)
    bad = {w: v for w, v in versions.items() if v != version}
    if bad:
        w, v = next(iter(bad.items()))
        raise HalfcarError(f"Dask worker {w} runs halfcar_mj {v}, this client {version}; "
                           f"install the same version on every worker")


def close_quietly(client, cluster) -> None:
    """Close a client and a local cluster quietly (also after a Ctrl-C).

    Logs of ``distributed`` (closed comms, cancelled futures) are silenced
    meanwhile and a second Ctrl-C does not break off the shutdown.

    Parameters
    ----------
    client : distributed.Client or None
        The client to close.
    cluster : distributed.LocalCluster or None
        The cluster to close.
    """
    if client is None and cluster is None:
        return
    log = logging.getLogger("distributed")
    level = log.level
    log.setLevel(logging.CRITICAL + 1)
    try:
        with sigint_ignored():
            if client is not None:
                with contextlib.suppress(Exception):
                    client.close()
            if cluster is not None:
                with contextlib.suppress(Exception):
                    cluster.close()
    finally:
        log.setLevel(level)


def _specs_definition(specs: list[dict]) -> SimpleNamespace:
    """A definition for a plain list of specs: the sorted run keys."""
    text = canonical(sorted(s["key"] for s in specs))
    return SimpleNamespace(definition=text, text=text, name="sweep", source="<run specs>",
                           definition_hash=hashlib.sha256(text.encode()).hexdigest())


def _batches(specs: Iterator[dict], size: int) -> Iterator[list[dict]]:
    while batch := list(itertools.islice(specs, size)):
        yield batch


def run_sweep(sweep, db, *, workers: int | None = None, scheduler: str | None = None,
              client=None, quiet: bool = True, batch: int | None = None,
              add: bool = False) -> dict:
    """Run the runs of a sweep that ``db`` does not hold yet and store them.

    The specs are expanded lazily and submitted a few batches per worker at a
    time, so memory does not grow with the sweep. One process writes a results
    file at a time (see :func:`halfcar_mj.sweep.store.writer_lock`); the counts
    returned are of the rows this call inserted.

    Parameters
    ----------
    sweep : Sweep, str, os.PathLike or list of dict
        The sweep, a sweep file, or run specs (from :func:`halfcar_mj.sweep.expand`).
    db : str or os.PathLike
        The SQLite results file (created if missing).
    workers : int or None
        Local worker processes (default: the CPU count; capped at
        :data:`WORKERS_PER_CORE` x the cores, with a warning), when neither
        ``scheduler`` nor ``client`` is given; 0 runs every batch in this
        process, without Dask.
    scheduler : str or None
        Address ``tcp://HOST:PORT`` of a running Dask scheduler.
    client : distributed.Client or None
        An existing client (left open).
    quiet : bool
        No progress bar.
    batch : int or None
        Runs per task (default: the sweep's ``batch_size``, else :func:`batch_size`).
    add : bool
        Store a sweep whose definition differs from those already in ``db`` as a
        separate sweep (otherwise it is refused).

    Returns
    -------
    dict
        ``total`` (runs in the sweep), ``skipped`` (already stored), ``ok``,
        ``failed`` (inserted by this call), ``lost`` (batches that did not come
        back, e.g. a worker died; rerun the sweep), ``seconds`` (wall time from
        the first submission), ``workers``, ``new_definition`` (the sweep's
        definition was stored by this call).
    """
    if isinstance(sweep, (str, Path)):
        sweep = load_sweep(sweep)
    definition: Sweep | SimpleNamespace
    if isinstance(sweep, Sweep):
        batch = batch or sweep.batch_size
        desc, definition, hint = sweep.name, sweep, sweep.n_runs
        specs: Iterator[dict] = iter_specs(sweep)
    else:
        listed = list(sweep)
        desc, definition, hint = "sweep", _specs_definition(listed), len(listed)
        specs = iter(listed)
    stats: dict[str, Any] = {"total": 0, "skipped": 0, "ok": 0, "failed": 0, "lost": 0,
                             "seconds": 0.0, "workers": 0, "new_definition": False}
    cluster = owned = None
    with store.writer_lock(db):
        con = store.connect(db)
        try:
            stats["new_definition"] = store.record_sweep(con, definition, add)
            done = store.stored_keys(con)
            work = _Work(con, definition.definition_hash, stats, desc, quiet)
            work.todo = work.unstored(specs, done)
            work.head = list(itertools.islice(work.todo, 4096))
            if not work.head:
                store.link(con, work.sweep_hash, work.skipped)
                return stats
            work.total = max(hint - stats["skipped"], len(work.head))
            if client is None and not scheduler and workers == 0:
                size = batch_size(work.head, 1, batch, total=hint)
                return work.store_all(lambda bar: map(run_batch, work.batches(size)))
            if client is None:
                cluster, client = _connect(workers, scheduler, quiet)
                owned = client
            check_workers(client)
            n_workers = max(1, len(client.scheduler_info().get("workers", {})))
            stats["workers"] = n_workers
            size = batch_size(work.head, n_workers, batch, total=hint - len(done))
            batches = work.batches(size)
            return work.store_all(
                lambda bar: _on_dask(client, batches, 3 * n_workers, stats, bar))
        finally:
            con.close()
            close_quietly(owned, cluster)


def _connect(workers: int | None, scheduler: str | None, quiet: bool):
    """``(cluster, client)`` of :func:`run_sweep`: a remote scheduler's or a local cluster."""
    if scheduler:
        with status(f"connecting to the Dask scheduler at {scheduler}", quiet):
            return None, _remote_client(scheduler)
    n = workers if workers is not None else (os.cpu_count() or 2)
    n, warning = cap_workers(n)
    if warning:
        warnings.warn(warning, stacklevel=3)
    return local_cluster(n, quiet)


def _on_dask(client, batches: Iterator[list[dict]], ahead: int, stats: dict[str, Any],
             bar) -> Iterator[list[dict]]:
    """The rows of each batch, run on Dask with ``ahead`` batches in flight, as they finish.

    A batch that does not come back (a worker died) counts in ``stats["lost"]``, is
    reported on the progress bar and yields no rows.
    """
    # distributed (Dask) costs ~1 s to import and is kept out of `import halfcar_mj`.
    from distributed import as_completed

    pending = as_completed()
    for b in itertools.islice(batches, ahead):
        pending.add(client.submit(run_batch, b, pure=False))
    for fut in pending:
        try:
            rows = fut.result()
        except Exception as exc:  # noqa: BLE001 - a worker died: report, go on
            stats["lost"] += 1
            bar.write(f"a batch was lost ({one_line(exc)}); rerun the sweep to "
                      f"retry its runs")
            rows = []
        finally:
            fut.release()
        nxt = next(batches, None)
        if nxt is not None:
            pending.add(client.submit(run_batch, nxt, pure=False))
        yield rows


@dataclass
class _Work:
    """What one :func:`run_sweep` call has to do, and the bookkeeping of what it did.

    Attributes
    ----------
    con : sqlite3.Connection
        The open results file (under the writer's lock).
    sweep_hash : str
        Definition hash of the sweep (its runs are linked to it).
    stats : dict
        The counts returned by :func:`run_sweep`, updated in place.
    desc : str
        Label of the progress bar.
    quiet : bool
        No progress bar.
    skipped : list of str
        Keys of stored runs not linked to the sweep yet.
    head : list of dict
        The first specs to run (they size the batches).
    todo : iterator of dict
        The specs to run after ``head``.
    total : int
        Length of the progress bar (runs).
    """

    con: sqlite3.Connection
    sweep_hash: str
    stats: dict[str, Any]
    desc: str
    quiet: bool
    skipped: list[str] = field(default_factory=list)
    head: list[dict] = field(default_factory=list)
    todo: Iterator[dict] = field(default_factory=lambda: iter(()))
    total: int = 0

    def unstored(self, specs: Iterator[dict], done: set[str]) -> Iterator[dict]:
        """The specs whose runs are not in the file; the others are counted and linked."""
        for s in specs:
            self.stats["total"] += 1
            if s["key"] not in done:
                yield s
                continue
            self.stats["skipped"] += 1
            self.skipped.append(s["key"])
            if len(self.skipped) >= _LINK_CHUNK:
                store.link(self.con, self.sweep_hash, self.skipped)
                self.skipped.clear()

    def batches(self, size: int) -> Iterator[list[dict]]:
        """``head`` then ``todo``, ``size`` specs at a time."""
        return _batches(itertools.chain(self.head, self.todo), size)

    def store_all(self, results: Callable[[Any], Iterator[list[dict]]]) -> dict[str, Any]:
        """Store the rows of every batch as it comes, with a progress bar; return the stats.

        ``results(bar)`` yields each batch's rows (the bar to write messages on); the
        wall time counts from its first batch, the skipped runs are linked at the end.
        """
        t0 = time.perf_counter()
        with progress(self.total, self.desc, "run", self.quiet) as bar:
            for rows in results(bar):
                for r in store.store_rows(self.con, rows, self.sweep_hash):
                    self.stats[r["status"]] += 1
                bar.update(len(rows))
                bar.set_postfix(failed=self.stats["failed"], refresh=False)
        store.link(self.con, self.sweep_hash, self.skipped)
        self.stats["seconds"] = time.perf_counter() - t0
        return self.stats
