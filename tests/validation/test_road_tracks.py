"""Two-track ISO 8608 roads against the isotropic-surface coherence model and ISO levels.

A 20 km class C road on a 5 cm grid (400 001 samples per track) is cut into
2**13-sample Welch segments (410 m, 0.0024 cycles/m resolution, ~97 segments at
50 % overlap). The coherence estimate is averaged over the bins within +-15 % of
each test wavenumber and compared with the model averaged over the same bins.
With ~97 segments the estimator's scatter is about 0.02 after band averaging and
its bias ~(1 - gamma2)**2 / 97 < 0.011; the tolerance 0.04 covers both.
Measured (seed 11): B = 1.5 m, n = 0.03/0.06/0.1/0.15/0.2 cycles/m: estimate
0.857/0.603/0.389/0.221/0.092 against the model 0.850/0.630/0.388/0.196/0.093.
The model for another track width (1.0 m) lies more than 0.1 away at
0.1 cycles/m, so the comparison can tell the widths apart.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from halfcar_mj import road

LENGTH = 20_000.0
DS = 0.05
NPERSEG = 2**13
WAVENUMBERS = (0.03, 0.06, 0.1, 0.15, 0.2)
TOL = 0.04


@pytest.fixture(scope="module", params=[1.5, 1.0], ids=["B1.5", "B1.0"])
def two_track(request) -> tuple[float, road.RoadProfile]:
    width = request.param
    return width, road.iso8608("C", 11, length=LENGTH, ds=DS, track_width=width, fade_in=0.0)


def _band_mean(f: np.ndarray, values: np.ndarray, n0: float) -> float:
    band = (f > n0 / 1.15) & (f < n0 * 1.15)
    assert np.count_nonzero(band) >= 4
    return float(np.mean(values[band]))


def test_coherence_follows_isotropic_model(two_track) -> None:
    width, profile = two_track
    assert profile.is_two_track
    f, gamma2 = signal.coherence(profile.z_left, profile.z_right, fs=1.0 / profile.ds,
                                 nperseg=NPERSEG)
    for n0 in WAVENUMBERS:
        est = _band_mean(f, gamma2, n0)
        model = _band_mean(f, road.iso8608_coherence(f, width), n0)
        assert est == pytest.approx(model, abs=TOL), f"n = {n0} cycles/m"
    other = 1.0 if width == 1.5 else 1.5
    est = _band_mean(f, gamma2, 0.1)
    assert abs(est - _band_mean(f, road.iso8608_coherence(f, other), 0.1)) > 0.1


def test_each_track_keeps_the_class_psd(two_track) -> None:
    _, profile = two_track
    for z in (profile.z_left, profile.z_right):
        f, pxx = signal.welch(z, fs=1.0 / profile.ds, nperseg=NPERSEG)
        band = (f >= 0.05) & (f <= 2.0)
        slope = np.polyfit(np.log10(f[band]), np.log10(pxx[band]), 1)[0]
        level = np.mean(pxx[band] * (f[band] / road.ISO8608_N0) ** 2)
        assert slope == pytest.approx(-2.0, abs=0.05)
        assert level == pytest.approx(road.ISO8608_GD0["C"], rel=0.05)


def test_coherence_model_limits() -> None:
    # x K1(x) -> 1 as x -> 0 and decays monotonically; rho(0.1 c/m, 1.5 m) = 0.6226
    n = np.array([0.0, 1e-6, 0.01, 0.1, 1.0])
    g = road.iso8608_coherence(n, 1.5)
    assert g[0] == 1.0 and g[1] == pytest.approx(1.0, abs=1e-8)
    assert np.all(np.diff(g) < 0)
    from scipy.special import k1

    x = 2 * np.pi * 0.1 * 1.5
    assert np.sqrt(g[3]) == pytest.approx(x * k1(x), rel=1e-12)
    assert g[4] < 1e-3
