"""Offscreen OpenGL for MuJoCo: chosen before ``mujoco`` is imported, checked only to render.

MuJoCo reads ``MUJOCO_GL`` once, when it is first imported, and raises at import
on a value it does not know. So :func:`select_backend` (called by
``halfcar_mj/__init__``) only looks, and never fails:

- ``MUJOCO_GL`` unset: pick the first backend whose library loads (EGL, which
  works on CPU through Mesa llvmpipe, then OSMesa); none when neither loads.
- ``MUJOCO_GL`` set to a value MuJoCo refuses: ``mujoco`` is imported with GL
  disabled (so ``halfcar --help`` and every non-rendering command work) and the
  user's value is put back for child processes.

Problems surface when something is rendered: :func:`gl_context` and
:func:`mjr_context` raise one-line :class:`~halfcar_mj.errors.RenderError`\\ s
that say what to install or set, with no "Exception ignored" noise from a
half-made backend context.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import re
import subprocess
import sys
import warnings
from typing import Any

from halfcar_mj.errors import RenderError

#: Backend chosen at import (None when the user set MUJOCO_GL or none loads).
CHOSEN: str | None = None
#: The user's MUJOCO_GL when MuJoCo would refuse it (rendering then says so).
INVALID: str | None = None
#: Values of MUJOCO_GL that MuJoCo accepts on Linux.
VALID = ("egl", "osmesa", "glfw", "glx", "enable", "enabled", "on", "true", "1",
         "disable", "disabled", "off", "false", "0")
_DISABLED = ("disable", "disabled", "off", "false", "0")
#: Hint printed when no backend is available.
INSTALL_HINT = (
    "no offscreen OpenGL found: install EGL (Debian/Ubuntu: apt-get install libegl1 "
    "libgl1-mesa-dri) or OSMesa (apt-get install libosmesa6), or set MUJOCO_GL"
)


def _find_library(name: str) -> str | None:
    import ctypes.util  # ~25 ms (shutil, subprocess): only when the soname did not load

    return ctypes.util.find_library(name)


def _loads(names: tuple[str, ...]) -> bool:
    for name in names:
        # The soname first: dlopen is instant, find_library runs ldconfig (~40 ms).
        for candidate in (f"lib{name}.so.1", lambda n=name: _find_library(n)):
            path = candidate() if callable(candidate) else candidate
            if not path:
                continue
            try:
                ctypes.CDLL(path)
                return True
            except OSError:
                continue
    return False


def select_backend() -> str | None:
    """Set ``MUJOCO_GL`` to a working backend unless the user already chose one.

    Returns
    -------
    str or None
        The backend in effect (the user's value, possibly invalid), or None.
    """
    global CHOSEN, INVALID
    value = os.environ.get("MUJOCO_GL")
    if value:
        if value.lower().strip() not in VALID:
            INVALID = value
            _import_mujoco_without_gl(value)
        return value
    for backend, libs in (("egl", ("EGL",)), ("osmesa", ("OSMesa",))):
        if _loads(libs):
            os.environ["MUJOCO_GL"] = backend
            os.environ.setdefault("PYOPENGL_PLATFORM", backend)
            CHOSEN = backend
            return backend
    return None


def _import_mujoco_without_gl(value: str) -> None:
    os.environ["MUJOCO_GL"] = "disable"
    try:
        import mujoco  # noqa: F401
    finally:
        os.environ["MUJOCO_GL"] = value


def _problem() -> str | None:
    """Why rendering cannot start, from the environment alone (None if it may)."""
    if INVALID is not None:
        return (f"MUJOCO_GL={INVALID!r} is not a backend MuJoCo knows: set it to egl, "
                f"osmesa or glfw, or unset it")
    value = os.environ.get("MUJOCO_GL", "").lower().strip()
    if value in _DISABLED:
        return f"rendering is disabled by MUJOCO_GL={value!r}: set it to egl or osmesa"
    return None


#: Code run in a child process to see whether a backend makes a context here.
_PROBE = ("from mujoco.rendering.classic.gl_context import GLContext as G\n"
          "c = G(16, 16)\nc.make_current()\nc.free()\n")


def probe(backend: str, timeout: float = 60.0) -> bool:
    """True when ``MUJOCO_GL=backend`` makes an offscreen context on this machine.

    MuJoCo reads ``MUJOCO_GL`` once per process, so the probe runs in a child
    process (about 1 s; only called after a failure, to say what works).

    Parameters
    ----------
    backend : str
        ``"egl"``, ``"osmesa"`` or ``"glfw"``.
    timeout : float
        Seconds before the probe counts as failed.
    """

    env = {**os.environ, "MUJOCO_GL": backend}
    if backend in ("egl", "osmesa"):
        env["PYOPENGL_PLATFORM"] = backend
    else:
        env.pop("PYOPENGL_PLATFORM", None)
    try:
        proc = subprocess.run([sys.executable, "-c", _PROBE], env=env, timeout=timeout,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    except (OSError, subprocess.TimeoutExpired):
        return False
    return proc.returncode == 0


def _detail(caught: list, exc: BaseException | None) -> str:
    """The first line the backend gave: a GLFW warning's text, else the exception's."""

    for w in caught:
        text = str(w.message)
        m = re.search(r"b'([^']*)'", text)
        return m.group(1) if m else text.splitlines()[0]
    if exc is not None and str(exc).strip():
        return str(exc).strip().splitlines()[0]
    return ""


def failure_message(detail: str = "") -> str:
    """One line: which backend failed (and why), and which one works here instead.

    Parameters
    ----------
    detail : str
        What the backend said (a GLFW warning, an exception's first line).
    """
    value = os.environ.get("MUJOCO_GL", "").lower().strip()
    if not value:
        return INSTALL_HINT
    how = " (chosen automatically)" if CHOSEN == value else ""
    what = f"the OpenGL backend MUJOCO_GL={value}{how} failed" + (f": {detail}" if detail
                                                                   else "")
    gl_name = "glfw" if value == "glx" else value  # MuJoCo's glx is its glfw backend
    others = [b for b in ("egl", "osmesa") if b != gl_name]
    for other in others:
        if probe(other):
            return f"{what}; {other} works on this machine: set MUJOCO_GL={other}"
    return (f"no offscreen OpenGL found: {what}, and {' and '.join(others)} "
            f"{'does' if len(others) == 1 else 'do'} not work here either: install EGL "
            f"(Debian/Ubuntu: apt-get install libegl1 libgl1-mesa-dri) or OSMesa "
            f"(apt-get install libosmesa6)")


@contextlib.contextmanager
def _captured():
    """Collect the backend's Python warnings (GLFW's) instead of printing them."""

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        yield caught


def gl_context(width: int, height: int):
    """Make and activate an offscreen GL context of the chosen backend.

    A backend that fails raises one line that names it, what it said (GLFW's
    warnings are captured, not printed) and which backend works here instead.

    Parameters
    ----------
    width, height : int
        Largest framebuffer size (pixels).

    Returns
    -------
    GLContext
        MuJoCo's context object (``make_current()``, ``free()``).
    """
    problem = _problem()
    if problem:
        raise RenderError(problem)
    with _captured() as caught:
        try:
            # lazy: MuJoCo's GL context only after MUJOCO_GL is set (this module's job)
            from mujoco.rendering.classic import gl_context as glc
        except Exception as exc:
            raise RenderError(failure_message(_detail(caught, exc))) from None
    base: Any = getattr(glc, "GLContext", None)  # a class of the chosen backend, untyped
    if base is None:
        raise RenderError(failure_message(_detail(caught, None)))

    class _Context(base):
        # A backend whose __init__ failed half-way (OSMesa without libOSMesa) is
        # still collected: its __del__ must not print "Exception ignored".
        def __del__(self):
            with contextlib.suppress(Exception):
                super().__del__()

    with _captured() as caught:
        try:
            ctx = _Context(width, height)
            ctx.make_current()
        except Exception as exc:  # the backend's own errors vary (EGL, OSMesa, GLFW)
            raise RenderError(failure_message(_detail(caught, exc))) from None
        glfw_errors = [w for w in caught if w.category.__name__ == "GLFWError"]
        if glfw_errors:  # GLFW only warns (no display) and hands back a dead context
            with contextlib.suppress(Exception):
                ctx.free()
            del ctx
            raise RenderError(failure_message(_detail(glfw_errors, None)))
    return ctx


def mjr_context(model, font_scale: int):
    """``mujoco.MjrContext(model, font_scale)`` with a one-line error if GL is unusable.

    Parameters
    ----------
    model : mujoco.MjModel
        Model whose assets are uploaded.
    font_scale : int
        MuJoCo font scale (%).
    """
    # lazy: MuJoCo is imported only after MUJOCO_GL is set (this module's job)
    import mujoco

    with _captured() as caught:
        try:
            return mujoco.MjrContext(model, font_scale)
        except Exception as exc:  # e.g. "gladLoadGL error" when no usable GL was chosen
            raise RenderError(failure_message(_detail(caught, exc))) from None
