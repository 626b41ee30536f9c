"""Exceptions raised by halfcar_mj.

Every message names the offending field or option, the value that was given
and what was expected, on one line.
"""

from __future__ import annotations


class HalfcarError(Exception):
    """Base class of every error this package raises on purpose."""


class ParameterError(HalfcarError, ValueError):
    """A vehicle parameter, option or input value is invalid."""


class ScenarioError(HalfcarError, ValueError):
    """A scenario or sweep file is malformed."""


class RenderError(HalfcarError, RuntimeError):
    """Offscreen rendering or video encoding cannot be done here."""


class SimulationError(HalfcarError, RuntimeError):
    """A simulation diverged (MuJoCo reported bad accelerations or non-finite state)."""
