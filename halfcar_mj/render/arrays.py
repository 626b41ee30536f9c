"""Frames of runs as arrays, one at a time or all: iter_frames, frames, compare_frames.

:func:`plan_runs` and :func:`compositor` are the steps that every entry point
of :mod:`halfcar_mj.render` shares: check the runs and options and fix each
frame's time, then draw.
"""

from __future__ import annotations

from collections.abc import Iterator
from functools import partial

import numpy as np

from halfcar_mj.render import video
from halfcar_mj.render.compositor import Compositor
from halfcar_mj.render.events import event_times
from halfcar_mj.render.options import VideoOptions, options_from

__all__ = ["compare_frames", "compositor", "frames", "iter_frames", "plan_runs", "single_label"]


def plan_runs(results, options: VideoOptions, labels, in_memory: bool = False) -> video.Plan:
    """:func:`halfcar_mj.render.video.plan` of ``results``, with their road events.

    ``options``, ``labels`` and ``in_memory`` are passed on as they are; the road
    events (:func:`~halfcar_mj.render.events.event_times`) place the slow motion.
    """
    results = video.check_results(results)
    return video.plan(results, options, labels, in_memory=in_memory,
                      events=event_times(results))


def compositor(plan: video.Plan, reference=None) -> Compositor:
    """The compositor that draws the frames of ``plan`` (the caller closes it).

    Parameters
    ----------
    plan : Plan
        A checked plan.
    reference : list of SimResult, optional
        One run per pane, drawn faint in the charts (the linear plant's).
    """
    return Compositor(plan.results, plan.labels, plan.options, plan.span, reference)


def single_label(result, label: str | None) -> list[str]:
    """The one pane's label: ``label``, else the run's controller name.

    Parameters
    ----------
    result : SimResult
        The run.
    label : str or None
        The label asked for.
    """
    return [result.controller if label is None else label]


def iter_frames(result, options: VideoOptions | None = None, *, label: str | None = None,
                **changes) -> Iterator[np.ndarray]:
    """Yield the video frames of one run, each a new (H, W, 3) uint8 array.

    The options are checked when this is called, before the first frame is drawn.

    Parameters
    ----------
    result : SimResult
        The run to replay.
    options : VideoOptions, optional
        The look of the video (default ``VideoOptions()``).
    label : str, optional
        Text of the label, top right (default: the controller's name).
    **changes
        Fields of :class:`VideoOptions` to change (``width=320, fps=10``).

    Returns
    -------
    Iterator of numpy.ndarray
        (height, width, 3) uint8 frames.
    """
    opts = options_from(options, changes)
    plan = plan_runs([result], opts, single_label(result, label))
    return video.iter_plan(plan, compositor)


def frames(result, options: VideoOptions | None = None, *, label: str | None = None,
           **changes) -> np.ndarray:
    """Render one run to an array of frames.

    Parameters
    ----------
    result : SimResult
        The run to replay.
    options : VideoOptions, optional
        The look of the video (default ``VideoOptions()``).
    label : str, optional
        Text of the label (default: the controller's name).
    **changes
        Fields of :class:`VideoOptions` to change.

    Returns
    -------
    numpy.ndarray
        (F, height, width, 3) uint8, F = floor(seconds * fps) (at least 1) without
        slow motion; ``mediapy.show_video(frames(r), fps=fps)`` plays it.
    """
    opts = options_from(options, changes)
    plan = plan_runs([result], opts, single_label(result, label), in_memory=True)
    return np.stack(list(video.iter_plan(plan, compositor)))


def compare_frames(results, options: VideoOptions | None = None, *, labels=None,
                   reference=None, **changes) -> np.ndarray:
    """The frames of :func:`render_compare` as an (F, H, W, 3) uint8 array.

    Parameters
    ----------
    results : list of SimResult
        Runs on the same road, one pane each.
    options : VideoOptions, optional
        The look of the video; the whole frame is ``width`` x ``height``.
    labels : list of str, optional
        One label per pane (default: each run's controller name).
    reference : list of SimResult, optional
        One run per pane, drawn faint in the charts (the same controllers on
        the linear plant).
    **changes
        Fields of :class:`VideoOptions` to change.

    Returns
    -------
    numpy.ndarray
    """
    opts = options_from(options, changes)
    plan = plan_runs(results, opts, labels, in_memory=True)
    return np.stack(list(video.iter_plan(plan, partial(compositor, reference=reference))))
