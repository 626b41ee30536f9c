"""Markdown tables and number cells: one formatter for every report of the package.

``num(v)`` prints a number with 4 significant digits (``%.4g``), ``inf`` /
``-inf`` / ``nan`` for non-finite values and ``-`` for None; ``-0`` never
appears. ``table(header, rows)`` returns the lines of a GitHub markdown table;
a ``|`` inside a cell (as in ``|u|``) is escaped so it cannot split the cell.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Sequence
from typing import Any

__all__ = ["num", "cell", "row", "table"]


def num(value: Any, digits: int = 4) -> str:
    """A number as text with ``digits`` significant digits (``%.4g`` by default).

    Parameters
    ----------
    value : float, int, numpy scalar or None
        The number.
    digits : int
        Significant digits.

    Returns
    -------
    str
        ``"-"`` for None, ``"inf"``, ``"-inf"`` or ``"nan"`` for non-finite values.
    """
    if value is None:
        return "-"
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return str(value)
    v = float(value)
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    text = f"{v:.{digits}g}"
    return "0" if text in ("-0", "0") else text


def cell(value: Any) -> str:
    """One table cell: numbers through :func:`num`, text as given, ``|`` escaped.

    Parameters
    ----------
    value : Any
        Number, None or text.
    """
    is_num = value is None or (isinstance(value, numbers.Real) and not isinstance(value, bool))
    text = num(value) if is_num else str(value)
    return text.replace("|", "\\|")


def row(*cells: Any) -> str:
    """One markdown table row of the given ``*cells`` (each through :func:`cell`)."""
    return "| " + " | ".join(cell(c) for c in cells) + " |"


def table(header: Sequence[Any], rows: Iterable[Sequence[Any]]) -> list[str]:
    """The lines of a markdown table: header, separator, one line per row.

    Parameters
    ----------
    header : sequence
        Column titles.
    rows : iterable of sequences
        Cells of each row, as many as the header.

    Returns
    -------
    list of str
    """
    lines = [row(*header), "|" + "---|" * len(header)]
    for cells in rows:
        cells = list(cells)
        if len(cells) != len(header):
            raise ValueError(f"a table row has {len(cells)} cells, the header {len(header)}")
        lines.append(row(*cells))
    return lines
