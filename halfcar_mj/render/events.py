"""Road events of a run: when the frontmost corner meets a bump, a pothole, a step."""

from __future__ import annotations

import numpy as np

from halfcar_mj.render.display import result_layout

__all__ = ["event_times", "road_events"]


def road_events(result) -> list[float]:
    """Times (s) at which the frontmost corner reaches each road event of the run.

    Events are the feature starts recorded in the road's ``info``: a bump, a
    pothole, a step, the start of a sine or chirp. Random (ISO 8608) and flat
    roads have none. The frontmost corner is the one with the largest x in the
    vehicle's layout (the front axle; the CG for the quarter and roll cars).

    Parameters
    ----------
    result : SimResult
        The run.

    Returns
    -------
    list of float
    """
    road = result.road_profile
    info = getattr(road, "info", None) or {}
    if info.get("kind") not in ("bump", "pothole", "step", "sine", "chirp"):
        return []
    start = float(info.get("start", np.nan))
    front = np.asarray(result.s_cg) + float(np.max(result_layout(result).corner_x))
    hit = np.flatnonzero(front >= start)
    if not np.isfinite(start) or hit.size == 0:
        return []
    return [float(result.t[hit[0]])]


def event_times(results) -> list[float]:
    """The road events of all ``results``, each time once, in increasing order (s).

    Parameters
    ----------
    results : list of SimResult
        The runs.
    """
    return sorted({t for r in results for t in road_events(r)})
