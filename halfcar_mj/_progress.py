"""One progress bar for the package: tqdm on stderr, shown only on a terminal."""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator


def wanted(quiet: bool) -> bool:
    """True when a bar should be drawn: not ``quiet`` and stderr is a terminal."""
    return not quiet and sys.stderr.isatty()


@contextlib.contextmanager
def progress(total: int, desc: str, unit: str = "it", *, quiet: bool = False
             ) -> Iterator[Callable[[int], None]]:
    """Yield ``update(n)``; draw a tqdm bar on stderr unless quiet or not a terminal.

    Parameters
    ----------
    total : int
        Number of steps expected.
    desc : str
        Text before the bar.
    unit : str
        Name of one step.
    quiet : bool
        Draw nothing.
    """
    if not wanted(quiet):
        yield lambda n=1: None
        return
    from tqdm import tqdm

    bar = tqdm(total=total, desc=desc, unit=unit, leave=False, file=sys.stderr)
    try:
        yield bar.update
    finally:
        bar.close()
