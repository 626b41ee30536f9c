"""``compare``: run controllers on one scenario, score them, judge the seed's claims.

:func:`compare` runs every controller on one scenario in MuJoCo, scores each run
with :func:`halfcar_mj.metrics.summary` (the cost J with the scenario's Q, R)
and :func:`halfcar_mj.compare.extra.extra_metrics`, takes the passive modes
(:func:`halfcar_mj.modal.modal_analysis`) and, for a scenario that carries the
seed's events (:func:`halfcar_mj.compare.claims.applicability`), judges the
seed paper's claims. On a scenario whose model has nonlinear options
(:func:`halfcar_mj.compare.plant.nonlinear_features`) it also runs every
controller on the linear plant (:func:`halfcar_mj.compare.plant.linear_plant`)
and gives how far each metric moved (``Comparison.plant_change``). It returns a
:class:`Comparison`; with ``out`` it also writes the report folder
(:func:`halfcar_mj.compare.write.write_report`).
"""

from __future__ import annotations

import dataclasses
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from halfcar_mj import _checks
from halfcar_mj import metrics as M
from halfcar_mj.compare import claims as C
from halfcar_mj.compare.claims import TUNED_LABEL
from halfcar_mj.compare.extra import extra_metrics
from halfcar_mj.compare.plant import linear_plant, nonlinear_features, plant_change
from halfcar_mj.compare.write import POSTER_FILE, write_report
from halfcar_mj.controllers import CONTROLLERS, LQR, make
from halfcar_mj.errors import ParameterError
from halfcar_mj.modal import modal_analysis
from halfcar_mj.scenario import load_scenario
from halfcar_mj.simulate import simulate
from halfcar_mj.tune import tune_fuzzy

__all__ = ["Comparison", "compare", "DEFAULT_CONTROLLERS", "TUNED_LABEL", "render_video"]

#: Controllers of ``halfcar compare`` by default.
DEFAULT_CONTROLLERS: tuple[str, ...] = ("passive", "fuzzy", "lqr", "skyhook")


@dataclass(frozen=True)
class Comparison:
    """The result of :func:`compare`.

    Attributes
    ----------
    scenario : Scenario
        The scenario that was run.
    results : dict of str to SimResult
        The runs, by label (controller name, or ``"fuzzy-tuned"``).
    metrics : dict of str to dict
        :func:`halfcar_mj.metrics.summary` of each run.
    extra : dict of str to dict
        :func:`halfcar_mj.compare.extra.extra_metrics` of each run.
    modes : list of dict
        :func:`halfcar_mj.modal.modal_analysis` of the passive car.
    claims : tuple of Claim
        The seed's claims with the default fuzzy run (empty when not judged).
    claims_tuned : tuple of Claim
        The same with the tuned fuzzy run (empty without ``tuned``).
    claims_note : str
        Why no claims were judged ("" when they were).
    tuning : dict or None
        :func:`halfcar_mj.tune.tune_fuzzy`'s result with ``tuned``.
    lqr_x0_cost : float or None
        x0' S x0 of the LQR design (its optimal cost of the initial error).
    Q : numpy.ndarray
        (8, 8) state weight of J.
    R : numpy.ndarray
        (2, 2) force weight of J, 1/N^2.
    files : dict of str to Path
        Files written, by name (empty without ``out``).
    seconds : float
        Wall time of :func:`compare`, s.
    nonlinear : tuple of str
        What makes the scenario's model nonlinear
        (:func:`~halfcar_mj.compare.plant.nonlinear_features`); empty for a
        linear model, and then the ``linear_*`` fields and ``plant_change`` are
        empty too.
    linear_results : dict of str to SimResult
        The same runs on the linear plant
        (:func:`~halfcar_mj.compare.plant.linear_plant`), by label.
    linear_metrics, linear_extra : dict of str to dict
        Their ``metrics.summary`` and ``extra_metrics``.
    plant_change : dict of str to dict of str to dict
        Per label and metric, the linear value, the nonlinear value and the
        change (:func:`~halfcar_mj.compare.plant.plant_change`).
    """

    scenario: Any
    results: dict
    metrics: dict
    extra: dict
    modes: list
    claims: tuple = ()
    claims_tuned: tuple = ()
    claims_note: str = ""
    tuning: dict | None = None
    lqr_x0_cost: float | None = None
    Q: np.ndarray = field(default_factory=lambda: np.zeros((8, 8)))
    R: np.ndarray = field(default_factory=lambda: np.zeros((2, 2)))
    files: dict = field(default_factory=dict)
    seconds: float = 0.0
    nonlinear: tuple = ()
    linear_results: dict = field(default_factory=dict)
    linear_metrics: dict = field(default_factory=dict)
    linear_extra: dict = field(default_factory=dict)
    plant_change: dict = field(default_factory=dict)


def render_video(results: dict, path: Path, video, linear: dict | None = None) -> Path:
    """Render the runs side by side to ``path``, and the poster beside it (the renderer calls).

    Parameters
    ----------
    results : dict of str to SimResult
        The runs, one pane each.
    path : Path
        ``.mp4`` file to write.
    video : VideoOptions
        Video options (:class:`halfcar_mj.render.VideoOptions`).
    linear : dict of str to SimResult, optional
        The same runs on the linear plant: their traces are drawn faint over
        the nonlinear runs' in the charts.

    Returns
    -------
    Path
    """
    # render loads matplotlib and mediapy (~1 s): only a report with a video needs them.
    from halfcar_mj import render

    runs = list(results.values())
    reference = None if not linear else [linear[k] for k in results]
    render.poster(runs, path.with_name(POSTER_FILE), video, labels=list(results),
                  reference=reference)
    return render.compare_video(runs, path, video, reference=reference)


def _names(controllers) -> list[str]:
    raw = controllers.split(",") if isinstance(controllers, str) else list(controllers)
    if not all(isinstance(c, str) for c in raw):
        raise ParameterError(f"controllers must be controller names, got {_checks.show(raw)}")
    names = [c.strip() for c in raw if c.strip()]
    if not names:
        raise ParameterError("controllers must name at least one controller, got none")
    for c in names:
        _checks.choice("controllers", c, list(CONTROLLERS))
    if len(set(names)) != len(names):
        raise ParameterError(f"controllers must not repeat a name, got {names}")
    return names


def _judge(sc, results, metrics, extra, modes, tuned: bool) -> tuple[tuple, tuple, str]:
    """(claims, claims_tuned, note): the seed's claims, or why they are not judged."""
    have = [k for k in ("passive", "fuzzy", "lqr") if k in results]
    if len(have) < 3:
        return (), (), (f"the claims compare the passive, fuzzy and LQR runs; this comparison "
                        f"has {', '.join(results)}")
    note = C.applicability(sc)
    if not note:
        t_ev = extra["passive"]["t_event"]
        if t_ev <= 0.0:
            note = (f"the front wheel does not meet the bump within the record of scenario "
                    f"{sc.name!r}")
    if note:
        return (), (), note
    runs = {k: {"metrics": metrics[k], "extra": extra[k]} for k in results}
    duration = float(results["passive"].t[-1])
    claims = tuple(C.seed_claims(runs, "fuzzy", modes, duration))
    claims_tuned = tuple(C.seed_claims(runs, TUNED_LABEL, modes, duration)) if tuned else ()
    return claims, claims_tuned, ""


def _runs(sc, names: list[str], tuning: dict | None) -> dict:
    """Every controller's run on ``sc``, and the tuned fuzzy run with ``tuning``."""
    results = {name: simulate(name, sc) for name in names}
    if tuning is not None:
        r = simulate("fuzzy", sc, controller_options=tuning["tuned"]["options"])
        results[TUNED_LABEL] = dataclasses.replace(r, controller=TUNED_LABEL)
    return results


def _linear_twin(sc, names: list[str], tuning: dict | None, scores: tuple[dict, dict]
                 ) -> dict:
    """The :class:`Comparison` fields of the runs on the linear plant (none for a linear model).

    The same controllers (the tuned fuzzy gains too, not tuned again) on
    :func:`~halfcar_mj.compare.plant.linear_plant`, scored as the nonlinear runs
    are; ``scores`` is (summaries, extra) of the nonlinear runs.
    """
    features = nonlinear_features(sc.model)
    if not features:
        return {}
    lin = linear_plant(sc)
    Q, R = lin.weights()
    results = _runs(lin, names, tuning)
    summaries = {k: M.summary(r, Q, R) for k, r in results.items()}
    extra = {k: extra_metrics(r, Q, R) for k, r in results.items()}
    units = M.metric_units(next(iter(results.values())).layout)
    change = plant_change(*scores, summaries, extra, units)
    return {"nonlinear": features, "linear_results": results, "linear_metrics": summaries,
            "linear_extra": extra, "plant_change": change}


def compare(scenario="seed", controllers=DEFAULT_CONTROLLERS, out=None, tuned: bool = False,
            *, tune_maxiter: int = 40, video=None) -> Comparison:
    """Run controllers on one scenario; optionally write the report folder.

    Parameters
    ----------
    scenario : str, path or Scenario
        Shipped scenario name, TOML path or a loaded Scenario.
    controllers : sequence of str or str
        Controller names (:data:`halfcar_mj.controllers.CONTROLLERS`), or one
        comma-separated string.
    out : str or Path, optional
        Folder for the report (nothing is written when omitted).
    tuned : bool
        Also tune the fuzzy gains (:func:`halfcar_mj.tune.tune_fuzzy`) and add a
        ``fuzzy-tuned`` run.
    tune_maxiter : int
        Optimiser iterations of the tuning.
    video : object, optional
        Video options (see :func:`render_video`); when given with ``out``,
        ``compare.mp4`` is rendered too.

    Notes
    -----
    On a scenario whose model has nonlinear options (suspension elements, a
    contact tire) every run is repeated on the linear plant (the same options
    with ``suspension = None`` and ``tire = "point"``) and the
    :class:`Comparison` holds both (``linear_results``, ``plant_change``). The
    model-based controllers (LQR, H∞, MPC, preview) are designed on the
    linearisation at equilibrium for both plants.

    Returns
    -------
    Comparison
    """
    t_start = time.perf_counter()
    names = _names(controllers)
    tuned = _checks.boolean("tuned", tuned)
    sc = load_scenario(scenario)
    for note in sc.notes:  # e.g. how with_vehicle mapped x0; also in the report
        print(f"note: {note}", file=sys.stderr)
    Q, R = sc.weights()
    tuning = tune_fuzzy(sc, maxiter=tune_maxiter) if tuned else None
    results = _runs(sc, names, tuning)
    summaries = {k: M.summary(r, Q, R) for k, r in results.items()}
    extra = {k: extra_metrics(r, Q, R) for k, r in results.items()}
    twin = _linear_twin(sc, names, tuning, (summaries, extra))
    modes = modal_analysis(sc.vehicle)
    claims, claims_tuned, note = _judge(sc, results, summaries, extra, modes, tuned)
    lqr_x0 = None
    if "lqr" in results:
        lqr = make("lqr", sc.vehicle, **sc.controller_options.get("lqr", {}))
        if not isinstance(lqr, LQR):  # make's registry maps "lqr" to LQR
            raise TypeError(f"make('lqr') built a {type(lqr).__name__}, expected an LQR")
        x0 = np.asarray(sc.x0)
        lqr_x0 = float(x0 @ lqr.S @ x0)
    data = Comparison(scenario=sc, results=results, metrics=summaries, extra=extra,
                      modes=modes, claims=claims, claims_tuned=claims_tuned, claims_note=note,
                      tuning=tuning, lqr_x0_cost=lqr_x0, Q=Q, R=R, **twin)
    files: dict = {}
    if out is not None:
        # the linear runs only when there are some: render_video(results, path, video)
        # stays the call of a linear scenario
        linear = {"linear": data.linear_results} if data.linear_results else {}
        render = None if video is None else (
            lambda path: render_video(results, path, video, **linear))
        files = write_report(data, Path(out), render)
    return dataclasses.replace(data, files=files, seconds=time.perf_counter() - t_start)
