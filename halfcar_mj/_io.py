"""Atomic outputs: a file or a folder of files appears complete or not at all.

Every writer in the package goes through :func:`atomic_path` (one file) or
:func:`staged_dir` (several files that belong together). A failure, Ctrl-C or
SIGTERM leaves no partial file and an older output untouched.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from halfcar_mj.errors import HalfcarError

__all__ = ["atomic_path", "json_text", "write_json", "write_text", "staged_dir", "temp_name",
           "terminate_as_interrupt"]


def temp_name(path: Path) -> Path:
    """Hidden temporary name next to ``path`` (same folder, so rename is atomic)."""
    return path.with_name(f".{path.name}.{os.getpid()}.part")


@contextlib.contextmanager
def atomic_path(path: str | Path, error: type[Exception] = HalfcarError) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; rename it to ``path`` when the body succeeds.

    Raises ``error("cannot write PATH: REASON")`` (one line) when the folder is
    missing or not writable, or ``path``'s parent is a file.

    Parameters
    ----------
    path : str or Path
        The file to write.
    error : type
        Exception class for a failed write.
    """
    path = Path(path)
    tmp = temp_name(path)
    try:
        with terminate_as_interrupt():
            yield tmp
            os.replace(tmp, path)
    except OSError as exc:
        raise error(f"cannot write {path}: {exc.strerror or exc}") from None
    finally:
        with contextlib.suppress(OSError):
            tmp.unlink(missing_ok=True)


def write_text(path: str | Path, text: str, error: type[Exception] = HalfcarError) -> Path:
    """Write ``text`` to ``path`` atomically; return the path.

    Parameters
    ----------
    path : str or Path
    text : str
    error : type
        Exception class for a failed write.
    """
    path = Path(path)
    with atomic_path(path, error) as tmp:
        tmp.write_text(text)
    return path


def _plain(obj: Any) -> Any:
    """numpy scalars and arrays as Python numbers and lists (``json`` knows neither).

    Duck-typed (``tolist``), so that this module does not import numpy.
    """
    if type(obj).__module__ == "numpy" and hasattr(obj, "tolist"):
        return obj.tolist()
    raise TypeError(f"Object of type {type(obj).__name__} is not JSON serializable")


def json_text(data: Any, *, compact: bool = False, canonical: bool = False,
              allow_nan: bool = False) -> str:
    """The package's one JSON encoding of ``data`` (NaN and infinities refused unless asked).

    Three forms, one encoder: the default is the file form (indented by 2,
    ending in a newline, numpy scalars and arrays written as numbers and
    lists); ``compact`` drops the spaces and the newline (a value stored in a
    database column); ``canonical`` also sorts the keys and writes any other
    object (a TOML date) as its text, for hashing: its output must never change.

    Parameters
    ----------
    data : Any
        JSON-serialisable (numpy values allowed).
    compact : bool
        One line, no spaces.
    canonical : bool
        Sorted keys, no spaces, unknown objects as ``str(obj)``.
    allow_nan : bool
        Write NaN and infinities as ``NaN`` / ``Infinity`` (Python's reader takes
        them back; strict JSON readers do not): only for the package's own stores.
    """
    if canonical:
        return json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False,
                          default=str)
    if compact:
        return json.dumps(data, separators=(",", ":"), allow_nan=allow_nan, default=_plain)
    return json.dumps(data, indent=2, allow_nan=allow_nan, default=_plain) + "\n"


def write_json(path: str | Path, data: Any, error: type[Exception] = HalfcarError) -> Path:
    """Write ``data`` as indented JSON (:func:`json_text`) atomically; return the path.

    Parameters
    ----------
    path : str or Path
    data : Any
        JSON-serialisable (numpy values allowed; no NaN).
    error : type
        Exception class for a failed write.
    """
    return write_text(path, json_text(data), error)


@contextlib.contextmanager
def staged_dir(out: str | Path, error: type[Exception] = HalfcarError) -> Iterator[Path]:
    """Yield a staging folder; on success move each file in it into ``out``.

    Files are moved one by one with atomic renames, so each output file is
    complete; a failure leaves ``out`` as it was and removes the staging folder.

    Parameters
    ----------
    out : str or Path
        The output folder (made if missing).
    error : type
        Exception class for a failed write.
    """
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        stage = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".part", dir=out.parent))
    except OSError as exc:
        raise error(f"cannot write {out}: {exc.strerror or exc}") from None
    try:
        with terminate_as_interrupt():
            yield stage
            for item in sorted(stage.rglob("*")):
                if item.is_file():
                    dest = out / item.relative_to(stage)
                    dest.parent.mkdir(parents=True, exist_ok=True)
                    os.replace(item, dest)
    except OSError as exc:
        raise error(f"cannot write {out}: {exc.strerror or exc}") from None
    finally:
        shutil.rmtree(stage, ignore_errors=True)


@contextlib.contextmanager
def terminate_as_interrupt() -> Iterator[None]:
    """Turn SIGTERM into KeyboardInterrupt inside the block (main thread only).

    So ``finally`` clauses run and temporary files are removed when a job is killed
    politely. Outside the main thread (Dask workers) it does nothing.
    """
    try:
        previous = signal.getsignal(signal.SIGTERM)
        if previous not in (signal.SIG_DFL, None):
            yield
            return

        def _raise(signum, frame):
            raise KeyboardInterrupt

        signal.signal(signal.SIGTERM, _raise)
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
