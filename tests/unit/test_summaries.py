"""metrics.summaries: a batch of results summarised at once equals summary result by result."""

from __future__ import annotations

import math

import numpy as np
import pytest

from halfcar_mj import load_scenario, metrics
from halfcar_mj.batch import simulate_many
from halfcar_mj.errors import ParameterError
from halfcar_mj.metrics import iso2631
from tests.unit.test_metrics import _fake_result

#: Different vehicles (quarter, pitch, roll, full), controllers and lengths.
RUNS = [
    {"controller": "lqr", "scenario": "seed", "duration": 0.6},
    {"controller": "passive", "scenario": "seed", "duration": 0.4},
    {"controller": "skyhook", "scenario": "quarter-bump", "duration": 0.5},
    {"controller": "lqr", "scenario": "seed-roll", "duration": 0.5},
    {"controller": "groundhook", "scenario": "full-bump", "duration": 0.3},
    {"controller": "fuzzy", "scenario": "seed", "duration": 0.5},
]


@pytest.fixture(scope="module")
def batch():
    results = simulate_many(RUNS, threads=1)
    weights = [load_scenario(r["scenario"]).weights() for r in RUNS]
    return results, weights


def _close(got: dict, want: dict) -> None:
    assert list(got) == list(want)
    for key, value in want.items():
        if math.isinf(value):
            assert got[key] == value, key
        else:
            assert got[key] == pytest.approx(value, rel=1e-12, abs=1e-300), key


def test_summaries_equal_summary_per_result(batch) -> None:
    results, weights = batch
    assert {r.vehicle for r in results} == {"quarter", "pitch", "roll", "full"}
    out = metrics.summaries(results, weights)
    assert len(out) == len(results)
    for res, w, got in zip(results, weights, out, strict=True):
        _close(got, metrics.summary(res, *w))
        # and the comfort values equal the standalone ISO 2631 functions
        fs = 1.0 / res.dt
        assert got["iso2631_awk"] == pytest.approx(metrics.weighted_rms(res.z_c_acc, fs),
                                                   rel=1e-12)
        assert got["iso2631_vdv"] == pytest.approx(metrics.vdv(res.z_c_acc, fs), rel=1e-12)
        if res.phi_acc is not None:
            assert got["iso2631_awe_pitch"] == pytest.approx(
                metrics.iso2631_awe_pitch(res.phi_acc, fs), rel=1e-12)
        if res.roll_acc is not None:
            assert got["iso2631_awe_roll"] == pytest.approx(
                metrics.iso2631_awe_roll(res.roll_acc, fs), rel=1e-12)
    # the batch's order and make-up do not matter: reversed, and each alone
    back = metrics.summaries(results[::-1], weights[::-1])[::-1]
    for got, want in zip(back, out, strict=True):
        _close(got, want)
    _close(metrics.summaries(results[2:3], weights[2:3])[0], out[2])


def test_summaries_mix_sampling_rates_and_lengths() -> None:
    # synthetic pitch records at 1 kHz and 500 Hz, of different lengths
    from halfcar_mj import cost

    recs = [_fake_result(n=4001, dt=1e-3), _fake_result(n=1500, dt=2e-3),
            _fake_result(n=2500, dt=1e-3)]
    Q, R = cost.bryson_weights(2)
    out = metrics.summaries(recs, [(Q, R)] * 3)
    for rec, got in zip(recs, out, strict=True):
        _close(got, metrics.summary(rec, Q, R))
    assert out[0]["iso2631_awk"] != out[2]["iso2631_awk"]  # not one row repeated


def test_filter_batch_is_one_call_equal_to_each_signal_alone(monkeypatch) -> None:
    rng = np.random.default_rng(11)
    sigs = [rng.normal(size=n) for n in (1200, 900, 2000)]
    calls = []
    real = iso2631._sosfilt
    monkeypatch.setattr(iso2631, "_sosfilt",
                        lambda sos, x, axis=0: calls.append(x.shape) or real(sos, x, axis))
    got = metrics.filter_batch("Wk", 1000.0, sigs)
    assert calls == [(3, 2000)]  # one stacked call
    monkeypatch.undo()
    for g, x in zip(got, sigs, strict=True):
        np.testing.assert_allclose(g, metrics.wk_filter(x, 1000.0), rtol=1e-12, atol=0)
    # a stack over the size cap is split, with the same results
    monkeypatch.setattr(iso2631, "_BATCH_ELEMENTS", 2500)
    split = metrics.filter_batch("Wk", 1000.0, sigs)
    for a, b in zip(split, got, strict=True):
        np.testing.assert_array_equal(a, b)
    with pytest.raises(ParameterError, match=r"signals\[1\] must have shape \(N,\)"):
        metrics.filter_batch("We", 1000.0, [sigs[0], np.zeros((3, 2))])
    with pytest.raises(ParameterError, match=r"name must be one of \['We', 'Wk'\], got 'Wx'"):
        metrics.filter_batch("Wx", 1000.0, sigs)


def test_summaries_bad_input_names_the_result(batch) -> None:
    results, weights = batch
    with pytest.raises(ParameterError, match=r"weights must be a sequence of 2 \(W, R\) pairs, "
                                             r"one per result, got 1"):
        metrics.summaries(results[:2], weights[:1])
    with pytest.raises(ParameterError, match=r"weights\[0\] must be a \(W, R\) pair"):
        metrics.summaries(results[:1], [np.eye(8)])
    with pytest.raises(ParameterError, match=r"^results\[1\]: W must have shape \(8, 8\)"):
        metrics.summaries(results[:2], [weights[0], weights[2]])  # a quarter car's weights
    with pytest.raises(ParameterError, match="results must be a sequence"):
        metrics.summaries(iter(results), weights)
    assert metrics.summaries([], []) == []
