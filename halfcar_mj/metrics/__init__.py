"""Performance metrics of a run, for every vehicle: cost, ISO 2631-1 comfort, travel, tire load.

The functions work on plain arrays (units in each docstring); :func:`summary`
gathers them over one simulation result into a flat dict of floats, and
:func:`summaries` over a batch of results (one ISO 2631-1 filter call for all). The keys,
units and meanings come from one registry (:mod:`halfcar_mj.metrics.registry`):
:func:`metric_specs` / :func:`metrics_for` per vehicle, :func:`metric_units`,
and :data:`METRIC_UNITS` / :data:`METRIC_DESCRIPTIONS` for the pitch car.

Modules: :mod:`~halfcar_mj.metrics.basic` (RMS, peak, settling time),
:mod:`~halfcar_mj.metrics.iso2631` (the Wk and We weightings, a_w, VDV, a_v),
:mod:`~halfcar_mj.metrics.registry` and :mod:`~halfcar_mj.metrics.summarize`.
The cost ``J = integral (e'We + u'Ru) dt`` and its weights live in
:mod:`halfcar_mj.cost` (re-exported here as :func:`cost`, :func:`cost_integrand`).
"""

from halfcar_mj.cost import cost, cost_integrand, cost_vector
from halfcar_mj.metrics.basic import peak, rms, settling_time
from halfcar_mj.metrics.iso2631 import (
    ROTATIONAL_AXIS_FACTORS,
    WE_MIN_FS,
    WE_PARAMS,
    WK_LOWPASS_MIN_FS,
    WK_MIN_FS,
    WK_PARAMS,
    filter_batch,
    iso2631_awe_pitch,
    iso2631_awe_roll,
    point_vibration_total,
    vdv,
    we_analog,
    we_filter,
    we_gain,
    we_sos,
    weighted_rms,
    wk_analog,
    wk_filter,
    wk_gain,
    wk_sos,
)
from halfcar_mj.metrics.registry import (
    METRIC_DESCRIPTIONS,
    METRIC_UNITS,
    SETTLING_ATOL,
    Metric,
    corner_key,
    metric_descriptions,
    metric_specs,
    metric_table,
    metric_units,
    metrics_for,
)
from halfcar_mj.metrics.summarize import summaries, summary

__all__ = [
    "METRIC_DESCRIPTIONS", "METRIC_UNITS", "ROTATIONAL_AXIS_FACTORS", "SETTLING_ATOL",
    "WE_MIN_FS", "WE_PARAMS", "WK_LOWPASS_MIN_FS", "WK_MIN_FS", "WK_PARAMS", "Metric",
    "corner_key", "cost", "cost_integrand", "cost_vector", "filter_batch", "iso2631_awe_pitch",
    "iso2631_awe_roll", "metric_descriptions", "metric_specs", "metric_table",
    "metric_units", "metrics_for", "peak", "point_vibration_total", "rms", "settling_time",
    "summaries", "summary", "vdv", "we_analog", "we_filter", "we_gain", "we_sos", "weighted_rms",
    "wk_analog", "wk_filter", "wk_gain", "wk_sos",
]
