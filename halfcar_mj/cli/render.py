"""``halfcar render``: simulate one controller on a scenario and write its video."""

from __future__ import annotations

import argparse

from halfcar_mj.cli._video import add_video_args, video_options


def register(sub) -> None:
    """Add the ``render`` sub-command."""
    p = sub.add_parser("render", help="render one run to an MP4 (or GIF / WebP)")
    p.add_argument("--scenario", default="seed")
    p.add_argument("--controller", default="lqr")
    p.add_argument("--out", default="out/run.mp4", help="video file to write")
    add_video_args(p, formats=True)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Check every option and the output, simulate, render; print the path(s).

    With ``--seconds`` only that much is simulated (the run is deterministic,
    so this is the full run cut short).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command-line flags.
    """
    from halfcar_mj import render
    from halfcar_mj.render import video
    from halfcar_mj.scenario import load_scenario
    from halfcar_mj.simulate import simulate

    options = video_options(args)
    video.check_out(args.out, options.format)
    if args.poster:
        video.check_png(args.poster)
    scenario = load_scenario(args.scenario)
    duration = None if options.seconds is None else min(options.seconds, scenario.duration)
    # Frame count and time estimate before simulating (the run's span bounds the video).
    times, _ = video.frame_times(duration or scenario.duration, options.fps)
    video.check_budget(len(times), options)
    result = simulate(args.controller, args.scenario, duration=duration)
    path = render.render_video(result, args.out, options)
    print(path)
    if args.poster:
        print(render.poster(result, args.poster, options))
    return 0
