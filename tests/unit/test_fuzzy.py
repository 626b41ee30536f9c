"""Tests of the Mamdani fuzzy PD system and controller (halfcar_mj.controllers.fuzzy)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from halfcar_mj.controllers import fuzzy as fz
from halfcar_mj.controllers.base import OBS_INDEX, OBS_SIZE, Controller
from halfcar_mj.controllers.fuzzy import SEED_RULES, FuzzyPD, FuzzyPDController
from halfcar_mj.errors import ParameterError

skfuzzy_control = pytest.importorskip("skfuzzy.control")

# scikit-fuzzy 0.5.0 calls np.maximum(a, b, out) positionally in
# CrispValueCalculator.find_memberships, which numpy >= 2.4 deprecates.
SKFUZZY_NP_MAXIMUM = pytest.mark.filterwarnings(
    "ignore:Passing more than 2 positional arguments to np.maximum:DeprecationWarning"
)

# The seed paper's rule table (section 3.1), written out: (e label, de label, u label).
PAPER_RULES = [
    (-2, -2, +4), (-2, -1, +3), (-2, 0, +2), (-2, +1, +1), (-2, +2, 0),
    (-1, -2, +3), (-1, -1, +2), (-1, 0, +1), (-1, +1, 0), (-1, +2, -1),
    (0, -2, +2), (0, -1, +1), (0, 0, 0), (0, +1, -1), (0, +2, -2),
    (+1, -2, +1), (+1, -1, 0), (+1, 0, -1), (+1, +1, -2), (+1, +2, -3),
    (+2, -2, 0), (+2, -1, -1), (+2, 0, -2), (+2, +1, -3), (+2, +2, -4),
]  # fmt: skip

TOL = 1e-9


@pytest.fixture(scope="module")
def fis() -> FuzzyPD:
    return FuzzyPD()


@pytest.fixture(scope="module")
def sim(fis):
    return skfuzzy_control.ControlSystemSimulation(fis.to_skfuzzy())


def sk_compute(sim, e: float, de: float) -> float:
    sim.input["e"] = e
    sim.input["de"] = de
    sim.compute()
    return sim.output["u"]


inputs = st.one_of(
    st.floats(-1.5, 1.5),
    st.floats(-1e6, 1e6),
    st.sampled_from([-1.0, -0.75, -0.5, -0.25, 0.0, 0.01, 0.25, 0.5, 1.0, -1.01, 2.0]),
)


# ----------------------------------------------------------------------- skfuzzy


@SKFUZZY_NP_MAXIMUM
@settings(max_examples=150, deadline=None)
@given(e=inputs, de=inputs)
def test_evaluate_matches_skfuzzy(fis, sim, e, de):
    ref = sk_compute(sim, e, de)
    assert abs(fis.evaluate(e, de) - ref) <= TOL
    assert abs(fis.evaluate_numpy(e, de) - ref) <= TOL


@SKFUZZY_NP_MAXIMUM
def test_evaluate_matches_skfuzzy_special_points(fis, sim):
    special = [-math.inf, -5.0, -1.0, -0.5, -0.005, 0.0, 0.125, 0.5, 1.0, 1.0 + 1e-12, math.inf]
    for e in special:
        for de in special:
            assert abs(fis.evaluate(e, de) - sk_compute(sim, e, de)) <= TOL, (e, de)


@SKFUZZY_NP_MAXIMUM
@pytest.mark.parametrize(
    "options",
    [
        {"rules": [(0, 0, 0), (2, 2, -4), (-1, 1, 3)]},  # sparse: unused output terms
        {"input_sigma": 0.02, "output_sigma": 0.01},  # narrow terms, underflowing tails
        {
            "input_centers": [-1.0, -0.3, 0.0, 0.6, 1.0],
            "input_sigma": [0.2, 0.1, 0.15, 0.3, 0.2],
            "output_sigma": 0.2,
            "n_input": 51,
            "n_output": 74,
        },
    ],
)
def test_custom_systems_match_skfuzzy(options):
    custom = FuzzyPD(**options)
    custom_sim = skfuzzy_control.ControlSystemSimulation(custom.to_skfuzzy())
    rng = np.random.default_rng(7)
    for e, de in rng.uniform(-1.3, 1.3, (40, 2)):
        assert abs(custom.evaluate(e, de) - sk_compute(custom_sim, e, de)) <= TOL


def test_to_skfuzzy_structure(fis):
    system = fis.to_skfuzzy()
    antecedents = {a.label: a for a in system.antecedents}
    consequents = {c.label: c for c in system.consequents}
    assert set(antecedents) == {"e", "de"}
    assert set(consequents) == {"u"}
    u = consequents["u"]
    assert u.defuzzify_method == "centroid"
    assert list(u.terms) == ["-4", "-3", "-2", "-1", "0", "+1", "+2", "+3", "+4"]
    for var in antecedents.values():
        assert list(var.terms) == ["-2", "-1", "0", "+1", "+2"]
        np.testing.assert_array_equal(var.universe, fis.input_universe)
        for k, term in enumerate(var.terms.values()):
            np.testing.assert_array_equal(term.mf, fis.input_mf[k])
    for k, term in enumerate(u.terms.values()):
        np.testing.assert_array_equal(term.mf, fis.output_mf[k])
    assert len(list(system.rules)) == 25


# ------------------------------------------------------------------- rule base


def test_rule_table_is_the_papers(fis):
    assert len(fis.rules) == 25
    assert sorted(fis.rules) == sorted(PAPER_RULES)
    assert sorted(SEED_RULES) == sorted(PAPER_RULES)
    assert all(type(v) is int for row in fis.rules for v in row)


def test_default_terms_and_universes(fis):
    np.testing.assert_allclose(fis.input_centers, np.linspace(-1, 1, 5), atol=1e-15)
    np.testing.assert_allclose(fis.output_centers, np.linspace(-1, 1, 9), atol=1e-15)
    assert fis.input_labels == (-2, -1, 0, 1, 2)
    assert fis.output_labels == tuple(range(-4, 5))
    for centers, sigma in (
        (fis.input_centers, fis.input_sigma),
        (fis.output_centers, fis.output_sigma),
    ):
        spacing = centers[1] - centers[0]
        np.testing.assert_allclose(sigma, 0.5 / math.sqrt(2 * math.log(2)) * spacing)
        # neighbouring memberships cross at 0.5, half-way between the centres
        assert math.exp(-((spacing / 2) ** 2) / (2 * sigma[0] ** 2)) == pytest.approx(0.5)
    for uni in (fis.input_universe, fis.output_universe):
        assert uni.shape == (fz.DEFAULT_N_INPUT,)
        assert uni[0] == -1.0
        assert uni[-1] == 1.0
        np.testing.assert_array_equal(uni, -uni[::-1])
        assert np.all(np.diff(uni) > 0)
    assert fis.input_mf.shape == (5, 201)
    assert fis.output_mf.shape == (9, 201)
    with pytest.raises(ValueError, match="read-only"):
        fis.input_universe[0] = 0.0  # read-only


# ------------------------------------------------------------------- evaluator


def test_numba_matches_numpy_path(fis):
    rng = np.random.default_rng(3)
    e, de = rng.uniform(-1.5, 1.5, (2, 400))
    np.testing.assert_allclose(fis.evaluate(e, de), fis.evaluate_numpy(e, de), rtol=0, atol=1e-12)


@pytest.mark.slow  # compiles the generic scan kernel
def test_linear_scan_fallback_matches_fast_crossings(fis):
    # Kernels use the unimodality of the sampled Gaussians; the generic scan must agree.
    ip = fis._ip.copy()
    ip[-fis.output_centers.size :] = -1
    rng = np.random.default_rng(4)
    for e, de in rng.uniform(-1.2, 1.2, (200, 2)):
        assert abs(fz._evaluate_scalar(e, de, fis._fp, ip) - fis.evaluate(e, de)) <= 1e-13


def test_broadcasting_and_return_types(fis):
    e = np.linspace(-1.2, 1.2, 3).reshape(3, 1)
    de = np.linspace(-0.9, 0.9, 4)
    out = fis.evaluate(e, de)
    assert out.shape == (3, 4)
    for i in range(3):
        for j in range(4):
            assert out[i, j] == pytest.approx(fis.evaluate(float(e[i, 0]), float(de[j])), abs=1e-15)
    scalar = fis.evaluate(0.3, -0.1)
    assert isinstance(scalar, float)
    assert isinstance(fis.evaluate(np.float64(0.3), 0), float)
    assert isinstance(fis.evaluate(np.array(0.3), np.array(-0.1)), float)
    assert fis.evaluate(np.array(0.3), np.array(-0.1)) == pytest.approx(scalar, abs=1e-15)
    pair = fis.evaluate(np.array([0.3, -0.2]), np.array([-0.1, 0.4]))
    assert pair.shape == (2,)
    assert pair[0] == pytest.approx(scalar, abs=1e-15)
    assert fis.evaluate([0.3, -0.2], 0.4).shape == (2,)
    strided = np.linspace(-1, 1, 10)[::2]
    np.testing.assert_allclose(
        fis.evaluate(strided, strided), fis.evaluate(strided.copy(), strided.copy()), atol=0
    )
    assert fis.evaluate(np.empty((0,)), np.empty((0,))).shape == (0,)
    assert math.isnan(fis.evaluate(math.nan, 0.0))
    assert math.isnan(fis.evaluate_numpy(0.0, math.nan))


@settings(max_examples=100, deadline=None)
@given(e=st.floats(-3, 3), de=st.floats(-3, 3))
def test_odd_symmetry_and_range(fis, e, de):
    u = fis.evaluate(e, de)
    assert abs(fis.evaluate(-e, -de) + u) <= 1e-12
    assert -1.0 <= u <= 1.0


def test_zero_at_origin(fis):
    assert abs(fis.evaluate(0.0, 0.0)) <= 1e-12
    assert abs(fis.evaluate_numpy(0.0, 0.0)) <= 1e-12


def test_decreasing_in_error_and_rate(fis):
    grid = np.linspace(-1.2, 1.2, 241)
    zeros = np.zeros_like(grid)
    assert np.all(np.diff(fis.evaluate(grid, zeros)) <= 1e-12)
    assert np.all(np.diff(fis.evaluate(zeros, grid)) <= 1e-12)
    assert fis.evaluate(0.5, 0.0) < 0.0 < fis.evaluate(-0.5, 0.0)
    assert fis.evaluate(1.0, 1.0) < -0.5  # (+2, +2) -> -4, the strongest push down


def test_settings_round_trip(fis):
    cfg = fis.settings()
    json.dumps(cfg)
    again = FuzzyPD(**cfg)
    assert again.rules == fis.rules
    np.testing.assert_array_equal(again.input_mf, fis.input_mf)
    np.testing.assert_array_equal(again.output_mf, fis.output_mf)


# --------------------------------------------------------------------- errors


@pytest.mark.parametrize(
    ("options", "name"),
    [
        ({"input_sigma": math.nan}, "input_sigma"),
        ({"input_sigma": -0.1}, "input_sigma"),
        ({"input_sigma": 0.0}, "input_sigma"),
        ({"input_sigma": [0.1, 0.2]}, "input_sigma"),
        ({"output_sigma": math.inf}, "output_sigma"),
        ({"output_sigma": "wide"}, "output_sigma"),
        ({"input_centers": [-1, 0, 1, 2, 3]}, "input_centers"),
        ({"input_centers": [-1, 0.5, 0, 0.7, 1]}, "input_centers"),
        ({"input_centers": [-1, -0.5, 0.5, 1]}, "input_centers"),
        ({"input_centers": [-1, math.nan, 1]}, "input_centers"),
        ({"output_centers": [[0.0]]}, "output_centers"),
        ({"n_input": 2}, "n_input"),
        ({"n_input": 101.0}, "n_input"),
        ({"n_output": True}, "n_output"),
        ({"rules": []}, "rules"),
        ({"rules": "abc"}, "rules"),
        ({"rules": 5}, "rules"),
        ({"rules": [(0, 0)]}, "rules[0]"),
        ({"rules": [(0, 0, 0), (1, 1, 9)]}, "rules[1][2]"),
        ({"rules": [(3, 0, 0)]}, "rules[0][0]"),
        ({"rules": [(0, 0.5, 0)]}, "rules[0][1]"),
        ({"rules": [(True, 0, 0)]}, "rules[0][0]"),
        ({"rules": [(0, 0, 0), (0, 0, 1)]}, "rules[1]"),
        ({"input_centers": np.linspace(-1, 1, 7)}, "rules"),
    ],
)
def test_fuzzypd_bad_options(options, name):
    with pytest.raises(ParameterError) as info:
        FuzzyPD(**options)
    message = str(info.value)
    assert message.startswith(name + " ")
    assert "got" in message
    assert "\n" not in message


@pytest.mark.parametrize(
    ("options", "name"),
    [
        ({"e_scale": -1.0}, "e_scale"),
        ({"e_scale": 0.0}, "e_scale"),
        ({"e_scale": math.nan}, "e_scale"),
        ({"de_scale": 0}, "de_scale"),
        ({"de_scale": math.inf}, "de_scale"),
        ({"force_scale": -3000.0}, "force_scale"),
        ({"force_scale": "3000"}, "force_scale"),
        ({"error": "body"}, "error"),
        ({"error": 1}, "error"),
        ({"fis": "mamdani"}, "fis"),
    ],
)
def test_controller_bad_options(options, name):
    with pytest.raises(ParameterError) as info:
        FuzzyPDController(**options)
    message = str(info.value)
    assert message.startswith(name + " ")
    assert repr(options[name]) in message or str(options[name]) in message
    assert "\n" not in message


def test_error_message_wording():
    with pytest.raises(ParameterError, match=r"^e_scale must be a finite number > 0 .*got -1\.0$"):
        FuzzyPDController(e_scale=-1.0)


# ----------------------------------------------------------------- controller


def make_obs(**values: float) -> np.ndarray:
    """A pitch-car observation from Table 1 names, with the derived blocks consistent."""
    from halfcar_mj.controllers.base import obs_layout

    obs = np.zeros(OBS_SIZE)
    for name, value in values.items():
        obs[OBS_INDEX[name]] = value
    ol = obs_layout()
    x = obs[:8]
    obs[ol.corner_v] = x[4:6]
    obs[ol.travel] = x[0:2]
    obs[ol.travel_rate] = x[4:6] - x[6:8]
    obs[ol.wheel_v] = x[6:8]
    return obs


def test_controller_corner_mode(fis):
    ctrl = FuzzyPDController(fis=fis)
    assert isinstance(ctrl, Controller)
    assert ctrl.name == "fuzzy"
    obs = make_obs(z_sf=0.02, z_sr=-0.07, x5=0.1, x6=-0.3, x1=0.5, x7=9.0)
    forces = ctrl(obs)
    assert forces.shape == (2,)
    assert forces.dtype == np.float64
    expected = [
        3000.0 * fis.evaluate(0.02 / 0.05, 0.1 / 0.5),
        3000.0 * fis.evaluate(-0.07 / 0.05, -0.3 / 0.5),
    ]
    np.testing.assert_allclose(forces, expected, rtol=1e-14, atol=1e-12)
    # body high and rising at the front -> pushed down; low and falling at the rear -> up
    assert forces[0] < 0.0 < forces[1]
    obs.flags.writeable = False
    again = ctrl(obs)
    np.testing.assert_array_equal(again, forces)
    assert again is not forces
    ctrl.reset()
    np.testing.assert_array_equal(ctrl(obs), forces)


def test_controller_suspension_mode():
    fis = FuzzyPD()
    ctrl = FuzzyPDController(
        error="suspension", e_scale=0.1, de_scale=1.0, force_scale=1500.0, fis=fis
    )
    obs = make_obs(x1=0.03, x2=-0.01, x5=0.4, x6=0.1, x7=0.1, x8=0.5, z_sf=9.0, z_sr=-9.0)
    expected = [
        1500.0 * fis.evaluate(0.03 / 0.1, (0.4 - 0.1) / 1.0),
        1500.0 * fis.evaluate(-0.01 / 0.1, (0.1 - 0.5) / 1.0),
    ]
    np.testing.assert_allclose(ctrl(obs), expected, rtol=1e-14, atol=1e-12)
    assert ctrl(obs)[0] < 0.0 < ctrl(obs)[1]


def test_controller_zero_observation_gives_zero_force():
    forces = FuzzyPDController()(np.zeros(OBS_SIZE))
    np.testing.assert_allclose(forces, 0.0, atol=1e-9)


def test_controller_settings():
    ctrl = FuzzyPDController(e_scale=0.04)
    cfg = ctrl.settings()
    json.dumps(cfg)
    assert cfg["error"] == "corner"
    assert cfg["e_scale"] == 0.04
    assert cfg["de_scale"] == 0.5
    assert cfg["force_scale"] == 3000.0
    assert FuzzyPD(**cfg["fis"]).rules == ctrl.fis.rules
