"""Every vehicle on a long ISO 8608 road: MuJoCo RMS body acceleration vs the PSD integral.

The oracle is :func:`halfcar_mj.spectral.rms_from_road_psd`: the linear model's
response with the wheelbase delay between front and rear and the isotropic
left/right coherence, integrated over the generator's band (0.011 to 12.5
cycles/m at ds = 2 cm). It is evaluated twice: for the continuous model and
for MuJoCo's 1 ms semi-implicit Euler step (``dt``). The Euler step is not
negligible for the LQR loops of the default vehicles: it raises the RMS by
1.8-3.6 % (quarter 3.6, pitch 1.9, roll 1.8, full 3.0 %); for the passive cars
by 0.3-0.6 % (measured December 2026; the test prints them). The 2 % bound is
checked against the Euler-aware oracle; MuJoCo at a 0.25 ms step is checked
against the continuous oracle.

How the realisation error is removed (else it is ~1 % for 150 s):

* The ISO road of :func:`halfcar_mj.road.iso8608` is a sum of cosines periodic
  over its grid (one inverse FFT). With ``fade_in=0`` it is repeated once, and
  the RMS is taken over exactly one period after the transient has decayed to
  1e-6 of its start (slowest closed-loop pole): the harmonics are then exactly
  orthogonal and a one-track vehicle's mean square is the line sum of
  ``|H|^2 Gd dn`` with no cross terms.
* A two-track road's right track has a random part ``Z_I`` independent of the
  left track. Its cross terms with the left track have zero mean but not zero
  value on one road; the antithetic road, the same left track and
  ``rho Z_L - sqrt(1 - rho^2) Z_I`` on the right (a phase shift of pi of every
  random line: an equally likely road of the same statistics), cancels them.
  The RMS of a two-track vehicle is over the pair; each road's own deviation
  is reported too.

The wheels sit on grid samples (s_start and the axle positions are multiples of
ds = speed dt), so the road seen by each wheel is the grid itself. Half a cell
off the grid the linear interpolation filters the road by cos(pi n ds), which
costs the LQR loops 0.6-1.2 % of RMS; a test checks that this is the whole gap.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.integrate

from halfcar_mj import analytic, road, spectral
from halfcar_mj.controllers import make
from halfcar_mj.model import ModelOptions
from halfcar_mj.params import FullCarParams, QuarterCarParams, RollCarParams, VehicleParams
from halfcar_mj.road import RoadProfile
from halfcar_mj.scenario import Scenario
from halfcar_mj.simulate import simulate
from halfcar_mj.vehicles import layout

pytestmark = pytest.mark.slow

SPEED = 20.0          # m/s
CLASS = "B"
TRACK = 1.5           # m, distance between the road's tracks (the vehicles' track)
WINDOW = 150.0        # s, one road period: 3000 m
S_START = 10.0        # m
DS = road.DEFAULT_DS  # m, = SPEED * dt at 1 ms
DT = 1e-3             # s
BAND = (0.011, 0.25 / DS)
SEED = 3
TRANSIENT = 1e-6      # the initial transient decays to this fraction before the window
MIN_SETTLE = 10.0     # s

VEHICLES = {
    "quarter": QuarterCarParams(),
    "quarter-ctms-bus": QuarterCarParams.preset("ctms-bus"),  # tire damping 15020 N s/m
    "pitch": VehicleParams(),
    "roll": RollCarParams(),
    "full": FullCarParams(),
}


def _periodic_roads(window: float = WINDOW, ds: float = DS, seed: int = SEED):
    """The ISO road over one period and its antithetic twin, each repeated twice."""
    length = SPEED * window - ds  # M samples, period M ds = SPEED * window
    one = road.iso8608(CLASS, seed, length=length, ds=ds, n_max=BAND[1], fade_in=0.0,
                       track_width=TRACK)
    m = one.z.size
    assert math.isclose(m * ds, SPEED * window, rel_tol=1e-12)
    n_k = np.arange(m // 2 + 1) / (m * ds)
    rho = np.sqrt(road.iso8608_coherence(n_k, TRACK))
    twin = np.fft.irfft(2.0 * rho * np.fft.rfft(one.z) - np.fft.rfft(one.z_right), n=m)
    roads = [RoadProfile.two_track(f"iso8608-{CLASS}-periodic-{i}", np.tile(one.z, 2),
                                   np.tile(right, 2), ds)
             for i, right in enumerate((one.z_right, twin))]
    return roads, m


def _settle(params, K) -> float:
    A, B, _ = analytic.matrices(params)
    gain = np.zeros((B.shape[1], A.shape[0])) if K is None else K
    sigma = float(np.min(-np.linalg.eigvals(A - B @ gain).real))
    assert sigma > 0
    return max(MIN_SETTLE, math.ceil(math.log(1.0 / TRANSIENT) / sigma))


def _mujoco_mean_squares(params, controller: str, dt: float = DT, window: float = WINDOW,
                         s_start: float = S_START):
    ds = SPEED * dt
    roads, m = _periodic_roads(window, ds)
    ctrl = make(controller, params)
    K = getattr(ctrl, "K", None)
    settle = _settle(params, K)
    two_track = any(c.track == "right" for c in layout(params).corners)
    out, peak = [], 0.0
    for rd in roads if two_track else roads[:1]:
        sc = Scenario(name="iso-rms", speed=SPEED, duration=settle + window + 2 * dt,
                      s_start=s_start, model=ModelOptions(timestep=dt))
        r = simulate(ctrl, sc, params=params, road=rd, speed=SPEED)
        k0 = int(round(settle / dt))
        acc = r.z_c_acc[k0:k0 + m]
        assert acc.size == m  # exactly one road period
        out.append(float(np.mean(acc**2)))
        peak = max(peak, float(np.max(np.abs(r.u_cmd))))
    return out, K, peak, two_track


@pytest.mark.parametrize("controller", ["passive", "lqr"])
@pytest.mark.parametrize("vehicle", list(VEHICLES))
def test_mujoco_rms_matches_psd_integral(vehicle: str, controller: str) -> None:
    params = VEHICLES[vehicle]
    ms, K, peak, two_track = _mujoco_mean_squares(params, controller)
    assert peak < ModelOptions().u_max[0]  # never saturated: the linear regime
    width = TRACK if two_track else None
    euler = spectral.rms_from_road_psd(params, K, CLASS, SPEED, BAND, width, dt=DT)
    cont = spectral.rms_from_road_psd(params, K, CLASS, SPEED, BAND, width)
    rms = math.sqrt(float(np.mean(ms)))
    dev = rms / euler - 1.0
    single = [math.sqrt(v) / euler - 1.0 for v in ms]
    print(f"\n{vehicle:17s} {controller:7s} MuJoCo {rms:.5f} m/s^2, oracle Euler {euler:.5f} "
          f"({100 * dev:+.4f} %), continuous {cont:.5f} ({100 * (rms / cont - 1):+.3f} %), "
          f"Euler effect {100 * (euler / cont - 1):+.3f} %, each road "
          f"{', '.join(f'{100 * s:+.3f} %' for s in single)}")
    assert abs(dev) < 0.02
    # With the periodic window (and the antithetic pair) the agreement is far tighter.
    assert abs(dev) < 1e-3


def test_small_step_matches_the_continuous_integral() -> None:
    """At 0.25 ms the quarter-car LQR (the largest Euler effect at 1 ms) meets the
    continuous oracle; the remaining gap is the Euler oracle's at that step."""
    params = VEHICLES["quarter"]
    dt = 2.5e-4
    ms, K, _, _ = _mujoco_mean_squares(params, "lqr", dt=dt, window=50.0)
    rms = math.sqrt(ms[0])
    cont = spectral.rms_from_road_psd(params, K, CLASS, SPEED, BAND)
    euler = spectral.rms_from_road_psd(params, K, CLASS, SPEED, BAND, dt=dt)
    print(f"\nquarter lqr dt 0.25 ms: MuJoCo {rms:.5f}, continuous {cont:.5f} "
          f"({100 * (rms / cont - 1):+.3f} %), Euler {euler:.5f} "
          f"({100 * (rms / euler - 1):+.4f} %)")
    assert abs(rms / cont - 1.0) < 0.02
    assert abs(rms / euler - 1.0) < 1e-3


@pytest.mark.parametrize("vehicle", ["pitch", "full"])
def test_wheels_between_grid_samples_see_the_interpolated_road(vehicle: str) -> None:
    """Half a cell off the grid every wheel reads (z_i + z_i+1) / 2: the road is filtered
    by cos(pi n ds). The LQR body acceleration loses 0.6 % (pitch) and 1.2 % (full car)
    of RMS to it; with that filter in the integrand the oracle agrees again."""
    params = VEHICLES[vehicle]
    ms, K, _, two_track = _mujoco_mean_squares(params, "lqr", s_start=S_START + DS / 2)
    rms = math.sqrt(float(np.mean(ms)))
    width = TRACK if two_track else None
    u = np.linspace(math.log(BAND[0]), math.log(BAND[1]), 64001)
    n = np.exp(u)
    g = spectral.output_psd(params, K, n, CLASS, SPEED, width, dt=DT) * n
    plain = math.sqrt(scipy.integrate.simpson(g, x=u))
    assert plain == pytest.approx(
        spectral.rms_from_road_psd(params, K, CLASS, SPEED, BAND, width, dt=DT), rel=1e-6)
    filtered = math.sqrt(scipy.integrate.simpson(g * np.cos(np.pi * n * DS) ** 2, x=u))
    print(f"\n{vehicle} lqr half a cell off the grid: MuJoCo {rms:.5f}, oracle {plain:.5f} "
          f"({100 * (rms / plain - 1):+.3f} %), with cos(pi n ds) {filtered:.5f} "
          f"({100 * (rms / filtered - 1):+.4f} %)")
    assert abs(rms / plain - 1.0) < 0.02
    assert abs(rms / filtered - 1.0) < 1e-3 < abs(rms / plain - 1.0)


# ----------------------------------------------------------------- symmetry checks


def _full_from_pitch(p: VehicleParams) -> FullCarParams:
    """The full car whose axles are the pitch car's corners split in two halves."""
    half = {}
    for axle in ("front", "rear"):
        for field in ("unsprung_mass", "spring_stiffness", "damping", "tire_stiffness",
                      "tire_damping"):
            half[f"{axle}_{field}"] = getattr(p, f"{axle}_{field}") / 2.0
    return FullCarParams(sprung_mass=p.sprung_mass, pitch_inertia=p.pitch_inertia,
                         cg_to_front=p.cg_to_front, cg_to_rear=p.cg_to_rear, **half)


def _one_track_road():
    # Flat under the wheels at t = 0 (the random part starts at 20 m): both cars start at
    # rest in the same pose.
    return road.iso8608(CLASS, SEED, length=S_START + SPEED * 20.0 + 10.0, start=20.0)


def test_full_car_on_equal_tracks_is_the_pitch_car() -> None:
    pitch = VehicleParams(front_tire_damping=300.0, rear_tire_damping=200.0)
    full = _full_from_pitch(pitch)
    rd = _one_track_road()
    sc = Scenario(name="iso-one-track", speed=SPEED, duration=20.0, s_start=S_START)
    rp = simulate("passive", sc, params=pitch, road=rd, speed=SPEED)
    # Both start at the static equilibrium on the road under their wheels (x0 = 0; the
    # full car's absolute state is placed there by simulate).
    rf = simulate("passive", sc, params=full, road=rd, speed=SPEED)
    for name in ("z_c", "phi", "z_c_acc", "phi_acc"):
        a, b = getattr(rp, name), getattr(rf, name)
        scale = float(np.max(np.abs(a)))
        assert scale > 0
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-9 * scale, err_msg=name)
    assert np.max(np.abs(rf.roll)) <= 1e-12
    # and the oracle: the same RMS bounce and pitch acceleration
    for output in ("body_acc", "pitch_acc"):
        a = spectral.rms_from_road_psd(pitch, None, CLASS, SPEED, output=output)
        b = spectral.rms_from_road_psd(full, None, CLASS, SPEED, output=output)
        assert b == pytest.approx(a, rel=1e-9)


def test_roll_car_on_a_symmetric_road_does_not_roll() -> None:
    params = RollCarParams(antiroll_stiffness=5000.0)
    rd = _one_track_road()
    sc = Scenario(name="iso-one-track", speed=SPEED, duration=20.0, s_start=S_START)
    for controller in ("passive", "lqr"):
        r = simulate(controller, sc, params=params, road=rd, speed=SPEED)
        assert np.max(np.abs(r.z_c_acc)) > 0.1  # it is driven
        assert np.max(np.abs(r.roll)) <= 1e-12
        assert np.max(np.abs(r.roll_acc)) <= 1e-9
