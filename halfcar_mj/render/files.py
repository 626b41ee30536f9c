"""Runs rendered to files: render_video, render_compare, compare_video and poster."""

from __future__ import annotations

from functools import partial
from pathlib import Path

from halfcar_mj.render import video
from halfcar_mj.render.arrays import compositor, plan_runs, single_label
from halfcar_mj.render.events import event_times
from halfcar_mj.render.options import VideoOptions, options_from

__all__ = ["compare_video", "poster", "render_compare", "render_video"]


def _render_file(results, out, options: VideoOptions, labels, desc: str,
                 reference=None) -> Path:
    """Check everything (the output folder too), then render the runs to ``out``."""
    plan = plan_runs(results, options, labels)
    video.check_out(out, options.format)
    make = partial(compositor, reference=reference)
    return video.write_video(video.iter_plan(plan, make, desc), out, options.fps,
                             quality=options.quality, format=options.format)


def render_video(result, out, options: VideoOptions | None = None, *,
                 label: str | None = None, **changes) -> Path:
    """Render one run to a video file at ``out`` and return its path.

    Every option is checked (and the output folder probed) before rendering.
    A progress bar is drawn on stderr when it is a terminal and not ``quiet``.

    Parameters
    ----------
    result : SimResult
        The run to replay.
    out : str or Path
        File to write, with the suffix of ``options.format`` (``.mp4`` by default).
    options : VideoOptions, optional
        The look of the video.
    label : str, optional
        Text of the label (default: the controller's name).
    **changes
        Fields of :class:`VideoOptions` to change.

    Returns
    -------
    Path
    """
    return _render_file([result], out, options_from(options, changes),
                        single_label(result, label), "rendering")


def render_compare(results, out, options: VideoOptions | None = None, *, labels=None,
                   reference=None, **changes) -> Path:
    """Render several runs (same road, same instants) as panes of one video.

    Parameters
    ----------
    results : list of SimResult
        Runs on the same road, one pane each.
    out : str or Path
        File to write, with the suffix of ``options.format``.
    options : VideoOptions, optional
        The look of the video; the whole video is ``width`` x ``height``.
    labels : list of str, optional
        One label per pane (default: each run's controller name).
    reference : list of SimResult, optional
        One run per pane, drawn faint in the charts (the same controllers on
        the linear plant).
    **changes
        Fields of :class:`VideoOptions` to change.

    Returns
    -------
    Path
    """
    return _render_file(results, out, options_from(options, changes), labels,
                        "rendering panes", reference)


def compare_video(results, out, options, reference=None) -> Path:
    """``halfcar compare --video``: the runs side by side.

    Parameters
    ----------
    results : list of SimResult
        Runs on the same road, one pane each.
    out : str or Path
        File to write.
    options : VideoOptions or object
        The look of the video; an object with some of its field names as
        attributes (such as parsed CLI flags) is accepted too.
    reference : list of SimResult, optional
        One run per pane, drawn faint in the charts: on a nonlinear scenario,
        the same controllers on the linear plant.

    Returns
    -------
    Path
    """
    return render_compare(results, out, VideoOptions.from_attrs(options), reference=reference)


def poster(results, path, options: VideoOptions | None = None, *, labels=None,
           reference=None, **changes) -> Path:
    """Write a PNG of the moment the frontmost corner meets the first road event.

    On a road without events (random or flat), the middle of the run is shown.

    Parameters
    ----------
    results : SimResult or list of SimResult
        One pane each, as in :func:`render_compare`.
    path : str or Path
        ``.png`` file to write.
    options : VideoOptions, optional
        The look of the frame (``fps``, ``seconds`` and ``slowmo`` do not matter).
    labels : list of str, optional
        One label per pane (default: each run's controller name).
    reference : list of SimResult, optional
        One run per pane, drawn faint in the charts (as in :func:`compare_video`).
    **changes
        Fields of :class:`VideoOptions` to change.

    Returns
    -------
    Path
    """
    opts = options_from(options, changes)
    results = video.check_results(results)
    plan = video.plan(results, opts.replace(slowmo=False), labels)
    events = event_times(results)
    span = min(r.duration for r in results)
    t = events[0] + 0.15 if events else span / 2
    t = min(t, span - min(r.dt for r in results))
    comp = compositor(plan, reference)
    try:
        image = comp.frame(t)
    finally:
        comp.close()
    return video.write_png(image, path)
