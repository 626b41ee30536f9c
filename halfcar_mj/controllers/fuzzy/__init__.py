"""Mamdani fuzzy PD controller of the seed paper (section 3.1), one per axle.

Each axle has its own copy of the same two-input, one-output Mamdani system:

* inputs ``e`` (an error) and ``de`` (its rate), each divided by a gain so the
  working range is [-1, 1], each with five Gaussian membership functions
  labelled ``-2, -1, 0, +1, +2``;
* output ``u`` on [-1, 1] with nine Gaussian membership functions labelled
  ``-4 ... +4``; the actuator force is ``force_scale * u``;
* the 25-rule table ``(e is i) AND (de is j) -> (u is -(i + j))``;
* ``min`` for AND, ``min`` implication (clipping), ``max`` aggregation and
  centroid defuzzification.

:class:`FuzzyPD` is the inference system on normalised quantities. Its
:meth:`FuzzyPD.to_skfuzzy` builds the same system with scikit-fuzzy, and its
:meth:`FuzzyPD.evaluate` reproduces ``skfuzzy.control.ControlSystemSimulation``
``.compute()`` to round-off at a few microseconds per call (numba), which is
what the simulation loop uses. The details that are replicated from
scikit-fuzzy 0.5.0 are:

* memberships are sampled on a discrete universe and inputs are fuzzified by
  linear interpolation of the samples (``numpy.interp``), not by evaluating the
  Gaussian;
* inputs outside the universe are clipped to it (``clip_to_bounds=True``);
* output terms that no rule names are left out of the aggregation;
* before aggregation the output universe is refined with every point where a
  sampled output membership crosses its cut level (linear interpolation
  between samples; a strict ``>`` test for a zero cut), merged with the
  universe without exact duplicates (``numpy.union1d``); the clipped
  memberships are interpolated onto that grid and max-aggregated there;
* the centroid is the exact centroid of the piecewise-linear aggregate on that
  grid (trapezoid moments), divided by ``max(area, eps)``. Points where two
  clipped terms intersect are *not* added to the grid, so this is the centroid
  of skfuzzy's piecewise-linear approximation, and every crossing point
  matters however small its cut (dropping those of cuts below 1e-6 would
  shift the output by ~1e-5); all of them are kept.

:class:`FuzzyPDController` wraps one :class:`FuzzyPD` into the controller
protocol of :mod:`halfcar_mj.controllers.base`.

The package: :mod:`~halfcar_mj.controllers.fuzzy._rules` (defaults, option
checks, rule parsing), :mod:`~halfcar_mj.controllers.fuzzy._kernel` (the numba
kernels, among them :func:`controller_forces_many`, which the engine's compiled
loop calls) and :mod:`~halfcar_mj.controllers.fuzzy.controller` (the classes);
every name is reachable from here.
"""

from __future__ import annotations

from halfcar_mj.controllers.fuzzy._kernel import _evaluate_scalar as _evaluate_scalar
from halfcar_mj.controllers.fuzzy._kernel import controller_forces_many, pack
from halfcar_mj.controllers.fuzzy._rules import (
    DEFAULT_N_INPUT,
    DEFAULT_N_OUTPUT,
    ERROR_MODES,
    SEED_RULES,
    crossing_sigma,
)
from halfcar_mj.controllers.fuzzy.controller import (
    FuzzyBank,
    FuzzyPD,
    FuzzyPDController,
    batchable,
)

__all__ = [
    "DEFAULT_N_INPUT",
    "DEFAULT_N_OUTPUT",
    "ERROR_MODES",
    "SEED_RULES",
    "FuzzyBank",
    "FuzzyPD",
    "FuzzyPDController",
    "batchable",
    "controller_forces_many",
    "crossing_sigma",
    "pack",
]
