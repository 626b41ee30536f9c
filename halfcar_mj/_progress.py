"""The one progress display of the package, on stderr, shown only on a terminal.

Two forms, both off under ``quiet`` and when stderr is not a terminal (a pipe,
a file, a CI log):

- :func:`progress`, a tqdm bar for a wait counted in items (runs, frames,
  optimiser evaluations);
- :func:`status`, one status line for a wait that cannot be counted (a Dask
  cluster starting, an H-infinity design): ``"halfcar: starting 2 Dask
  workers ..."``, then ``" done (3.1 s)"`` on the same line.

Tests pass ``stream`` (any object with ``write``, ``flush`` and ``isatty``) to
see what a terminal would show.
"""

from __future__ import annotations

import contextlib
import contextvars
import multiprocessing
import shutil
import sys
import time
from collections.abc import Iterator
from typing import Any, TextIO

#: Set by :func:`quiet_scope` (the command line's ``--quiet``) for everything
#: that runs inside it, designs deep in the library included.
_QUIET: contextvars.ContextVar[bool] = contextvars.ContextVar("halfcar_quiet", default=False)
#: True inside a shown :func:`status` (a nested one stays silent: one line at a time).
_OPEN: contextvars.ContextVar[bool] = contextvars.ContextVar("halfcar_status", default=False)


@contextlib.contextmanager
def quiet_scope(quiet: bool = True) -> Iterator[None]:
    """Silence (or not) every progress display inside the block.

    Parameters
    ----------
    quiet : bool
        True: nothing is shown inside the block.
    """
    token = _QUIET.set(bool(quiet))
    try:
        yield
    finally:
        _QUIET.reset(token)


def shown(quiet: bool = False, stream: TextIO | None = None) -> bool:
    """True when progress is shown: not quiet, in the main process, on a terminal.

    Worker processes (Dask, multiprocessing) show nothing: their stderr may be
    the same terminal, where the main process draws its bar.

    Parameters
    ----------
    quiet : bool
        The ``--quiet`` flag.
    stream : file-like, optional
        Where progress goes (default: ``sys.stderr``).
    """
    if quiet or _QUIET.get() or multiprocessing.parent_process() is not None:
        return False
    stream = sys.stderr if stream is None else stream
    isatty = getattr(stream, "isatty", None)
    return bool(isatty and isatty())


@contextlib.contextmanager
def progress(total: int | None, desc: str, unit: str = "it", quiet: bool = False,
             stream: TextIO | None = None) -> Iterator[Any]:
    """Yield a tqdm bar on stderr (disabled when ``quiet`` or stderr is not a terminal).

    Parameters
    ----------
    total : int or None
        Expected number of items (None: unknown).
    desc : str
        Label in front of the bar.
    unit : str
        Name of one item (``"run"``, ``"frame"``).
    quiet : bool
        Show nothing.
    stream : file-like, optional
        Where the bar goes (default: ``sys.stderr``).
    """
    from tqdm import tqdm  # lazy: only a command that waits needs it

    stream = sys.stderr if stream is None else stream
    # A pseudo-terminal may report a 0 x 0 size; tqdm then hides the bar.
    cols, rows = shutil.get_terminal_size((100, 20))
    bar = tqdm(total=total, desc=desc, unit=unit, ncols=cols, nrows=rows,
               disable=not shown(quiet, stream), file=stream)
    try:
        yield bar
    finally:
        bar.close()


@contextlib.contextmanager
def status(text: str, quiet: bool = False, stream: TextIO | None = None) -> Iterator[None]:
    """Show ``halfcar: TEXT ...`` while the block runs, then `` done (T s)`` or `` failed``.

    Parameters
    ----------
    text : str
        What is being waited for (``"designing hinf for the full car"``). Inside
        another shown status nothing more is printed.
    quiet : bool
        Show nothing.
    stream : file-like, optional
        Where the line goes (default: ``sys.stderr``).
    """
    stream = sys.stderr if stream is None else stream
    if not shown(quiet, stream) or _OPEN.get():
        yield
        return
    stream.write(f"halfcar: {text} ...")
    stream.flush()
    t0 = time.perf_counter()
    ok = False
    token = _OPEN.set(True)
    try:
        yield
        ok = True
    finally:
        _OPEN.reset(token)
        end = f" done ({time.perf_counter() - t0:.1f} s)" if ok else " failed"
        stream.write(end + "\n")
        stream.flush()
