"""The controller league: tune every controller with the same budget, rank on held-out roads.

:func:`run_league` (:class:`LeagueOptions`) tunes each controller's free
parameters (:mod:`.space`) with one seeded optimiser (:mod:`.optimise`) on a
training road set (:mod:`.roadsets`), evaluates the tuned points and the
LQR / H-infinity trade-off sweeps on a test set with confidence intervals over
seeds (:mod:`.evaluate`), storing every simulation in the sweep machinery's
resumable SQLite file; :func:`write` makes the report (:mod:`.report`).
:func:`preset` builds a named setting (:data:`PRESETS`: ``"paper"``). The
CLI is :mod:`halfcar_mj.cli.league`.
"""

from halfcar_mj.league.evaluate import MEASURES, t_interval, training_score
from halfcar_mj.league.optimise import OnePlusOne, rank_key
from halfcar_mj.league.report import write
from halfcar_mj.league.roadsets import ROADSETS, RoadCase, RoadSet, held_out, roadset
from halfcar_mj.league.run import MAX_BUDGET, PRESETS, LeagueOptions, preset, run_league
from halfcar_mj.league.space import LEAGUE_CONTROLLERS, SPACES, VEHICLES

__all__ = ["LEAGUE_CONTROLLERS", "MAX_BUDGET", "MEASURES", "PRESETS", "ROADSETS", "SPACES",
           "VEHICLES", "LeagueOptions", "OnePlusOne", "RoadCase", "RoadSet", "held_out",
           "preset", "rank_key", "roadset", "run_league", "t_interval", "training_score",
           "write"]
