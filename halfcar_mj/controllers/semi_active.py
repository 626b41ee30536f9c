r"""Semi-active wrapper: clip any controller's force to a controllable damper.

A controllable damper (magnetorheological, valve-controlled) in place of each
actuator produces u_i = -c_i v_i with the suspension rate
v_i = d(z_si - z_ui)/dt and a coefficient c_i it can set in [c_min, c_max].
For a given v_i the reachable forces are the interval between -c_min v_i and
-c_max v_i; the wrapper asks the inner controller for its force and returns
the nearest reachable one (the classic clipped-optimal law).

Dissipativity: with c_i >= 0 every returned force satisfies u_i v_i <= 0, i.e.
the power the actuator injects, u_i v_i (``SimResult.actuator_power``), is
never positive. At v_i = 0 the only reachable force is 0.

The force is computed from the suspension rate at the control instant and
held until the next one; with ``control_dt`` equal to the physics step the
applied force is dissipative at every step. The car's passive dampers stay in
place; the controllable damper acts in parallel with them. An inner controller
that remembers its own command (``hinf`` uses it in its measurement map) is not
told about the clipping.
"""

from __future__ import annotations

import numpy as np

from halfcar_mj._checks import number
from halfcar_mj._names import VEHICLES
from halfcar_mj.controllers import registry
from halfcar_mj.controllers.groundhook import corner_signals
from halfcar_mj.errors import ParameterError


class SemiActive:
    """Wrap a controller so that it only commands what a damper can produce.

    Parameters
    ----------
    params : vehicle parameters, optional
        Vehicle (used to build the inner controller by name and for the
        observation layout; the pitch car when omitted).
    inner : str or Controller
        The controller whose force is clipped: a name for
        :func:`halfcar_mj.controllers.make` (built on ``params`` with
        ``inner_options``) or a built controller. Default ``"skyhook"``.
    c_min, c_max : float
        Damping range of the controllable damper in N s/m,
        0 <= c_min <= c_max (defaults 0 and 6000).
    inner_options : dict, optional
        Options for an inner controller given by name.

    Attributes
    ----------
    inner : Controller
        The wrapped controller (its name is in :meth:`settings`).
    """

    name = "semi_active"
    #: Vehicles the controller is designed for (every one: sizes from the Layout).
    vehicles: tuple[str, ...] = VEHICLES

    def __init__(self, params=None, inner="skyhook", c_min: float = 0.0, c_max: float = 6000.0,
                 inner_options: dict | None = None) -> None:
        self.c_min = number("c_min", c_min, "N s/m", low=0.0)
        self.c_max = number("c_max", c_max, "N s/m", low=0.0)
        if self.c_max < self.c_min:
            raise ParameterError(f"c_max must be >= c_min ({self.c_min:g} N s/m), got {c_max!r}")
        if isinstance(inner, str):
            inner = registry.build(inner, params, **(inner_options or {}))
        elif inner_options:
            raise ParameterError("inner_options apply to an inner controller given by name only")
        if not callable(inner) or not hasattr(inner, "reset"):
            raise ParameterError(f"inner must be a controller name or a controller, got {inner!r}")
        self.inner = inner
        self._rate = corner_signals(params).travel_rate

    def prepare(self, ctx) -> None:
        """Hand the run context to the inner controller if it wants it.

        Parameters
        ----------
        ctx : RunContext
            The loop's run context.
        """
        prep = getattr(self.inner, "prepare", None)
        if prep is not None:
            prep(ctx)

    def reset(self) -> None:
        """Reset the inner controller."""
        self.inner.reset()

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """Inner force clipped to [-c_max v, -c_min v] (ordered), v the suspension rate.

        Parameters
        ----------
        obs : numpy.ndarray
            The observation.
        """
        u = np.asarray(self.inner(obs), dtype=float)
        v = self._rate @ obs
        a, b = -self.c_min * v, -self.c_max * v
        return np.clip(u, np.minimum(a, b), np.maximum(a, b))

    def settings(self) -> dict:
        """Damper range and the inner controller's settings."""
        inner = self.inner.settings() if hasattr(self.inner, "settings") else {}
        return {"c_min": self.c_min, "c_max": self.c_max,
                "inner": getattr(self.inner, "name", type(self.inner).__name__),
                "inner_settings": inner}


def semi_active(inner, c_min: float = 0.0, c_max: float = 6000.0, params=None) -> SemiActive:
    """Shorthand for :class:`SemiActive` with the inner controller first.

    Parameters
    ----------
    inner : str or Controller
        Controller to clip.
    c_min, c_max : float
        Damper range in N s/m.
    params : vehicle parameters, optional
        Vehicle for a named inner controller and the observation layout.
    """
    return SemiActive(params, inner=inner, c_min=c_min, c_max=c_max)
