"""Fuzz: sweep TOML files with random types and values through the parser and the CLI.

Every file is either accepted (and its first run gives finite metrics or a failed
run with a one-line error) or refused by ``halfcar sweep`` with exit code 2 and
one stderr line; never a traceback, another exception or a hang.
"""

from __future__ import annotations

import contextlib
import io
import itertools
import json
import math
import tempfile
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from halfcar_mj import sweep
from halfcar_mj.cli import main
from halfcar_mj.errors import HalfcarError

_KEYS = ("name", "description", "scenario", "controllers", "duration", "x0", "design",
         "batch_size", "bogus")
_SWEPT = ("sprung_mass", "spring_stiffness", "front_tire_stiffness", "cg_to_front", "speed",
          "road_class", "road_seed", "tire_damping", "bogus_field")


def _toml(value) -> str:
    """A TOML literal of a scalar, list or inline table."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return "{" + ", ".join(f"{k} = {_toml(v)}" for k, v in value.items()) + "}"


_ints = st.one_of(st.integers(-3, 12), st.integers(-(2**63), 2**63 - 1))
_floats = st.one_of(st.floats(-2.0, 40.0), st.floats(allow_nan=True, allow_infinity=True),
                    st.sampled_from([0.0, -0.0, 1e300, -1e-300, 0.2]))
_strings = st.sampled_from(["", "C", "Z", "seed", "no", "false", "1e3", "lqr", "nominal",
                            "normal", "perturbed", "passive"])
_scalars = st.one_of(st.booleans(), _ints, _floats, _strings)
_values = st.recursive(
    _scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4),
        st.dictionaries(st.sampled_from(["relative", "range", "points", "choice",
                                         "distribution", "x"]), inner, max_size=3)),
    max_leaves=6)


_num = st.one_of(st.floats(-2.0, 40.0), _scalars)
_plausible = st.one_of(
    st.lists(_num, min_size=1, max_size=3),
    st.fixed_dictionaries({"relative": _num}),
    st.fixed_dictionaries({"relative": _num, "points": st.one_of(st.integers(-1, 3), _num)}),
    st.fixed_dictionaries({"range": st.lists(_num, min_size=2, max_size=2),
                           "points": st.one_of(st.integers(0, 3), _num)}),
    st.fixed_dictionaries({"range": st.lists(st.one_of(st.integers(-2, 30), _num),
                                             min_size=2, max_size=2)}),
    st.fixed_dictionaries({"choice": st.lists(_num, min_size=1, max_size=3)}),
    st.fixed_dictionaries({"relative": _num, "distribution": _strings}),
    st.lists(st.sampled_from(["A", "C", "H", "c", "Z", 1, True]), min_size=1, max_size=3),
)
_entry = st.one_of(_plausible, _plausible, _plausible, _values)


def _maybe(good: str, key: str, draw) -> str:
    """The good line most of the time, else the key with a random value."""
    return good if draw(st.integers(0, 9)) else f"{key} = {_toml(draw(_values))}"


@st.composite
def sweep_files(draw) -> str:
    lines = [_maybe('scenario = "seed"', "scenario", draw),
             _maybe('controllers = ["passive", "lqr"]', "controllers", draw)]
    lines.append(_maybe(f"duration = {draw(st.sampled_from([0.05, 0.1]))}", "duration", draw))
    if not draw(st.integers(0, 3)):
        for key in draw(st.lists(st.sampled_from(_KEYS[5:]), max_size=2, unique=True)):
            lines.append(f"{key} = {_toml(draw(_values))}")
    if draw(st.booleans()):
        lines.append("[grid]")
        for name in draw(st.lists(st.sampled_from(_SWEPT), max_size=2, unique=True)):
            lines.append(f"{name} = {_toml(draw(_entry))}")
    if draw(st.booleans()):
        lines.append("[monte_carlo]")
        lines.append(_maybe(f"samples = {draw(st.integers(-1, 3))}", "samples", draw))
        for name in draw(st.lists(st.sampled_from(_SWEPT), max_size=2, unique=True)):
            lines.append(f"{name} = {_toml(draw(_entry))}")
    if draw(st.booleans()):
        lines.append("[road]")
        for name in draw(st.lists(st.sampled_from(["ds", "length", "fade_in", "x"]),
                                  max_size=2, unique=True)):
            lines.append(f"{name} = {_toml(draw(_num))}")
    return "\n".join(lines) + "\n"


def _finite_or_failed(row: dict) -> None:
    if row["status"] == "ok":  # a record that never settles has settling time inf
        assert all(math.isfinite(v) or (k.startswith("settling_time") and v == math.inf)
                   for k, v in row["metrics"].items()), row["metrics"]
    else:
        assert row["status"] == "failed" and "\n" not in row["error"], row["error"]


@pytest.mark.slow
@settings(max_examples=200, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(text=sweep_files())
def test_random_sweep_files_are_refused_in_one_line_or_run(text: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "fuzz.toml"
        path.write_text(text)
        t0 = time.perf_counter()
        try:
            sw = sweep.load_sweep(path)
            head = list(itertools.islice(sweep.iter_specs(sw), 2))
        except HalfcarError as exc:
            event("refused: " + str(exc).partition(": ")[2][:20])
            assert "\n" not in str(exc) and "fuzz.toml" in str(exc), str(exc)
            # The CLI refuses it in one line, exit 2, before any cluster is started.
            err = io.StringIO()
            with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                rc = main(["sweep", str(path), "--out", str(Path(tmp) / "r.sqlite"),
                           "--quiet"])
            assert rc == 2
            lines = err.getvalue().strip().splitlines()
            assert len(lines) == 1 and lines[0].startswith("halfcar sweep: error: ")
            assert not (Path(tmp) / "r.sqlite").exists()
            return
        finally:
            assert time.perf_counter() - t0 < 10.0
        event("accepted")
        assert 1 <= sw.n_runs <= sweep.MAX_RUNS and head
        # A tiny real run of the first spec (0.05 s): finite metrics, or a failed run.
        if sw.run_duration <= 1.0:
            (row,) = sweep.run_batch(head[:1])
            _finite_or_failed(row)
