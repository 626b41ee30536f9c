"""The one progress bar of the package: tqdm on stderr, shown only on a terminal."""

from __future__ import annotations

import contextlib
import shutil
import sys
from collections.abc import Iterator
from typing import Any


@contextlib.contextmanager
def progress(total: int | None, desc: str, unit: str = "it", quiet: bool = False) -> Iterator[Any]:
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
    """
    from tqdm import tqdm

    # A pseudo-terminal may report a 0 x 0 size; tqdm then hides the bar.
    cols, rows = shutil.get_terminal_size((100, 20))
    bar = tqdm(total=total, desc=desc, unit=unit, ncols=cols, nrows=rows,
               disable=quiet or not sys.stderr.isatty(), file=sys.stderr)
    try:
        yield bar
    finally:
        bar.close()
