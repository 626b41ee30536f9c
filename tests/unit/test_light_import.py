"""``import halfcar_mj`` is light; its lazily exported names still resolve (subprocesses)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

#: Modules that ``import halfcar_mj`` must not load (issue 17 item 5).
HEAVY = ("scipy.signal", "control", "slycot", "osqp", "numba", "dask", "distributed")


def _loaded(code: str) -> list[str]:
    probe = (f"import sys, json\n{code}\n"
             f"print(json.dumps([m for m in {list(HEAVY) + ['numpy', 'mujoco']!r} "
             f"if m in sys.modules]))")
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_import_loads_no_heavy_module() -> None:
    assert _loaded("import halfcar_mj") == []


def test_simulate_needs_no_design_or_batch_library() -> None:
    # simulate needs numpy and MuJoCo, but python-control, numba and Dask only when
    # a controller or a batch that uses them is built.
    loaded = _loaded("from halfcar_mj import simulate, make, VehicleParams, load_scenario")
    assert set(loaded) <= {"numpy", "mujoco"}, loaded


@pytest.mark.parametrize("name", ["QuarterCarParams", "VehicleParams", "RollCarParams",
                                  "FullCarParams", "VEHICLES", "make", "simulate",
                                  "simulate_many", "RunFailure", "SimResult", "Scenario",
                                  "load_scenario", "metrics", "road", "ParameterError"])
def test_lazy_names_resolve_and_are_listed(name) -> None:
    code = (f"import halfcar_mj\nobj = halfcar_mj.{name}\nassert obj is not None\n"
            f"assert {name!r} in dir(halfcar_mj) and {name!r} in halfcar_mj.__all__\n"
            f"from halfcar_mj import {name} as again\nassert again is obj")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr


def test_exports_are_the_right_objects() -> None:
    import halfcar_mj
    from halfcar_mj import controllers, params

    assert halfcar_mj.QuarterCarParams is params.QuarterCarParams
    assert halfcar_mj.FullCarParams is params.FullCarParams
    assert halfcar_mj.VEHICLES == params.VEHICLES
    assert halfcar_mj.make is controllers.make
    assert halfcar_mj.make("passive", halfcar_mj.QuarterCarParams()) is not None
    assert sorted(halfcar_mj._LAZY) == sorted(set(halfcar_mj.__all__) - {
        "VEHICLES", "HalfcarError", "ParameterError", "RenderError", "ScenarioError"})
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        halfcar_mj.nope  # noqa: B018


def test_simulate_stays_the_function_after_its_module_is_imported() -> None:
    code = ("import halfcar_mj\nimport halfcar_mj.simulate\nfrom halfcar_mj.simulate import "
            "SimResult\nassert callable(halfcar_mj.simulate), halfcar_mj.simulate\n"
            "assert halfcar_mj.simulate.__module__ == 'halfcar_mj.simulate'\n"
            "assert sys.modules['halfcar_mj.simulate'].SimResult is SimResult\n")
    proc = subprocess.run([sys.executable, "-c", "import sys\n" + code], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr


def test_version_is_lazy_and_from_metadata() -> None:
    from importlib import metadata

    import halfcar_mj

    assert halfcar_mj.__version__ == metadata.version("halfcar-mj")
