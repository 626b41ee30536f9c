"""The reward of the environments, per car, in one compiled loop.

The arrays are bundled: ``layout`` holds the observation columns, ``tires`` the
cars' tire rates and static loads, ``weights`` the scalars and the force
limits, ``out`` the five result rows (numba takes arrays, not dataclasses, and
the loop must not unpack a container per call).
"""

from __future__ import annotations

import numba  # light once imported: the engine's loops use it too
import numpy as np

__all__ = ["TERMS", "charge_termination", "reward_terms", "weights"]

#: The rows of ``out``: the reward and its four unweighted terms (see the env's docstring).
TERMS = ("reward", "comfort", "travel", "tire_load", "force")


def weights(cfg, u_max: np.ndarray) -> np.ndarray:
    """The ``weights`` bundle of :func:`reward_terms` for an EnvConfig.

    Parameters
    ----------
    cfg : EnvConfig
        The environment's options.
    u_max : numpy.ndarray, shape (n_c,)
        Actuator force limits, N.

    Returns
    -------
    numpy.ndarray
        ``(w_comfort, w_travel, w_tire_load, w_force, travel_limit [m], frame_skip,
        u_max_0 [N], ..., u_max_{n_c-1} [N])``.
    """
    return np.array([cfg.w_comfort, cfg.w_travel, cfg.w_tire_load, cfg.w_force,
                     cfg.travel_limit, cfg.frame_skip, *u_max], dtype=float)


def charge_termination(reward: np.ndarray, terminated: np.ndarray, remaining: np.ndarray) -> None:
    """Charge an episode that ends early its last step's reward for each step it had left.

    The rewards are costs (negative), so without this an agent gains by ending
    its episode: it learns to drive the travel past the limit at once. Charged
    ``reward * (1 + remaining)`` on its last step, a terminated episode costs at
    least as much as going on at that cost (at the limit the travel term alone is
    >= 1 per step), and the reward keeps its scale (no constant "alive" bonus).

    Parameters
    ----------
    reward : numpy.ndarray, shape (n,)
        The step's rewards, changed in place where ``terminated``.
    terminated : numpy.ndarray of bool, shape (n,)
    remaining : numpy.ndarray of int, shape (n,)
        Control steps the episode had left after this one.
    """
    reward[terminated] *= 1.0 + np.maximum(remaining[terminated], 0)


@numba.njit(cache=True)
def reward_terms(obs, u, comfort, layout, tires, weights, out,
                 terminated):  # pragma: no cover - compiled
    """Fill ``out`` with the reward terms of each car and ``terminated`` with the travel check.

    Parameters
    ----------
    obs : numpy.ndarray, shape (n, ObsLayout.size)
        The controllers' observation of each car (m, m/s).
    u : numpy.ndarray, shape (n, n_c)
        The forces applied, N.
    comfort : numpy.ndarray, shape (n,)
        Sum of squared vertical accelerations over the period, m^2/s^4.
    layout : numpy.ndarray of int, shape (3,)
        First column in ``obs`` of the travels, the corner heights and the road heights.
    tires : numpy.ndarray, shape (n, 2, n_c)
        Per car and corner: tire stiffness (N/m), static tire load (N).
    weights : numpy.ndarray
        See :func:`weights`.
    out : numpy.ndarray, shape (5, n)
        Written: the rows of :data:`TERMS`.
    terminated : numpy.ndarray of bool, shape (n,)
        Written: a suspension travel exceeds the limit.
    """
    travel0, corner0, road0 = layout[0], layout[1], layout[2]
    limit = weights[4]
    for c in range(obs.shape[0]):
        travel = 0.0
        tire = 0.0
        force = 0.0
        over = False
        for j in range(tires.shape[2]):
            d = obs[c, travel0 + j]
            travel += d * d
            over = over or abs(d) > limit
            deflection = obs[c, corner0 + j] - d - obs[c, road0 + j]
            load = tires[c, 0, j] * deflection / tires[c, 1, j]
            tire += load * load
            f = u[c, j] / weights[6 + j]
            force += f * f
        travel = travel / (limit * limit)
        mean = comfort[c] / weights[5]
        out[1, c], out[2, c], out[3, c], out[4, c] = mean, travel, tire, force
        out[0, c] = -(weights[0] * mean + weights[1] * travel + weights[2] * tire
                      + weights[3] * force)
        terminated[c] = over
