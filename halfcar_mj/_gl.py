"""Choose an offscreen OpenGL backend for MuJoCo before ``mujoco`` is imported.

MuJoCo reads ``MUJOCO_GL`` when it is first imported. Unless the user set it,
:func:`select_backend` picks the first backend whose library loads: EGL (works
on CPU through Mesa llvmpipe), then OSMesa. Nothing is chosen when neither
loads; rendering then raises a one-line :class:`~halfcar_mj.errors.RenderError`
saying what to install.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os

#: Backend chosen at import (None when the user set MUJOCO_GL or none loads).
CHOSEN: str | None = None
#: Hint printed when no backend is available.
INSTALL_HINT = (
    "no offscreen OpenGL found: install EGL (Debian/Ubuntu: apt-get install libegl1 "
    "libgl1-mesa-dri) or OSMesa (apt-get install libosmesa6), or set MUJOCO_GL"
)


def _loads(names: tuple[str, ...]) -> bool:
    for name in names:
        path = ctypes.util.find_library(name) or f"lib{name}.so.1"
        try:
            ctypes.CDLL(path)
            return True
        except OSError:
            continue
    return False


def select_backend() -> str | None:
    """Set ``MUJOCO_GL`` to a working backend unless the user already chose one."""
    global CHOSEN
    if os.environ.get("MUJOCO_GL"):
        return os.environ["MUJOCO_GL"]
    for backend, libs in (("egl", ("EGL",)), ("osmesa", ("OSMesa",))):
        if _loads(libs):
            os.environ["MUJOCO_GL"] = backend
            os.environ.setdefault("PYOPENGL_PLATFORM", backend)
            CHOSEN = backend
            return backend
    return None
