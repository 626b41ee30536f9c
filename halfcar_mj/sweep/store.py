"""The SQLite results file: runs, the sweep definitions they belong to, and the writer's lock.

Tables (WAL journal):

* ``runs(key TEXT PRIMARY KEY, status, controller, spec JSON, metrics JSON, error,
  seconds, finished_at, sweep, case_id, worker, cpu_seconds)``: one row per run.
* ``sweeps(hash TEXT PRIMARY KEY, name, definition, text, source, created_at)``: each
  sweep definition stored in the file (the canonical JSON and the file's TOML text).
* ``sweep_runs(sweep_hash, key)``: which runs belong to which sweep (a run shared by
  two sweeps is stored once and belongs to both).

Files written before definitions were recorded have only ``runs``; they still
resume (their runs are found by key) and report their unlinked runs apart.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import sqlite3
import sys
from collections.abc import Iterable, Iterator
from datetime import UTC, datetime
from pathlib import Path

from halfcar_mj import _io
from halfcar_mj.errors import HalfcarError

_SCHEMA = (
    """
CREATE TABLE IF NOT EXISTS runs (
    key TEXT PRIMARY KEY,
    status TEXT NOT NULL,
    controller TEXT,
    spec JSON,
    metrics JSON,
    error TEXT,
    seconds REAL,
    finished_at TEXT,
    sweep TEXT,
    case_id INTEGER,
    worker TEXT,
    cpu_seconds REAL,
    engine TEXT,
    engine_deviation REAL
)""",
    """
CREATE TABLE IF NOT EXISTS sweeps (
    hash TEXT PRIMARY KEY,
    name TEXT,
    definition TEXT,
    text TEXT,
    source TEXT,
    created_at TEXT
)""",
    """
CREATE TABLE IF NOT EXISTS sweep_runs (
    sweep_hash TEXT NOT NULL,
    key TEXT NOT NULL,
    PRIMARY KEY (sweep_hash, key)
) WITHOUT ROWID""",
)
COLUMNS = ("key", "status", "controller", "spec", "metrics", "error", "seconds",
           "finished_at", "sweep", "case_id", "worker", "cpu_seconds", "engine",
           "engine_deviation")
_ADDED = {"sweep": "TEXT", "case_id": "INTEGER", "worker": "TEXT", "cpu_seconds": "REAL",
          "engine": "TEXT", "engine_deviation": "REAL"}


def _has_table(con: sqlite3.Connection, name: str) -> bool:
    return con.execute("SELECT 1 FROM sqlite_master WHERE type='table' AND name=?",
                       (name,)).fetchone() is not None


def connect(path, create: bool = True) -> sqlite3.Connection:
    """Open (and with ``create``, initialise) a sweep results file in WAL mode.

    Parameters
    ----------
    path : str or os.PathLike
        The SQLite results file.
    create : bool
        If True, create the file (and its folder) and the tables when missing;
        if False the file must already be a sweep results file.

    Returns
    -------
    sqlite3.Connection
        The open connection (the caller closes it).
    """
    path = Path(path)
    if not create and not path.is_file():
        raise HalfcarError(f"{path}: no such sweep results file")
    try:
        if create:
            path.parent.mkdir(parents=True, exist_ok=True)
        con = sqlite3.connect(str(path), timeout=60.0)
        con.execute("PRAGMA journal_mode=WAL")
        con.execute("PRAGMA synchronous=NORMAL")
        if create:
            for table in _SCHEMA:
                con.execute(table)
            con.commit()
        elif not _has_table(con, "runs"):
            con.close()
            raise HalfcarError(f"{path}: not a sweep results file (no 'runs' table)")
        have = {row[1] for row in con.execute("PRAGMA table_info(runs)")}
        for col in COLUMNS:  # a file written before a column was added
            if col not in have:
                con.execute(f"ALTER TABLE runs ADD COLUMN {col} {_ADDED[col]}")
        con.commit()
    except (sqlite3.Error, OSError) as exc:
        raise HalfcarError(f"{path}: cannot open as SQLite ({exc})") from None
    return con


def _pid_running(pid: int) -> bool:
    """True when a process of that id exists (ours or another user's)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # it exists, owned by someone else
        return True
    return True


def _read_pid(fd: int) -> int | None:
    os.lseek(fd, 0, os.SEEK_SET)
    text = os.read(fd, 64).decode(errors="replace").strip()
    return int(text) if text.isdigit() else None


def _note(text: str) -> None:
    print(f"halfcar: note: {text}", file=sys.stderr)


@contextlib.contextmanager
def writer_lock(path, what: str = "halfcar sweep", note=_note) -> Iterator[Path]:
    """Hold the one-writer lock of a results file (``PATH.lock``: an ``flock`` and a PID).

    The lock file holds the writer's PID. It is removed when the block ends
    (normally or by an exception, Ctrl-C and SIGTERM included). A process that
    dies without cleaning up (SIGKILL, a crash) leaves it behind as a stale
    lock; its ``flock`` is gone with the process, so the next writer takes it
    over, after one ``note`` that names the dead PID.

    Parameters
    ----------
    path : str or os.PathLike
        The SQLite results file.
    what : str
        Who writes such files, for the message (``"halfcar league"``).
    note : callable
        Called with one line when a stale lock is taken over (default: printed
        on stderr as ``halfcar: note: ...``).

    Raises
    ------
    HalfcarError
        When another live process holds the lock.
    """
    path = Path(path)
    lock = path.with_name(path.name + ".lock")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise HalfcarError(f"cannot write {lock}: {exc.strerror or exc}") from None
    while True:
        try:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise HalfcarError(f"cannot write {lock}: {exc.strerror or exc}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            pid = _read_pid(fd)
            os.close(fd)
            by = f" (PID {pid})" if pid else ""
            raise HalfcarError(f"{path} is being written by another {what}{by}; wait for "
                               f"it to finish or use another --out") from None
        # The holder before us may have removed the file between our open and our
        # flock: then we hold a lock on a deleted file, and must open the new one.
        try:
            same = os.path.samestat(os.fstat(fd), os.stat(lock))
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    try:
        stale = _read_pid(fd)
        if stale is not None and stale != os.getpid():
            why = ("is not running" if not _pid_running(stale)
                   else "is running but does not hold the lock (its PID was reused)")
            note(f"{lock} was left by process {stale}, which {why}: taking it over")
        os.ftruncate(fd, 0)
        os.lseek(fd, 0, os.SEEK_SET)
        os.write(fd, f"{os.getpid()}\n".encode())
        yield lock
    finally:
        # Removed while still locked, so no other writer can take the old file.
        # It stays only when the process dies here (SIGKILL): a stale lock.
        with contextlib.suppress(OSError):
            os.unlink(lock)
        os.close(fd)  # releases the lock


def _dump(obj) -> str | None:
    return None if obj is None else _io.json_text(obj, compact=True, allow_nan=True)


def store_rows(con: sqlite3.Connection, rows: list[dict],
               sweep_hash: str | None = None) -> list[dict]:
    """Insert the rows that are not stored yet, in one transaction; return those.

    Parameters
    ----------
    con : sqlite3.Connection
        An open results file (see :func:`connect`).
    rows : list of dict
        Rows from :func:`halfcar_mj.sweep.run_batch`.
    sweep_hash : str or None
        Definition hash of the sweep the rows belong to (linked in ``sweep_runs``).
    """
    sql = (f"INSERT OR IGNORE INTO runs ({', '.join(COLUMNS)}) VALUES "
           f"({', '.join('?' * len(COLUMNS))})")
    inserted = []
    with con:
        for r in rows:
            cur = con.execute(sql, (
                r["key"], r["status"], r["controller"], _dump(r["spec"]), _dump(r["metrics"]),
                r["error"], r["seconds"], r["finished_at"], r.get("sweep"), r.get("case_id"),
                r.get("worker"), r.get("cpu_seconds"), r.get("engine"),
                r.get("engine_deviation")))
            if cur.rowcount == 1:
                inserted.append(r)
        if sweep_hash is not None:
            _link(con, sweep_hash, (r["key"] for r in rows))
    return inserted


def _link(con: sqlite3.Connection, sweep_hash: str, keys: Iterable[str]) -> None:
    con.executemany("INSERT OR IGNORE INTO sweep_runs (sweep_hash, key) "
                    "SELECT ?, key FROM runs WHERE key = ?", ((sweep_hash, k) for k in keys))


def link(con: sqlite3.Connection, sweep_hash: str, keys: Iterable[str]) -> None:
    """Record that the stored runs ``keys`` belong to sweep ``sweep_hash`` (and commit).

    Parameters
    ----------
    con : sqlite3.Connection
        An open results file.
    sweep_hash : str
        Definition hash of the sweep.
    keys : iterable of str
        Run keys; keys not stored are skipped.
    """
    with con:
        _link(con, sweep_hash, keys)


def stored_keys(con: sqlite3.Connection) -> set[str]:
    """Keys of the runs already in a results file.

    Parameters
    ----------
    con : sqlite3.Connection
        An open results file (see :func:`connect`).
    """
    return {k for (k,) in con.execute("SELECT key FROM runs")}


def record_sweep(con: sqlite3.Connection, sweep, add: bool = False) -> bool:
    """Store the sweep's definition, or refuse a file that holds another sweep.

    A file without recorded definitions (new, or written before they were
    recorded) takes the definition. A file that holds other definitions takes it
    only with ``add``: it is then a separate sweep of the same file.

    Parameters
    ----------
    con : sqlite3.Connection
        An open results file (under :func:`writer_lock`).
    sweep : halfcar_mj.sweep.Sweep
        The parsed sweep (its ``definition``, ``text``, ``name`` and ``source``).
    add : bool
        Accept a definition that differs from the stored ones.

    Returns
    -------
    bool
        True when the definition was new to the file.

    Raises
    ------
    HalfcarError
        When the file holds other definitions and ``add`` is False.
    """
    h = sweep.definition_hash
    known = con.execute("SELECT hash, name FROM sweeps ORDER BY rowid").fetchall()
    if any(k == h for k, _ in known):
        return False
    if known and not add:
        names = ", ".join(f"{n!r} ({k[:12]})" for k, n in known)
        path = con.execute("PRAGMA database_list").fetchone()[2]
        raise HalfcarError(f"{path} holds other sweep definitions ({names}) than "
                           f"{sweep.source} ({h[:12]}); pass --add to store it as a separate "
                           f"sweep, or use another --out")
    with con:
        con.execute("INSERT INTO sweeps (hash, name, definition, text, source, created_at) "
                    "VALUES (?, ?, ?, ?, ?, ?)",
                    (h, sweep.name, sweep.definition, sweep.text, sweep.source,
                     datetime.now(UTC).isoformat(timespec="seconds")))
    return True


def read_sweeps(path) -> list[dict]:
    """The sweep definitions stored in a results file, oldest first.

    Each is a dict with ``hash``, ``name``, ``definition``, ``text``, ``source``,
    ``created_at`` and ``keys`` (the set of its stored run keys).

    Parameters
    ----------
    path : str or os.PathLike
        An existing SQLite results file.
    """
    with contextlib.closing(connect(path, create=False)) as con:
        if not _has_table(con, "sweeps"):
            return []
        cols = ("hash", "name", "definition", "text", "source", "created_at")
        out = [dict(zip(cols, row)) for row in
               con.execute(f"SELECT {', '.join(cols)} FROM sweeps ORDER BY rowid")]
        for s in out:
            s["keys"] = {k for (k,) in con.execute(
                "SELECT key FROM sweep_runs WHERE sweep_hash = ?", (s["hash"],))}
    return out


def read_runs(path) -> list[dict]:
    """Every stored run as a dict (``spec`` and ``metrics`` decoded), in insertion order.

    Parameters
    ----------
    path : str or os.PathLike
        An existing SQLite results file.
    """
    rows = []
    with contextlib.closing(connect(path, create=False)) as con:
        for values in con.execute(f"SELECT {', '.join(COLUMNS)} FROM runs ORDER BY rowid"):
            row = dict(zip(COLUMNS, values))
            row["spec"] = json.loads(row["spec"]) if row["spec"] else {}
            row["metrics"] = json.loads(row["metrics"]) if row["metrics"] else None
            rows.append(row)
    return rows
