"""Parameter and Monte-Carlo sweeps on Dask, results in SQLite.

A sweep file (TOML) names a base scenario, the values to vary and the
controllers to run. It expands to a list of *run specs* (plain dicts, one per
controller and case); each is identified by a SHA-256 key of everything that
defines it, run on a ``dask.distributed`` cluster (a local one by default) in
batches and stored, one committed row per run as it arrives, in a SQLite file.
Running the same sweep again skips the runs already stored, so a sweep that was
interrupted (even by SIGKILL) resumes where it stopped, with no run lost or
duplicated.

Example
-------
.. code-block:: toml

    name = "robustness"
    description = "LQR/skyhook designed on nominal, run on perturbed cars"
    scenario = "seed"              # shipped name, or a TOML path (relative to this file)
    controllers = ["passive", "lqr", "skyhook"]
    duration = 10.0                # s, overrides the scenario's
    x0 = [0, 0, 0, 0, 0, 0, 0, 0]  # start at equilibrium (the seed starts 5 cm off)
    design = "nominal"             # controllers designed on the scenario's car (default),
                                   # or "perturbed": on the car they drive

    [grid]                         # cartesian product of these lists
    speed = [10.0, 20.0]           # m/s
    road_class = ["C"]             # ISO 8608 A..H -> iso8608(class, road_seed, ...)
    road_seed = { range = [0, 3] } # 0, 1, 2

    [monte_carlo]                  # `samples` seeded draws for each grid point
    samples = 100
    seed = 2024
    sprung_mass = { relative = 0.20 }       # uniform on nominal x [0.8, 1.2]
    spring_stiffness = { relative = 0.15 }  # front and rear, one common factor
    front_tire_stiffness = { relative = 0.15, distribution = "normal" }  # sigma 15 %

    [controller_options.lqr]       # options for halfcar_mj.controllers.make
    u_max = 2500.0

Keys
----
=======================  ==================================================================
key                      meaning
=======================  ==================================================================
scenario                 required: shipped scenario name or TOML path
controllers              required: list of controller names
name, description        strings (name defaults to the file's stem)
duration                 s, > 0: simulated time of every run (default: the scenario's)
x0                       initial state of every run, one number per state of the
                         scenario's vehicle (8 for the pitch car: Table 1; default:
                         the scenario's; all zeros start at equilibrium)
design                   ``"nominal"`` (default) or ``"perturbed"``: the parameters the
                         controllers are designed on (``design_params`` of simulate)
batch_size               runs per Dask task (default: about 1.5 s of work per task,
                         at most len/(4 workers)); execution only, not part of a run
[grid]                   ``NAME = VALUES``: the cartesian product of every entry
[monte_carlo]            ``samples`` (int >= 1), ``seed`` (int >= 0, default 0) and
                         ``NAME = DISTRIBUTION`` entries; each grid point gets
                         ``samples`` draws (all draws when there is no grid)
[road]                   options of the ISO 8608 roads: ``length``, ``ds``, ``n_min``,
                         ``n_max``, ``start``, ``fade_in`` (see road.iso8608); ``start``
                         defaults to the front wheel's starting position (below)
[controller_options.C]   options of controller C (override the scenario's)
=======================  ==================================================================

``NAME`` is a :class:`~halfcar_mj.params.VehicleParams` field, an axle-pair alias
(``unsprung_mass``, ``spring_stiffness``, ``damping``, ``tire_stiffness``,
``tire_damping``: the front and rear fields get the same value or factor),
``speed`` (m/s), ``road_class`` (``"A"`` .. ``"H"``) or ``road_seed`` (int >= 0).
A name may appear in [grid] or in [monte_carlo], not both. ``body_mass``, the
old name of ``sprung_mass``, is still read (with a DeprecationWarning) and
defines the same runs.

Grid ``VALUES``: a list of absolute values; ``{relative = [r1, r2, ...]}`` (the
nominal value times ``1 + r``); ``{relative = r, points = n}`` (``n`` factors
evenly spaced on ``[1 - r, 1 + r]``); ``{range = [lo, hi], points = n}``
(``n`` values evenly spaced on ``[lo, hi]``); for ``road_seed``
``{range = [lo, hi]}`` is the integers ``lo .. hi - 1``.

Monte-Carlo ``DISTRIBUTION``: ``{relative = r}`` (nominal times a factor
uniform on ``[1 - r, 1 + r]``, or ``1 + r z`` with z standard normal when
``distribution = "normal"``); ``{range = [lo, hi]}`` (uniform on ``[lo, hi]``;
for ``road_seed`` an integer in ``lo .. hi - 1``); ``{choice = [v1, v2, ...]}``
(one of the values, equally likely). Draw ``i`` of entry ``NAME`` comes from
``numpy.random.default_rng([seed, i, crc32(NAME)])``, the same for every grid
point, so raising ``samples`` (or adding a grid value) keeps the existing cases
and their stored runs, and only adds new ones (the file is a new definition: run
it into the same results file with ``--add``). Adding, removing or changing an
entry (in [grid] or [monte_carlo]) changes the parameters of every case, and so
every run key: the other entries' draws stay the same, but all the runs are
new. So do changes that move a derived value shared by the runs: with
``road_class`` swept, the default road ``length`` (from the fastest run) and
``start`` (from the largest ``cg_to_front``).

The nominal values are the base scenario's (its ``[vehicle]`` and ``speed``).
With ``road_class`` swept, a run's road is
``iso8608(road_class, road_seed, length=L, ...)`` with ``road_seed`` 0 unless
swept and ``L`` long enough for the longest run of the sweep
(``s_start + cg_to_front + speed * duration + 10 m``, rounded up to 10 m, or
``[road] length``), so every run with the same class and seed drives the same
road whatever its speed; without it, the scenario's own road. The random part of
an ISO road (and its ``fade_in``) starts where the front wheel starts,
``start = s_start + cg_to_front`` (the largest ``cg_to_front`` of the sweep, so
the runs still share their roads; 6 m for the seed scenario), unless
``[road] start`` is set: every run starts on a flat, level road (no road
height or velocity at t = 0) and drives onto the fade-in. A drawn value that
the model refuses (a negative mass, a zero stiffness) is not an error of the
file: its runs are stored as failed with the message, and the sweep goes on.

Limits: a sweep may expand to at most :data:`MAX_RUNS` runs (counted before
anything is expanded; the refusal names the count and the estimated CPU time).
The specs are expanded lazily and submitted a few batches per worker at a time.
Local workers are capped at :data:`WORKERS_PER_CORE` x the CPU cores.

Storage
-------
One SQLite file (WAL) holds the runs, keyed by :func:`run_key`, and the sweep
definitions they belong to (a canonical SHA-256 of the file's keys except
``batch_size``, the resolved base scenario and the package version, plus the
TOML text); see :mod:`halfcar_mj.sweep.store`. Running a sweep whose definition
differs from those stored is refused unless ``add`` (``--add``) is given; it is
then a separate sweep of the file, and the report gives each sweep its own
section. Runs shared by two sweeps are stored once and never run twice. One
process writes a file at a time (an ``flock`` on ``DB.lock``, which holds the
writer's PID); a second one is refused with a one-line error naming that PID.
``DB.lock`` is removed when the writer ends; one left by a writer that was
killed is a stale lock, taken over by the next run with a one-line note.
``workers = 0`` (``--workers 0``) runs every batch in this process, without Dask.

API
---
:func:`load_sweep` / :func:`parse_sweep` -> :class:`Sweep`; :func:`expand` /
:func:`iter_specs` -> run specs; :func:`run_key`; :func:`run_spec` and
:func:`run_batch` (what a worker does); :func:`run_sweep` (on a cluster, into a
SQLite file); :func:`connect`, :func:`read_runs`, :func:`read_sweeps`;
:func:`report`, :func:`export_csv`. Modules: ``spec`` (format, expansion, keys),
``worker`` (runs, caches), ``store`` (SQLite), ``cluster`` (Dask, signals,
batching), ``summary`` (report, CSV). The CLI is :mod:`halfcar_mj.cli.sweep`.
"""

from __future__ import annotations

from halfcar_mj.sweep.cluster import (
    WORKERS_PER_CORE,
    batch_size,
    cap_workers,
    dask_setup,
    run_sweep,
)
from halfcar_mj.sweep.spec import (
    ALIASES,
    MAX_RUNS,
    Sweep,
    expand,
    iter_specs,
    load_sweep,
    parse_sweep,
    run_key,
    shipped_sweeps,
    sweep_dir,
)
from halfcar_mj.sweep.store import (
    connect,
    read_runs,
    read_sweeps,
    record_sweep,
    store_rows,
    stored_keys,
)
from halfcar_mj.sweep.summary import MAIN_METRICS, export_csv, report
from halfcar_mj.sweep.worker import make_vehicle, run_batch, run_spec

__all__ = [
    "ALIASES", "MAIN_METRICS", "MAX_RUNS", "WORKERS_PER_CORE", "Sweep", "batch_size",
    "cap_workers", "connect", "dask_setup", "expand", "export_csv", "iter_specs",
    "load_sweep", "make_vehicle", "parse_sweep", "read_runs", "read_sweeps", "record_sweep",
    "report", "run_batch", "run_key", "run_spec", "run_sweep", "shipped_sweeps",
    "store_rows", "stored_keys", "sweep_dir",
]
