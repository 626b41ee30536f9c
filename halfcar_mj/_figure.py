"""One figure style for every plot of the package (matplotlib object-oriented API).

No pyplot, no global backend: a :class:`matplotlib.figure.Figure` is made and
saved directly, so plotting never changes the caller's matplotlib state and
works headless. Margins are fixed (constrained layout costs more than the
drawing itself); axes get a light grid.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["figure", "save", "log_limits", "WIDTH", "DPI"]

#: Figure width in inches.
WIDTH: float = 10.0
#: Resolution of saved PNGs, dots per inch.
DPI: int = 100


def figure(rows: int = 1, cols: int = 1, height: float = 3.6, width: float = WIDTH,
           sharex: bool = True):
    """A figure with ``rows`` x ``cols`` gridded axes.

    Parameters
    ----------
    rows, cols : int
        Grid of axes.
    height, width : float
        Figure size in inches.
    sharex : bool
        Share the x axis between the axes.

    Returns
    -------
    (Figure, numpy.ndarray of Axes)
        The axes flattened in row order.
    """
    # lazy: matplotlib is heavy and only the figures need it
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height))
    fig.subplots_adjust(left=0.09 if cols == 1 else 0.08, right=0.98,
                        bottom=0.75 / height, top=1 - 0.45 / height,
                        hspace=0.12 if sharex else 0.45, wspace=0.25)
    axes = fig.subplots(rows, cols, sharex=sharex, squeeze=False).ravel()
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
    return fig, axes


def save(fig, path: str | Path, dpi: int = DPI) -> Path:
    """Write ``fig`` as PNG to ``path`` (an exact path, no suffix added); return it.

    Parameters
    ----------
    fig : Figure
        The figure.
    path : str or Path
        PNG file to write.
    dpi : int
        Resolution, dots per inch.
    """
    path = Path(path)
    fig.savefig(path, dpi=dpi, format="png")
    return path


def log_limits(values, decades: float = 24.0) -> tuple[float, float] | None:
    """Limits of a log axis that show every positive value of the data.

    The lower limit is the decade below the smallest positive value, but at most
    ``decades`` below the largest: rounding noise far below the signal would
    otherwise squash it (a squared quantity in double precision is noise some
    30 decades below its peak, so 24 decades cut no signal). The upper limit is
    the decade above the largest.

    Parameters
    ----------
    values : iterable of array_like
        The plotted data (non-positive and non-finite values are ignored).
    decades : float
        Largest span of the axis in decades.

    Returns
    -------
    (float, float) or None
        None when no value is positive.
    """
    pos = [np.asarray(v, dtype=float) for v in values]
    pos = [v[np.isfinite(v) & (v > 0)] for v in pos]
    pos = [v for v in pos if v.size]
    if not pos:
        return None
    lo = min(float(v.min()) for v in pos)
    hi = max(float(v.max()) for v in pos)
    top = 10.0 ** np.ceil(np.log10(hi) + 1e-12)
    bottom = max(10.0 ** np.floor(np.log10(lo)), top * 10.0 ** -decades)
    return float(bottom), float(top)
