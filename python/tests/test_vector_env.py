"""bioquad.gym.QuadrotorVectorEnv (docs/batch.md): Gymnasium 1.x's vector-env contract, checked as
gymnasium.utils.env_checker checks a single env (spaces, seeds, determinism) plus the vector parts
(next-step autoreset, per-env seeds, both action spaces, no copy per step)."""

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
import bioquad.gym  # noqa: E402,F401  (registers the environments)
from bioquad.gym import QuadrotorVectorEnv  # noqa: E402
from gymnasium.utils.env_checker import check_env, data_equivalence  # noqa: E402


def make(n=8, **kwargs):
    return gym.make_vec("bioquad/Quadrotor-v0", num_envs=n, vectorization_mode="vector_entry_point", **kwargs)


def test_make_vec_gives_the_native_vector_env_with_batched_spaces():
    env = make(8)
    assert isinstance(env.unwrapped, QuadrotorVectorEnv)
    assert env.num_envs == 8
    assert env.observation_space.shape == (8, 12) and env.action_space.shape == (8, 4)
    assert env.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    obs, info = env.reset(seed=3)
    assert obs.dtype == np.float32 and obs.shape == (8, 12)
    assert env.observation_space.contains(obs)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert reward.dtype == np.float64 and reward.shape == (8,)
    assert terminated.dtype == np.bool_ and truncated.dtype == np.bool_
    assert np.all(np.isfinite(obs)) and np.all(reward <= 0)


def test_the_same_seed_gives_the_same_episodes_and_seeds_are_per_env():
    a, b = make(8), make(8)
    oa, _ = a.reset(seed=11)
    oa = oa.copy()
    ob, _ = b.reset(seed=11)
    assert data_equivalence(oa, ob.copy(), exact=True)
    actions = np.random.default_rng(0).uniform(-1, 1, size=(50, 8, 4)).astype(np.float32)
    for act in actions:
        ra = [x.copy() for x in a.step(act)[:4]]
        rb = [x.copy() for x in b.step(act)[:4]]
        assert all(np.array_equal(x, y) for x, y in zip(ra, rb))
    # drone i's start depends on its own seed only: seeds 11 + i, given as a list and shifted by 3
    c = make(5)
    oc, _ = c.reset(seed=[14, 15, 16, 17, 18])
    assert np.array_equal(oc, oa[3:8])
    od, _ = c.reset(seed=12)
    assert not np.array_equal(od.copy(), oa[:5]) and np.array_equal(od[0], oa[1])


def test_next_step_autoreset():
    env = QuadrotorVectorEnv(4, duration=2.0, rate=500.0)
    env.reset(seed=0)
    full = np.ones((4, 4), dtype=np.float32)  # full throttle: the altitude or tracking limit ends it
    done_at = None
    for k in range(1000):
        obs, reward, terminated, truncated, _ = env.step(full)
        if terminated[0]:
            done_at = k
            break
    assert done_at is not None and done_at < 999
    assert not truncated[0]
    obs, reward, terminated, truncated, _ = env.step(full)
    assert reward[0] == 0.0 and not terminated[0] and not truncated[0]
    assert env.times[0] == 0.0
    assert abs(obs[0, 1] + 8.0) <= 0.5 + 1e-6  # back at the start: within the start spread of (0, -8, 0)


def test_truncation_at_the_duration():
    env = QuadrotorVectorEnv(3, duration=0.1, rate=500.0, action="thrust_rates")
    env.reset(seed=1)
    hover = np.zeros((3, 4), dtype=np.float32)
    hover[:, 0] = 2 * (0.18 * 9.81) / (4 * 2.9e-6 * 700**2) - 1  # hover thrust, zero rates
    for _ in range(49):
        _, _, terminated, truncated, _ = env.step(hover)
        assert not truncated.any() and not terminated.any()
    obs, _, terminated, truncated, _ = env.step(hover)
    assert truncated.all() and not terminated.any()
    # the rate law held the attitude: small angles and rates after 0.1 s at hover thrust
    assert np.all(np.abs(obs[:, 6:9]) < 0.05) and np.all(np.abs(obs[:, 9:12]) < 0.5)


def test_the_outputs_are_views_without_a_copy_unless_asked():
    env = QuadrotorVectorEnv(4)
    obs0, _ = env.reset(seed=0)
    obs1 = env.step(np.zeros((4, 4), dtype=np.float32))[0]
    assert np.shares_memory(obs0, obs1) and not obs1.flags.writeable
    copying = QuadrotorVectorEnv(4, copy=True)
    c0, _ = copying.reset(seed=0)
    c1 = copying.step(np.zeros((4, 4), dtype=np.float32))[0]
    assert not np.shares_memory(c0, c1)


def test_bad_arguments_are_refused_with_the_reason():
    with pytest.raises(ValueError, match="action"):
        QuadrotorVectorEnv(2, action="torques")
    with pytest.raises(ValueError, match="num_envs"):
        QuadrotorVectorEnv(0)
    env = QuadrotorVectorEnv(2)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"\(2, 4\)"):
        env.step(np.zeros((3, 4), dtype=np.float32))


def test_the_single_env_still_passes_gymnasiums_checker():
    check_env(gym.make("bioquad/Quadrotor-v0").unwrapped, skip_render_check=True)
