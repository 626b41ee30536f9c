"""The MathWorks H-infinity active-suspension example, reproduced in MuJoCo.

MathWorks' Robust Control Toolbox example "Robust Control of an Active
Suspension" designs three mixed-sensitivity controllers on a quarter car
(300 / 60 kg, 16000 N/m, 1000 N s/m, 190000 N/m) for beta = 0.01 (road
holding), 0.5 and 0.99 (comfort), and drives them over the bump
r(t) = 0.025 (1 - cos 8 pi t) m, 0 <= t <= 0.25 s. The example prints the
three gamma values (:data:`halfcar_mj.controllers.hinf.MATHWORKS_GAMMA`: 0.94,
0.67, 0.89) and shows the bump responses as plots only (no numbers).

:func:`reproduce` designs each controller with :class:`~halfcar_mj.controllers.hinf.HInf`
(gamma verified with ``control.linfnorm`` of the closed loop), runs it and the
passive car in MuJoCo on the ``quarter-bump`` scenario (the same bump at
10 m/s), and :func:`write` puts the numbers beside passive in
``mathworks_hinf.md`` and ``mathworks_hinf.json``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from halfcar_mj import _io, _table
from halfcar_mj.simulate import simulate

__all__ = ["BETAS", "HinfRow", "reproduce", "write"]

#: The example's three trade-offs.
BETAS: tuple[float, ...] = (0.01, 0.5, 0.99)


@dataclass(frozen=True)
class HinfRow:
    """One design (or passive) over the bump, measured in MuJoCo.

    Attributes
    ----------
    label : str
        ``"passive"`` or ``"beta=0.5"``.
    gamma : float or None
        Closed-loop H-infinity norm of the design, verified (None for passive).
    gamma_mathworks : float or None
        The value the example prints.
    body_travel_peak : float
        Peak |z_s| over the run, m.
    body_acc_peak, body_acc_rms : float
        Peak and RMS body acceleration, m/s^2.
    deflection_peak : float
        Peak |z_s - z_u|, m.
    """

    label: str
    gamma: float | None
    gamma_mathworks: float | None
    body_travel_peak: float
    body_acc_peak: float
    body_acc_rms: float
    deflection_peak: float


def _row(label: str, result, gamma=None, published=None) -> HinfRow:
    return HinfRow(label, gamma, published, float(np.abs(result.z_c).max()),
                   float(np.abs(result.z_c_acc).max()),
                   float(np.sqrt(np.mean(result.z_c_acc ** 2))),
                   float(np.abs(result.travel).max()))


def reproduce(scenario: str = "quarter-bump", betas=BETAS) -> list[HinfRow]:
    """Passive and one H-infinity design per beta, run in MuJoCo over the bump.

    Parameters
    ----------
    scenario : str
        A quarter-car scenario with the example's bump (default ``quarter-bump``).
    betas : sequence of float
        Trade-offs in (0, 1).

    Returns
    -------
    list of HinfRow
        Passive first.
    """
    # controllers.hinf imports python-control and slycot (~1.5 s) at module top.
    from halfcar_mj.controllers.hinf import MATHWORKS_GAMMA

    rows = [_row("passive", simulate("passive", scenario))]
    for beta in betas:
        res = simulate("hinf", scenario, controller_options={"beta": float(beta)})
        rows.append(_row(f"beta={beta:g}", res, float(res.controller_settings["gamma"]),
                         MATHWORKS_GAMMA.get(beta)))
    return rows


def write(rows: list[HinfRow], out: str | Path) -> list[Path]:
    """Write ``mathworks_hinf.md`` and ``mathworks_hinf.json`` into ``out`` (atomically).

    Parameters
    ----------
    rows : list of HinfRow
        From :func:`reproduce`.
    out : str or Path
        Folder.
    """
    head = ["run", "gamma (ours, verified)", "gamma (MathWorks)", "body travel peak (mm)",
            "body acc peak (m/s^2)", "body acc RMS (m/s^2)", "deflection peak (mm)"]
    body = [[r.label, r.gamma, r.gamma_mathworks, 1e3 * r.body_travel_peak, r.body_acc_peak,
             r.body_acc_rms, 1e3 * r.deflection_peak] for r in rows]
    md = ["# MathWorks \"Robust Control of an Active Suspension\", in MuJoCo", "",
          "Quarter car 300 / 60 kg, 16000 N/m, 1000 N s/m, 190000 N/m; bump 0.025 (1 - cos "
          "8 pi t) m for 0.25 s (scenario `quarter-bump`). gamma is the closed-loop "
          "H-infinity norm of each design, checked with `control.linfnorm`; MathWorks prints "
          "only gamma, its bump responses are plots.", ""]
    md += _table.table(head, body)
    out = Path(out)
    with _io.staged_dir(out) as stage:
        (stage / "mathworks_hinf.md").write_text("\n".join(md) + "\n")
        _io.write_json(stage / "mathworks_hinf.json", [r.__dict__ for r in rows])
    return [out / "mathworks_hinf.md", out / "mathworks_hinf.json"]
