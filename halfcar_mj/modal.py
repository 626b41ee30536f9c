"""Modes of the passive car, from the eigenvalues of the analytic A.

Beside :mod:`halfcar_mj.analytic`: the same matrices, read as free vibration.
Each complex pair is classified by the kinetic energy of its eigenvector in
joint coordinates (any vehicle of :mod:`halfcar_mj.vehicles`): the body
degree of freedom (bounce, pitch, roll) or the wheel (``<corner> wheel hop``)
that holds the most of it.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from halfcar_mj.analytic import matrices, state_transform
from halfcar_mj.vehicles import layout

__all__ = ["modal_analysis"]


def modal_analysis(params) -> list[dict]:
    """Modes of the passive car from the eigenvalues of the analytic A.

    Parameters
    ----------
    params : vehicle parameters
        Any class of :mod:`halfcar_mj.params` (masses in kg, stiffnesses in N/m,
        damping in N s/m).

    Returns
    -------
    list of dict
        One per mode (complex pairs once), slowest decay first: ``kind``
        ("bounce", "pitch", "roll", "front wheel hop", "wheel hop", ... or "real"),
        ``eigenvalue_real``, ``eigenvalue_imag`` (1/s), ``freq_hz`` (undamped
        natural frequency), ``damped_freq_hz``, ``damping_ratio``,
        ``decay_rate`` (1/s) and ``settling_2pct_s`` = ln(50) / decay rate, the
        2 % settling time of that mode alone (s).
    """

    lay = layout(params)
    A, _, _ = matrices(params)
    lam, vec = np.linalg.eig(A)
    T, _ = state_transform(params)
    joint_vel = np.linalg.inv(T)[lay.nq:]  # q' from the state (road at rest)
    mass = np.diag(lay.mass_matrix())
    dof_names = ["bounce" if d == "z" else d for d in lay.body_dofs]
    dof_names += [f"{c.name.replace('_', ' ')} wheel hop".strip() for c in lay.corners]
    modes: list[dict[str, Any]] = []
    for i, ev in enumerate(lam):
        if ev.imag < -1e-12:
            continue
        energy = mass * np.abs(joint_vel @ vec[:, i]) ** 2
        kind = "real" if abs(ev.imag) <= 1e-12 else dof_names[int(np.argmax(energy))]
        wn = abs(ev)
        sigma = -ev.real
        modes.append({
            "kind": kind,
            "eigenvalue_real": float(ev.real),
            "eigenvalue_imag": float(abs(ev.imag)),
            "freq_hz": float(wn / (2 * math.pi)),
            "damped_freq_hz": float(abs(ev.imag) / (2 * math.pi)),
            "damping_ratio": float(sigma / wn) if wn > 0 else 1.0,
            "decay_rate": float(sigma),
            "settling_2pct_s": float(math.log(50.0) / sigma) if sigma > 0 else math.inf,
        })
    modes.sort(key=lambda m: m["decay_rate"])
    return modes
