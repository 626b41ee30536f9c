"""The engine: one stepping kernel behind every run path.

* :mod:`~halfcar_mj.engine.plan`: arguments, checks and everything computed
  before a run's first step;
* :mod:`~halfcar_mj.engine.kernel`: the loops, where time advances (one MjData,
  a mujoco.batch.Batch, the environments' fleet) and the control application;
* :mod:`~halfcar_mj.engine.checks`: divergence and physical-bound checks;
* :mod:`~halfcar_mj.engine.result`: :class:`~halfcar_mj.engine.result.SimResult`;
* :mod:`~halfcar_mj.engine.cache`: compiled models, designs, roads, scenarios.

:func:`halfcar_mj.simulate.simulate`, :func:`halfcar_mj.batch.simulate_many`
and :mod:`halfcar_mj.envs` are its front doors.
"""
