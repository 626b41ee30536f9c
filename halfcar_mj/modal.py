"""Modes of the passive car, from the eigenvalues of the analytic A.

Beside :mod:`halfcar_mj.analytic`: the same matrices, read as free vibration.
Each complex pair is classified by its eigenvector: body (corner velocities
x5, x6) or wheel (x7, x8) motion, and for a body mode bounce or pitch by the
kinetic energy of the CG velocity and of the pitch rate.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["modal_analysis"]


def modal_analysis(params) -> list[dict]:
    """Modes of the passive car from the eigenvalues of the analytic A.

    Parameters
    ----------
    params : VehicleParams
        Vehicle parameters (masses in kg, stiffnesses in N/m, damping in N s/m).

    Returns
    -------
    list of dict
        One per mode (complex pairs once), slowest decay first: ``kind``
        ("bounce", "pitch", "front wheel hop", "rear wheel hop" or "real"),
        ``eigenvalue_real``, ``eigenvalue_imag`` (1/s), ``freq_hz`` (undamped
        natural frequency), ``damped_freq_hz``, ``damping_ratio``,
        ``decay_rate`` (1/s) and ``settling_2pct_s`` = ln(50) / decay rate, the
        2 % settling time of that mode alone (s).
    """
    from halfcar_mj.analytic import matrices

    A, _, _ = matrices(params)
    lam, vec = np.linalg.eig(A)
    l1, l2 = params.cg_to_front, params.cg_to_rear
    modes = []
    for i, ev in enumerate(lam):
        if ev.imag < -1e-12:
            continue
        v = vec[:, i]
        body = abs(v[4]) ** 2 + abs(v[5]) ** 2
        wheel = abs(v[6]) ** 2 + abs(v[7]) ** 2
        if abs(ev.imag) <= 1e-12:
            kind = "real"
        elif body >= wheel:
            zdot = (l2 * v[4] + l1 * v[5]) / (l1 + l2)
            phidot = (v[5] - v[4]) / (l1 + l2)
            bounce = params.body_mass * abs(zdot) ** 2
            pitch = params.pitch_inertia * abs(phidot) ** 2
            kind = "bounce" if bounce >= pitch else "pitch"
        else:
            kind = "front wheel hop" if abs(v[6]) >= abs(v[7]) else "rear wheel hop"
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
