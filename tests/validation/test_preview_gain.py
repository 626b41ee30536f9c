"""What road preview buys over plain LQR at equal RMS force (MuJoCo, pitch car).

Each preview controller runs with the Bryson weights; the plain LQR's R is
then scaled until its RMS force equals the preview run's (same Q, same R
shape), and the LQ cost (always scored with the unscaled Q, R) and the RMS
body acceleration are compared. Run with ``-s`` to print the table.
"""

import numpy as np
import pytest

from halfcar_mj import metrics
from halfcar_mj import road as roads
from halfcar_mj.controllers.lqr import bryson_weights
from halfcar_mj.controllers.preview import PreviewLQR
from tests.unit.test_preview import run_context

SPEED, DURATION = 20.0, 20.0


def _run(road, r_scale=1.0, **opts):
    Q, R = bryson_weights()
    c = PreviewLQR(R=R * r_scale, **opts)
    c.prepare(run_context(duration=DURATION, road=road, speed=SPEED))
    from halfcar_mj.simulate import simulate

    res = simulate(c, "seed", road=road, speed=SPEED, duration=DURATION, x0=np.zeros(8))
    assert np.abs(res.u).max() < 2999.0  # unsaturated: the LQ problem applies
    return {"cost": metrics.cost(res.t, res.x, res.u, Q, R),
            "rms_force": float(np.sqrt(np.mean(res.u ** 2))),
            "rms_acc": float(np.sqrt(np.mean(res.z_c_acc ** 2))),
            "rms_travel": float(np.sqrt(np.mean(res.x[:, :2] ** 2)))}


def equal_force(road, target):
    """Bisect the plain LQR's log R scale until its RMS force equals ``target`` (0.2 %)."""
    lo, hi = -2.0, 2.0
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        out = _run(road, 10.0**mid, max_preview=0.0)
        if abs(out["rms_force"] / target - 1.0) < 2e-3:
            return 10.0**mid, out
        lo, hi = (mid, hi) if out["rms_force"] > target else (lo, mid)
    raise AssertionError("no R scale matched the RMS force")


@pytest.mark.slow
def test_preview_beats_lqr_at_equal_rms_force():
    road = roads.iso8608("C", seed=3, length=500.0)
    print(f"\nISO 8608 C, {SPEED:g} m/s, {DURATION:g} s; J scored with the Bryson Q, R")
    ratios = {}
    for name, opts in (("wheelbase", {}), ("wheelbase+2m", {"lookahead": 2.0})):
        pv = _run(road, **opts)
        scale, lq = equal_force(road, pv["rms_force"])
        ratios[name] = pv["cost"] / lq["cost"]
        for label, r in ((name, pv), (f"  lqr R x{scale:.3g}", lq)):
            print(f"{label:16s} J {r['cost']:8.4g}  rms F {r['rms_force']:6.1f} N  "
                  f"rms acc {r['rms_acc']:.4f} m/s^2  rms travel {r['rms_travel'] * 1e3:.2f} mm")
        print(f"  J(preview)/J(lqr) = {ratios[name]:.3f}, rms acc ratio "
              f"{pv['rms_acc'] / lq['rms_acc']:.3f}")
    assert ratios["wheelbase"] < 1.0
    assert ratios["wheelbase+2m"] < ratios["wheelbase"]
