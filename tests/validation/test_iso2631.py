"""ISO 2631-1 frequency weightings against the standard's numbers and its formulas.

Wk is checked against the tabulated values of ISO 2631-1 Table 3. For We (the
rotational weighting) no published table could be reached from here, so its
gain is checked against the Annex A transfer function built independently
below from the formulas (polynomials in s, evaluated with scipy.signal.freqs),
against a closed form at the transition frequency, and the digital filter
against the analog one.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from halfcar_mj import metrics

# ISO 2631-1 Table 3 values of Wk (x 1/1000 in the standard).
WK_TABLE = {1.0: 0.482, 6.31: 1.054, 20.0: 0.636}
# ISO 2631-1 Annex A (restated in ISO 8041) parameters of We, in Hz.
WE = {"f1": 0.4, "f2": 100.0, "f3": 1.0, "f4": 1.0, "q4": 0.63}


@pytest.mark.parametrize(("f", "expected"), WK_TABLE.items())
def test_wk_analog_gain_matches_standard(f: float, expected: float) -> None:
    assert metrics.wk_gain(f) == pytest.approx(expected, rel=0.01)


def _we_annex_a(f: np.ndarray) -> np.ndarray:
    """|We| from the Annex A product H_h H_l H_t, polynomials in s (rad/s)."""
    w1, w2, w3, w4 = (2 * math.pi * WE[k] for k in ("f1", "f2", "f3", "f4"))
    q = 1.0 / math.sqrt(2.0)
    hh = ([1.0, 0.0, 0.0], [1.0, w1 / q, w1 * w1])  # s^2 / (s^2 + w1 s/Q1 + w1^2)
    hl = ([w2 * w2], [1.0, w2 / q, w2 * w2])  # w2^2 / (s^2 + w2 s/Q2 + w2^2)
    ht = ([1.0 / w3, 1.0], [1.0 / w4**2, 1.0 / (WE["q4"] * w4), 1.0])
    b = np.polymul(np.polymul(hh[0], hl[0]), ht[0])
    a = np.polymul(np.polymul(hh[1], hl[1]), ht[1])
    _, h = signal.freqs(b, a, worN=2 * math.pi * f)
    return np.abs(h)


def test_we_parameters_are_annex_a() -> None:
    for key, value in WE.items():
        assert metrics.WE_PARAMS[key] == value
    assert metrics.WE_PARAMS["q1"] == metrics.WE_PARAMS["q2"] == pytest.approx(2**-0.5)
    assert "f5" not in metrics.WE_PARAMS  # no upward step


def test_we_analog_gain_matches_annex_a_formulas() -> None:
    f = np.array([0.1, 0.25, 0.5, 0.63, 1.0, 1.6, 2.5, 4.0, 8.0, 16.0, 31.5, 63.0, 80.0])
    np.testing.assert_allclose(metrics.we_gain(f), _we_annex_a(f), rtol=1e-10)
    # at f = f3 = f4 the transition is |1 + j| / |j / Q4| = sqrt(2) Q4, the band limits
    # are 1 / sqrt(1 + (f1/f)^4) and 1 / sqrt(1 + (f/f2)^4)
    closed = (math.sqrt(2.0) * 0.63 / math.sqrt(1 + 0.4**4) / math.sqrt(1 + 0.01**4))
    assert metrics.we_gain(1.0) == pytest.approx(closed, rel=1e-12)


@pytest.mark.parametrize("fs", [500.0, 1000.0])
def test_we_digital_matches_analog(fs: float) -> None:
    f = np.array([0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0])
    _, h = signal.sosfreqz(metrics.we_sos(fs), worN=f, fs=fs)
    np.testing.assert_allclose(np.abs(h), metrics.we_gain(f), rtol=5e-3)
