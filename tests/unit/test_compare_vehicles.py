"""``compare --vehicle V`` on every shipped scenario: the initial error is mapped by meaning.

Issue 18, item 6: on 079d28b ``halfcar compare --vehicle quarter --scenario seed``
was refused because the seed's 8-value x0 does not fit the quarter car.
"""

import dataclasses
import math
import subprocess
import sys

import numpy as np
import pytest

from halfcar_mj.compare import compare
from halfcar_mj.scenario import first_event, load_scenario, shipped_scenarios, with_vehicle
from halfcar_mj.vehicles import layout

VEHICLES = ("quarter", "pitch", "roll", "full")
#: Short runs: the mapping and the report are under test, not the dynamics.
SECONDS = 0.5


def _short(sc):
    """The scenario cut to SECONDS, still with its initial error, ending before its event."""
    return dataclasses.replace(sc, duration=SECONDS)


def _body(sc) -> np.ndarray:
    """Body dofs (z m, then pitch/roll rad where the car has them) of the initial error."""
    lay = layout(sc.vehicle)
    P, _ = lay.state_maps()
    return np.linalg.solve(P, np.asarray(sc.x0)[:lay.nq])[:lay.n_body]


# 1-5 s a case (runs, plots, report): the case (the seed on the quarter car) in
# the fast loop, the others under the slow marker.
CASES = [pytest.param(name, vehicle,
                      marks=() if (name, vehicle) == ("seed", "quarter") else pytest.mark.slow)
         for name in sorted(shipped_scenarios()) for vehicle in VEHICLES]


@pytest.mark.parametrize("name, vehicle", CASES)
def test_every_scenario_runs_on_every_vehicle(tmp_path, name, vehicle):
    own = load_scenario(name)
    sc = with_vehicle(own, vehicle)
    assert sc.vehicle_name == vehicle and len(sc.x0) == layout(sc.vehicle).n_states
    # the body bounce carries over by meaning; a zero error stays zero
    assert _body(sc)[0] == pytest.approx(_body(own)[0], abs=1e-15)
    assert bool(any(sc.x0)) == bool(any(own.x0))
    assert (len(sc.notes) == 1) == (bool(any(own.x0)) and vehicle != own.vehicle_name)
    data = compare(_short(sc), ["passive", "skyhook"], out=tmp_path)
    for label, m in data.metrics.items():
        assert math.isfinite(m["J"]), label
    report = (tmp_path / "report.md").read_text()
    for note in sc.notes:
        assert note in report
    # a run that ends before its road event says so, instead of "meets it at t = 0.00 s"
    ev = first_event(_short(sc))
    if ev.time > SECONDS:
        assert "before any wheel meets it" in report and "at t = 0.00 s" not in report
    else:
        assert "before any wheel meets it" not in report


def test_the_seed_offset_gives_the_same_first_bounce_on_every_vehicle():
    # 5 cm up, level, at rest: every car starts at z_c = 0.05 m with no body angle
    for vehicle in VEHICLES:
        body = _body(with_vehicle("seed", vehicle))
        assert body[0] == pytest.approx(0.05) and np.all(body[1:] == 0.0), vehicle


@pytest.mark.slow
def test_cli_compare_seed_on_the_quarter_car(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "halfcar_mj", "compare", "--vehicle", "quarter",
                           "--scenario", "seed", "--controllers", "passive,lqr",
                           "--out", str(tmp_path / "out")],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    note = [line for line in proc.stderr.splitlines() if line.startswith("note: ")]
    assert len(note) == 1 and "from the pitch car to the quarter car" in note[0]
    report = (tmp_path / "out" / "report.md").read_text()
    assert note[0][len("note: "):] in report
    # the quarter car's wheel sits at the CG: 25 m to the bump at 5 m/s
    assert "the front wheel meets it at t = 5.00 s" in report
