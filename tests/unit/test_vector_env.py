"""What the vector environment is checked for (Gymnasium has no ``check_env`` for vector envs).

Issue 18, item 2: the README said the vector env passes
``gymnasium.utils.env_checker.check_env``, but ``check_env`` is for single
environments (it raises TypeError on a VectorEnv). What is checked instead:
the class is a ``gymnasium.vector.VectorEnv``, its ``metadata["autoreset_mode"]``,
its single and batched spaces, seeding, and step shapes at 1, 7 and 256
environments; the single environment passes ``check_env``.
"""

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium", reason="the gym extra (gymnasium) is not installed")

from gymnasium.utils.env_checker import check_env  # noqa: E402
from gymnasium.vector import AutoresetMode, VectorEnv  # noqa: E402
from gymnasium.vector.utils import batch_space  # noqa: E402

import halfcar_mj.envs  # noqa: E402,F401  (registers the id)
from halfcar_mj.envs import ENV_ID, ActiveSuspensionEnv, ActiveSuspensionVectorEnv  # noqa: E402

#: Short episodes keep resets cheap; the quarter car keeps each step cheap.
KW = {"vehicle": "quarter", "episode_length": 0.2}


@pytest.fixture(scope="module")
def vec7():
    env = gym.make_vec(ENV_ID, num_envs=7, vectorization_mode="vector_entry_point", **KW)
    yield env
    env.close()


def test_make_vec_and_the_class_are_gymnasium_vector_envs(vec7):
    assert isinstance(vec7, VectorEnv)
    assert isinstance(vec7.unwrapped, ActiveSuspensionVectorEnv)
    direct = ActiveSuspensionVectorEnv(3, **KW)
    try:
        assert isinstance(direct, VectorEnv) and direct.num_envs == 3
    finally:
        direct.close()


def test_check_env_is_for_single_envs_only(vec7):
    with pytest.raises(TypeError):
        check_env(vec7)


def test_autoreset_mode_is_next_step(vec7):
    assert vec7.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert ActiveSuspensionVectorEnv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP


def test_single_spaces_are_those_of_the_single_env(vec7):
    single = gym.make(ENV_ID, **KW)
    try:
        assert vec7.single_observation_space == single.observation_space
        assert vec7.single_action_space == single.action_space
    finally:
        single.close()
    assert vec7.observation_space == batch_space(vec7.single_observation_space, 7)
    assert vec7.action_space == batch_space(vec7.single_action_space, 7)
    assert vec7.single_action_space.shape == (1,)  # one actuator, N


def _rollout(env, seed, steps: int = 5) -> list[np.ndarray]:
    obs, _ = env.reset(seed=seed)
    out = [obs.copy()]
    n = env.num_envs
    n_act = env.single_action_space.shape[0]
    actions = np.tile(np.linspace(-500.0, 500.0, n)[:, None], (1, n_act))
    for _ in range(steps):
        obs, *_ = env.step(actions)
        out.append(obs.copy())
    return out


def test_same_seed_same_observations_other_seed_different(vec7):
    a, b, c = _rollout(vec7, 11), _rollout(vec7, 11), _rollout(vec7, 12)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)
    assert any(not np.array_equal(x, z) for x, z in zip(a, c, strict=True))
    # sub-environments of one reset get different seeds (seed + i): different roads
    assert len({row.tobytes() for row in a[-1]}) == vec7.num_envs


def test_a_list_of_seeds_gives_each_sub_env_its_own(vec7):
    obs, _ = vec7.reset(seed=list(range(20, 27)))
    again, _ = vec7.reset(seed=20)  # seed + i: the same seeds
    np.testing.assert_array_equal(obs, again)


@pytest.mark.parametrize("n", [1, 7, 256])
def test_step_shapes(n):
    env = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point", **KW)
    try:
        obs, infos = env.reset(seed=0)
        n_obs = env.single_observation_space.shape[0]
        assert obs.shape == (n, n_obs) and obs.dtype == env.single_observation_space.dtype
        assert obs in env.observation_space
        actions = env.action_space.sample()
        assert actions.shape == (n, 1)
        obs, rew, term, trunc, infos = env.step(actions)
        assert obs.shape == (n, n_obs) and obs in env.observation_space
        assert rew.shape == (n,) and np.all(np.isfinite(rew))
        assert term.shape == trunc.shape == (n,)
        assert term.dtype == trunc.dtype == np.bool_
        assert infos["comfort"].shape == (n,) and infos["_comfort"].all()
    finally:
        env.close()


# check_env's advice, not a failure: the action space is in newtons by design (the class
# docstring's table), and unbounded observations are infinite Box bounds.
@pytest.mark.filterwarnings("ignore:.*symmetric and normalized space:UserWarning",
                            "ignore:.*Box observation space m.* value is .*infinity:UserWarning")
def test_the_single_env_passes_check_env():
    env = gym.make(ENV_ID, **KW)
    try:
        check_env(env.unwrapped, skip_render_check=True)
    finally:
        env.close()
    assert issubclass(ActiveSuspensionEnv, gym.Env)
