"""Pictures of an environment's car: the side-camera view of its current state."""

from __future__ import annotations

import mujoco
import numpy as np

from halfcar_mj.engine import kernel

__all__ = ["SideView"]


class SideView:
    """Side-camera frames of a car's state, one renderer per model.

    A new episode's model (its own road heightfield) gets a new renderer.

    Parameters
    ----------
    width, height : int
        Frame size in pixels (default 640 x 480).
    """

    def __init__(self, width: int = 640, height: int = 480) -> None:
        self.width, self.height = width, height
        self._model: mujoco.MjModel | None = None
        self._renderer: mujoco.Renderer | None = None

    def frame(self, model: mujoco.MjModel, state_row: np.ndarray) -> np.ndarray:
        """One RGB frame (height, width, 3) uint8 of the state ``state_row`` of ``model``.

        Parameters
        ----------
        model : mujoco.MjModel
            The car's model (with its road).
        state_row : numpy.ndarray
            Its ``kernel.INTEGRATION`` state.
        """
        if self._renderer is None or self._model is not model:
            self.close()
            self._model, self._renderer = model, mujoco.Renderer(model, self.height,
                                                                 self.width)
        renderer = self._renderer
        data = mujoco.MjData(model)
        mujoco.mj_setState(model, data, state_row, kernel.INTEGRATION)
        mujoco.mj_forward(model, data)
        renderer.update_scene(data, camera="side")
        renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        return renderer.render().copy()

    def close(self) -> None:
        """Release the renderer (a later :meth:`frame` makes a new one)."""
        if self._renderer is not None:
            self._renderer.close()
        self._model = self._renderer = None
