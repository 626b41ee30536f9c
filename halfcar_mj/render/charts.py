"""Live strip charts: the static plot drawn once, only the cursor per frame.

Bounce z_c (mm), pitch (mrad, when the vehicle has it), roll (mrad, when the
vehicle has it) and the actuator forces (kN, one line style per corner, named
in the chart's title: ``f -  r --``) against time, one colour per run (its
pane colour). With ``reference`` runs (one per run: the same controllers on
the linear plant, for a nonlinear scenario) their traces are drawn faint in
the same colours under the runs', and the first chart's title says so.
:meth:`StripChart.paste` copies the static image into the frame and draws a
cursor at the frame's time.
"""

from __future__ import annotations

import numpy as np

#: Pane colours (matplotlib's tab10), as RGB in 0..255.
COLOURS = np.array([[31, 119, 180], [255, 127, 14], [44, 160, 44], [214, 39, 40],
                    [148, 103, 189], [140, 86, 75], [227, 119, 194], [127, 127, 127]],
                   dtype=np.uint8)
CURSOR_RGB = np.array([20, 20, 20], dtype=np.uint8)
_MAX_POINTS = 2000
#: Opacity of a reference run's traces.
REFERENCE_ALPHA: float = 0.45
#: Line style of each corner's force (corner order), with its key in the title.
_STYLES = ("-", "--", ":", "-.")


def corner_tag(corner: str) -> str:
    """Short tag of a corner name: ``front`` -> ``f``, ``rear_left`` -> ``rl``, ``""`` -> ``""``.

    Parameters
    ----------
    corner : str
        Corner name of the vehicle's layout.
    """
    return "".join(part[0] for part in corner.split("_") if part)


def force_name(corner: str) -> str:
    """Overlay name of a corner's actuator force: ``u_f``, ``u_rl``; ``u`` for one corner.

    Parameters
    ----------
    corner : str
        Corner name of the vehicle's layout.
    """
    tag = corner_tag(corner)
    return f"u_{tag}" if tag else "u"


def _quantities(results) -> list[tuple[str, list]]:
    # lazy: render.display (MuJoCo's scene) only when a chart is drawn
    from halfcar_mj.render.display import result_layout

    rows = [("bounce z_c (mm)", [r.z_c * 1e3 for r in results])]
    if all(r.phi is not None for r in results):
        rows.append(("pitch (mrad)", [np.asarray(r.phi) * 1e3 for r in results]))
    if all(getattr(r, "roll", None) is not None for r in results):
        rows.append(("roll (mrad)", [np.asarray(r.roll) * 1e3 for r in results]))
    corners = result_layout(results[0]).corner_names
    title = "force (kN)"
    if len(corners) > 1:
        title += "  " + "  ".join(f"{corner_tag(c)} {_STYLES[i % len(_STYLES)]}"
                                  for i, c in enumerate(corners))
    rows.append((title, [np.asarray(r.u).reshape(len(r.t), -1) / 1e3 for r in results]))
    return rows


def _draw(ax, results, series, span: float, alpha: float) -> None:
    """One chart's lines: each run's series in its colour, up to ``span`` s."""
    for i, y in enumerate(series):
        r = results[i]
        k = r.t <= span + r.dt
        t = r.t[k]
        y = np.asarray(y)[k]
        step = max(1, len(t) // _MAX_POINTS)
        colour = COLOURS[i % len(COLOURS)] / 255.0
        if y.ndim == 2:
            for j in range(y.shape[1]):
                ax.plot(t[::step], y[::step, j], color=colour, lw=1.0 if j == 0 else 0.8,
                        ls=_STYLES[j % len(_STYLES)], alpha=alpha)
        else:
            ax.plot(t[::step], y[::step], color=colour, lw=1.0, alpha=alpha)


class StripChart:
    """The static strip chart of some runs, as an image, with a cursor per frame.

    Parameters
    ----------
    results : list of SimResult
        One line per run (in :data:`COLOURS` order) in every chart.
    size : (int, int)
        Image (width, height) in pixels.
    span : float
        Simulated time shown on the x axis, 0..span s.
    vertical : bool
        Stack the charts in one column (beside the 3D view) rather than one row.
    reference : list of SimResult, optional
        One run per run of ``results`` (the same controller on another plant),
        drawn faint in the same colour; ``reference_label`` names it in the
        first chart's title.
    reference_label : str
        What the reference runs are (default ``"linear plant"``).
    """

    def __init__(self, results, size: tuple[int, int], span: float, vertical: bool,
                 reference=None, reference_label: str = "linear plant") -> None:
        # lazy: matplotlib is heavy and only the figures need it
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        w, h = size
        dpi = 100.0
        rows = _quantities(results)
        ref_rows = None if reference is None else _quantities(list(reference))
        if ref_rows is not None:
            rows[0] = (f"{rows[0][0]}  faint: {reference_label}", rows[0][1])
        n = len(rows)
        font = max(6.0, min(10.0, (h / n if vertical else h) / 18.0, w / (45.0 if vertical
                                                                           else 45.0 * n)))
        fig = Figure(figsize=(w / dpi, h / dpi), dpi=dpi, facecolor="white")
        canvas = FigureCanvasAgg(fig)  # the Agg canvas has buffer_rgba
        shape = (n, 1) if vertical else (1, n)
        axes = fig.subplots(*shape, squeeze=False).ravel()
        for row, (ax, (title, series)) in enumerate(zip(axes, rows)):
            if ref_rows is not None:
                _draw(ax, list(reference), ref_rows[row][1], span, REFERENCE_ALPHA)
            _draw(ax, results, series, span, 1.0)
            ax.set_xlim(0.0, span)
            ax.set_title(title, fontsize=font, pad=2)
            ax.tick_params(labelsize=font * 0.85, length=2, pad=1)
            ax.grid(True, lw=0.4, alpha=0.5)
            ax.margins(x=0)
        axes[-1 if vertical else 0].set_xlabel("t (s)", fontsize=font * 0.85, labelpad=1)
        fig.tight_layout(pad=0.3, h_pad=0.2, w_pad=0.4)
        canvas.draw()
        self.image = np.asarray(canvas.buffer_rgba())[:h, :w, :3].copy()
        self.span = float(span)
        # Plot areas in image pixels: (row0, row1, col0, col1), rows from the top.
        self.areas = []
        for ax in axes:
            x0, y0, x1, y1 = ax.get_window_extent().extents
            self.areas.append((int(round(h - y1)), int(round(h - y0)), float(x0), float(x1)))

    def column(self, t: float, area: int = 0) -> int:
        """Image column of the cursor at time t (s) in plot area ``area``."""
        _, _, x0, x1 = self.areas[area]
        frac = min(max(t / self.span, 0.0), 1.0) if self.span > 0 else 0.0
        return int(round(x0 + frac * (x1 - x0)))

    def paste(self, region: np.ndarray, t: float) -> None:
        """Copy the static chart into ``region`` (H, W, 3) and draw the cursor at t (s)."""
        region[:] = self.image
        for i, (r0, r1, _, _) in enumerate(self.areas):
            c = self.column(t, i)
            region[r0:r1, max(c - 1, 0) : c + 1] = CURSOR_RGB
