"""``halfcar render``: simulate one controller on a scenario and write its video."""

from __future__ import annotations

import argparse

from halfcar_mj.cli._common import Command, add_controller, add_scenario, add_timestep, add_vehicle
from halfcar_mj.cli._video import add_video_args, video_options


def _flags(p: argparse.ArgumentParser) -> None:
    add_scenario(p)
    add_vehicle(p, "run the scenario on this vehicle's defaults instead of its own "
                   "(default: the scenario's)")
    add_controller(p, "lqr", "controller of the run")
    add_timestep(p, "physics step, replacing the scenario's [model] timestep", "the scenario's")
    p.add_argument("--out", default="out/run.mp4", help="video file to write")
    add_video_args(p, formats=True)


def run(args: argparse.Namespace) -> int:
    """Check every option and the output, simulate, render; print the path(s).

    With ``--seconds`` only that much is simulated (the run is deterministic,
    so this is the full run cut short). A ``--seconds`` longer than the
    scenario's run is refused: the video cannot show more than was simulated.

    ``args`` holds the parsed flags.
    """
    # lazy: a command imports its library only when it runs (`halfcar --help` loads no numpy)
    from halfcar_mj import render
    from halfcar_mj.cli._common import with_timestep
    from halfcar_mj.errors import ParameterError
    from halfcar_mj.render import video
    from halfcar_mj.scenario import load_scenario
    from halfcar_mj.simulate import simulate

    options = video_options(args)
    video.check_out(args.out, options.format)
    if args.poster:
        video.check_png(args.poster)
    scenario = load_scenario(with_timestep(args.scenario, args.timestep, args.vehicle))
    if options.seconds is not None and options.seconds > scenario.duration:
        raise ParameterError(
            f"--seconds must be <= {scenario.duration:g} s, the duration of scenario "
            f"{scenario.name!r}, got {options.seconds:g}; set duration in the scenario file "
            f"for a longer run")
    duration = options.seconds
    # Frame count and time estimate before simulating (the run's span bounds the video).
    times, _ = video.frame_times(duration or scenario.duration, options.fps)
    video.check_budget(len(times), options)
    result = simulate(args.controller, scenario, duration=duration)
    path = render.render_video(result, args.out, options)
    print(path)
    if args.poster:
        print(render.poster(result, args.poster, options))
    return 0


#: ``register(sub)`` adds the sub-command to the ``halfcar`` parser.
register = Command("render", "render one run to an MP4 (or GIF / WebP)", _flags, run).register
