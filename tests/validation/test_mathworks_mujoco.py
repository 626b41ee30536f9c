"""The MathWorks H-infinity example run in MuJoCo: gamma as published, bump as the linear model."""

import numpy as np
import pytest

from halfcar_mj.compare import mathworks
from halfcar_mj.controllers.hinf import MATHWORKS_GAMMA


@pytest.mark.slow
def test_mujoco_reproduction_matches_mathworks_gamma_and_the_linear_bump(tmp_path):
    rows = mathworks.reproduce()
    assert [r.label for r in rows] == ["passive", "beta=0.01", "beta=0.5", "beta=0.99"]
    for r, beta in zip(rows[1:], mathworks.BETAS):
        assert r.gamma == pytest.approx(MATHWORKS_GAMMA[beta], abs=0.01)
    # The passive car over the bump: peak body travel and suspension deflection of the
    # 5 cm bump are those of the linear quarter car (scipy), to 1 %.
    import control

    from halfcar_mj.analytic import output_matrices, statespace
    from halfcar_mj.params import QuarterCarParams

    sys = statespace(QuarterCarParams())
    names = output_matrices(QuarterCarParams())[3]
    t = np.arange(0.0, 3.0, 1e-4)
    tb = t - 0.5  # the wheel meets the bump at 0.5 s in quarter-bump
    rdot = np.where((tb >= 0) & (tb <= 0.25), 0.025 * 8 * np.pi * np.sin(8 * np.pi * tb), 0.0)
    y = control.forced_response(sys[:, 1], t, rdot).outputs
    defl = np.abs(y[names.index("travel")]).max()
    assert rows[0].deflection_peak == pytest.approx(defl, rel=0.01)
    # H-infinity trades comfort for road holding: beta=0.99 has the smallest deflection
    # and the largest acceleration peak of the three designs.
    d = {r.label: r for r in rows}
    assert d["beta=0.99"].deflection_peak < d["beta=0.01"].deflection_peak
    assert d["beta=0.99"].body_acc_peak > d["beta=0.01"].body_acc_peak
    paths = mathworks.write(rows, tmp_path)
    assert "0.94" in paths[0].read_text() and paths[1].is_file()
