"""Names the user chooses from, and the one wording of an unknown name.

This module imports nothing but the standard library, so the command line can
build its parsers (``halfcar --help``) without numpy or MuJoCo. The library
modules read their name lists from here: :mod:`halfcar_mj.params` takes
:data:`VEHICLES`, :mod:`halfcar_mj.controllers` takes :data:`CONTROLLERS`.
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["VEHICLES", "CONTROLLERS", "CAMERAS", "LAYOUTS", "QUALITIES", "VIDEO_FORMATS",
           "did_you_mean", "one_of_message"]

#: Vehicle names, in order of size (the keys of :data:`halfcar_mj.params.PARAMS`).
VEHICLES: tuple[str, ...] = ("quarter", "pitch", "roll", "full")
#: Controller names known to :func:`halfcar_mj.controllers.make`.
CONTROLLERS: tuple[str, ...] = ("passive", "lqr", "fuzzy", "skyhook", "groundhook", "hybrid",
                                "semi_active", "hinf", "preview", "mpc", "learned")
#: Video choices of the command line; a test checks them against
#: :mod:`halfcar_mj.render.options`, which validates them.
CAMERAS: tuple[str, ...] = ("side", "chase", "front")
LAYOUTS: tuple[str, ...] = ("below", "beside", "none")
QUALITIES: tuple[str, ...] = ("fast", "high")
VIDEO_FORMATS: tuple[str, ...] = ("mp4", "gif", "webp")


def did_you_mean(value: object, options: Sequence[str]) -> str:
    """``"; did you mean 'fuzzy'?"`` for the closest option, or ``""`` when none is close.

    Parameters
    ----------
    value : object
        The name given (only a string gets a suggestion).
    options : sequence of str
        The valid names.
    """
    if not isinstance(value, str):
        return ""
    import difflib  # lazy: ~8 ms to import, and only a mistyped name needs it

    close = difflib.get_close_matches(value, [str(o) for o in options], n=1, cutoff=0.6)
    if not close:  # a different case ('LQR') is still a near miss
        lower = {str(o).lower(): str(o) for o in options}
        close = [lower[value.lower()]] if value.lower() in lower else []
    return f"; did you mean {close[0]!r}?" if close else ""


def one_of_message(name: str, value: object, options: Sequence[str], shown: str | None = None
                   ) -> str:
    """The one message of an unknown name.

    ``"NAME must be one of A, B, got 'X'; did you mean 'A'?"`` (the suggestion
    only when an option is close).

    Parameters
    ----------
    name : str
        The field or flag (``"controller"``, ``"--vehicle"``).
    value : object
        The value given.
    options : sequence of str
        The valid names.
    shown : str, optional
        How to print the value (default: its ``repr``).
    """
    got = repr(value) if shown is None else shown
    return (f"{name} must be one of {', '.join(map(str, options))}, got {got}"
            f"{did_you_mean(value, options)}")
