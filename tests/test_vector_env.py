"""The native vector env ``uris_auv.vector.URISTargetFollowingVectorEnv`` against N scalar envs.

The dynamics are written once (``uris_auv.dynamics``); the vector env runs the same code objects on arrays.
These tests check that it gives what N ``URISTargetFollowingEnv`` give, step for step and reset for reset,
and that it behaves as a Gymnasium vector env (autoreset modes, seeding, ``make_vec``, vector wrappers).
"""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import data_equivalence
from gymnasium.vector import AutoresetMode, SyncVectorEnv
from gymnasium.vector.utils import batch_space
from uris_auv import ENV_IDS, URISCoefficients, URISTargetFollowingEnv, URISTargetFollowingVectorEnv, dynamics
from uris_auv.vector import ARRAY_KERNELS_FROM, INFO_KEYS

COEF = URISCoefficients().as_tuple()
TOL = 1e-12  # NumPy's cos/sin/atan2 may differ from libm's by an ulp on some machines


def assert_same(a, b, where: str = "") -> None:
    """Same structure (types, keys, shapes, dtypes); floats to TOL, everything else exactly."""
    assert type(a) is type(b), (where, type(a), type(b))
    if isinstance(a, dict):
        assert a.keys() == b.keys(), (where, sorted(a), sorted(b))
        for key in a:
            assert_same(a[key], b[key], f"{where}[{key!r}]")
    elif isinstance(a, (tuple, list)):
        assert len(a) == len(b), where
        for i, (u, v) in enumerate(zip(a, b)):
            assert_same(u, v, f"{where}[{i}]")
    elif isinstance(a, np.ndarray):
        assert a.shape == b.shape and a.dtype == b.dtype, (where, a.shape, b.shape, a.dtype, b.dtype)
        if a.dtype == object:
            for i, (u, v) in enumerate(zip(a, b)):
                assert_same(u, v, f"{where}[{i}]")
        elif a.dtype.kind == "f":
            tol = TOL if a.dtype == np.float64 else 1e-5
            np.testing.assert_allclose(a, b, rtol=tol, atol=tol, err_msg=where)
        else:
            np.testing.assert_array_equal(a, b, err_msg=where)
    elif isinstance(a, float):
        assert a == pytest.approx(b, rel=TOL, abs=TOL), where
    else:
        assert a == b, where


# ------------------------------------------------------------------------------- dynamics, once
def test_array_kernels_run_the_scalar_code() -> None:
    """One source: the array kernels execute the very code objects of the scalar (and numba) kernels."""
    assert dynamics.rk4_step_array.__code__ is dynamics.rk4_step.__code__
    assert dynamics.observe_array.__code__ is dynamics.observe.__code__
    assert dynamics.wrap_angle_array.__code__ is dynamics.wrap_angle.__code__


def test_array_kernels_equal_scalar_kernels_elementwise() -> None:
    rng = np.random.default_rng(0)
    n = 400
    x, y, tx, ty = rng.uniform(-30, 30, (4, n))
    psi = rng.uniform(-12, 12, n)
    psi[:12] = [m * math.pi for m in (-3, -1, 1, 3)] * 3  # the wrap's edges
    psi[12:16] = np.nextafter(psi[:4], np.inf)
    vx, vpsi = rng.uniform(-3, 3, (2, n))
    tau_x, tau_psi = rng.uniform(-1, 1, (2, n))
    tx[:3], ty[:3] = x[:3], y[:3]  # at the target: d = 0, e_dot uses MIN_DISTANCE
    coef = rng.uniform(-2, 2, 8)
    new = dynamics.rk4_step_array(x, y, psi, vx, vpsi, tau_x, tau_psi, dynamics.SAMPLE_TIME, *coef)
    obs = dynamics.observe_array(x, y, psi, vx, vpsi, tx, ty)
    for i in range(n):
        scalar = dynamics.rk4_step(
            x[i], y[i], psi[i], vx[i], vpsi[i], tau_x[i], tau_psi[i], dynamics.SAMPLE_TIME, *coef.tolist()
        )
        np.testing.assert_allclose([v[i] for v in new], scalar, rtol=0, atol=TOL)
        scalar_obs = dynamics.observe(x[i], y[i], psi[i], vx[i], vpsi[i], tx[i], ty[i])
        np.testing.assert_allclose([v[i] for v in obs], scalar_obs, rtol=0, atol=TOL)
        assert dynamics.wrap_angle_array(psi)[i] == pytest.approx(dynamics.wrap_angle(float(psi[i])), abs=TOL)
    assert np.all(np.isfinite(obs[3]))
    assert np.all((new[2] >= -math.pi) & (new[2] < math.pi)) and np.all((obs[1] >= -math.pi) & (obs[1] < math.pi))
    d = np.array([0.0, 0.5, 1.0 - 1e-12, 1.0, 1.5, 30.0])
    r = dynamics.reward(d)  # branch-free: takes arrays as it is
    assert r.dtype == np.float64
    np.testing.assert_array_equal(r, [dynamics.reward(float(v)) for v in d])
    np.testing.assert_array_equal(r, [0.0, 0.0, 0.0, -1.0, -1.0, -1.0])
    assert type(dynamics.reward(0.5)) is float and dynamics.reward(0.5) == 0.0


# ------------------------------------------------------------------------ against N scalar envs
def _scalar_info_arrays(infos: list[dict[str, float]]) -> dict[str, np.ndarray]:
    return {key: np.array([info[key] for info in infos]) for key in INFO_KEYS}


@pytest.mark.parametrize("kernels", ["array", "scalar"])
@pytest.mark.parametrize(
    ("protocol", "continuous"), [("fixed", False), ("random", False), ("chase", False), ("random", True)]
)
def test_vector_env_equals_n_scalar_envs(protocol: str, continuous: bool, kernels: str) -> None:
    """Same seeds, same actions: the vector env is N scalar envs (obs, rewards, truncations, infos, resets)."""
    n, seed, steps = 3, 11, 1100  # two truncations at 500 and 1000, with SAME_STEP autoreset
    scalar = [URISTargetFollowingEnv(protocol=protocol, continuous=continuous) for _ in range(n)]
    vector = URISTargetFollowingVectorEnv(n, protocol=protocol, continuous=continuous, kernels=kernels)
    assert vector.kernels == kernels
    resets = [env.reset(seed=seed + i) for i, env in enumerate(scalar)]
    obs, info = vector.reset(seed=seed)
    np.testing.assert_allclose(obs, np.stack([o for o, _ in resets]), rtol=1e-6)
    for key, values in _scalar_info_arrays([i for _, i in resets]).items():
        np.testing.assert_allclose(info[key], values, rtol=0, atol=TOL)
    vector.action_space.seed(seed)
    ends = 0
    for t in range(1, steps + 1):
        actions = vector.action_space.sample()
        obs, rewards, terminated, truncated, info = vector.step(actions)
        results = [env.step(a) for env, a in zip(scalar, actions)]
        np.testing.assert_array_equal(rewards, [r[1] for r in results], err_msg=f"step {t}")
        np.testing.assert_array_equal(terminated, [r[2] for r in results])
        np.testing.assert_array_equal(truncated, [r[3] for r in results])
        assert truncated.any() == (t % 500 == 0)
        step_infos = _scalar_info_arrays([r[4] for r in results])
        if truncated.any():  # SAME_STEP: the ended episode is in final_obs / final_info, obs starts the next
            ends += 1
            for i in range(n):
                np.testing.assert_allclose(info["final_obs"][i], results[i][0], rtol=1e-6)
            for key, values in step_infos.items():
                np.testing.assert_allclose(info["final_info"][key], values, rtol=0, atol=TOL, err_msg=key)
            resets = [env.reset() for env in scalar]
            expected_obs = np.stack([o for o, _ in resets])
            expected_info = _scalar_info_arrays([i for _, i in resets])
        else:
            expected_obs = np.stack([r[0] for r in results])
            expected_info = step_infos
        np.testing.assert_allclose(obs, expected_obs, rtol=1e-6, atol=1e-6, err_msg=f"step {t}")
        for key, values in expected_info.items():
            np.testing.assert_allclose(info[key], values, rtol=0, atol=TOL, err_msg=f"step {t} {key}")
        np.testing.assert_allclose(vector.state, np.stack([env.state for env in scalar]), rtol=0, atol=TOL)
    assert ends == 2


@pytest.mark.parametrize("kernels", ["array", "scalar"])
@pytest.mark.parametrize("mode", list(AutoresetMode))
def test_matches_sync_vector_env_of_scalar_envs(mode: AutoresetMode, kernels: str) -> None:
    """Every autoreset mode gives what gymnasium's SyncVectorEnv of scalar envs gives, info layout included."""
    n, horizon = 3, 20
    sync = SyncVectorEnv(
        [lambda: URISTargetFollowingEnv(protocol="chase", max_episode_steps=horizon) for _ in range(n)],
        autoreset_mode=mode,
    )
    vector = URISTargetFollowingVectorEnv(
        n, protocol="chase", max_episode_steps=horizon, autoreset_mode=mode, kernels=kernels
    )
    assert vector.metadata["autoreset_mode"] is mode
    assert vector.observation_space == sync.observation_space and vector.action_space == sync.action_space
    assert_same(vector.reset(seed=5), sync.reset(seed=5))
    rng = np.random.default_rng(5)
    for t in range(70):
        if t == 7:  # stagger the episodes: restart vehicle 1 only
            mask = np.array([False, True, False])
            assert_same(vector.reset(options={"reset_mask": mask.copy()}), sync.reset(options={"reset_mask": mask}))
        actions = rng.integers(0, 4, n)
        out_vector, out_sync = vector.step(actions), sync.step(actions)
        assert_same(out_vector, out_sync, f"step {t}")
        assert data_equivalence(out_vector, out_sync)  # gymnasium's own comparison (structure and values)
        if mode is AutoresetMode.DISABLED and out_sync[3].any():
            mask = out_sync[3].copy()
            assert_same(vector.reset(options={"reset_mask": mask.copy()}), sync.reset(options={"reset_mask": mask}))


def test_kernels_choice_and_agreement() -> None:
    """ "auto" takes the array kernels from ARRAY_KERNELS_FROM vehicles up; both give the same episodes."""
    assert URISTargetFollowingVectorEnv(8).kernels == "scalar"
    assert URISTargetFollowingVectorEnv(ARRAY_KERNELS_FROM - 1).kernels == "scalar"
    assert URISTargetFollowingVectorEnv(ARRAY_KERNELS_FROM).kernels == "array"
    n = ARRAY_KERNELS_FROM + 4
    array = URISTargetFollowingVectorEnv(n, protocol="random", kernels="auto", max_episode_steps=100)
    scalar = URISTargetFollowingVectorEnv(n, protocol="random", kernels="scalar", max_episode_steps=100)
    assert array.kernels == "array"
    assert_same(array.reset(seed=3), scalar.reset(seed=3))
    array.action_space.seed(3)
    for t in range(250):
        actions = array.action_space.sample()
        assert_same(array.step(actions), scalar.step(actions), f"step {t}")
    with pytest.raises(ValueError, match="kernels"):
        URISTargetFollowingVectorEnv(2, kernels="gpu")


# ---------------------------------------------------------------------------------- autoreset
def test_same_step_autoreset_reports_the_ended_episode() -> None:
    n, horizon = 4, 10
    env = URISTargetFollowingVectorEnv(n, protocol="fixed", max_episode_steps=horizon)
    env.reset(seed=0)
    zeros = np.zeros(n, dtype=np.int64)
    for t in range(horizon - 1):
        if t == 3:
            env.reset(options={"reset_mask": np.array([True, False, False, False])})  # restarts vehicle 0 only
        _, _, _, truncated, info = env.step(zeros)
        assert not truncated.any() and "final_obs" not in info
    before = env.state
    obs, rewards, terminated, truncated, info = env.step(zeros)
    assert not terminated.any()
    ended = np.array([False, True, True, True])  # vehicle 0 started later
    np.testing.assert_array_equal(truncated, ended)
    np.testing.assert_array_equal(info["_final_obs"], ended)
    np.testing.assert_array_equal(info["_final_info"], ended)
    assert info["final_obs"][0] is None
    final = np.array([dynamics.rk4_step(*s, 1.0, 0.0, dynamics.SAMPLE_TIME, *COEF) for s in before])
    for i in np.flatnonzero(ended):
        expected = dynamics.observe(*final[i], 0.0, 0.0)
        np.testing.assert_allclose(info["final_obs"][i], np.float32(expected), rtol=1e-6)
        assert info["final_info"]["x"][i] == pytest.approx(final[i, 0], abs=TOL)
        assert info["final_info"]["distance"][i] == pytest.approx(expected[0], abs=TOL)
        # the new episode started at a corner, at rest, and obs / info are already its first ones
        assert abs(info["x"][i]) == abs(info["y"][i]) == 20.0 and info["v_x"][i] == 0.0
        assert obs[i, 0] == pytest.approx(math.hypot(20.0, 20.0))
    assert info["final_info"]["x"][0] == 0.0 and not info["final_info"]["_x"][0]
    assert rewards.shape == (n,) and rewards.dtype == np.float64
    np.testing.assert_array_equal(env.steps, [horizon - 3, 0, 0, 0])
    for _ in range(3):
        _, _, _, truncated, _ = env.step(zeros)
    np.testing.assert_array_equal(truncated, [True, False, False, False])


def test_next_step_autoreset() -> None:
    env = URISTargetFollowingVectorEnv(2, protocol="fixed", max_episode_steps=5, autoreset_mode="NextStep")
    first, _ = env.reset(seed=1)
    for _ in range(5):
        _, _, _, truncated, _ = env.step(np.zeros(2, dtype=np.int64))
    assert truncated.all()
    obs, rewards, terminated, truncated, info = env.step(np.zeros(2, dtype=np.int64))  # the reset step
    np.testing.assert_array_equal(rewards, [0.0, 0.0])
    assert not truncated.any() and not terminated.any()
    assert np.all(np.abs(info["x"]) == 20.0) and np.all(info["v_x"] == 0.0)  # not moved: a fresh start
    np.testing.assert_array_equal(env.steps, [0, 0])
    assert obs[:, 0] == pytest.approx(math.hypot(20.0, 20.0))


def test_disabled_autoreset_keeps_going_until_reset_mask() -> None:
    env = URISTargetFollowingVectorEnv(2, max_episode_steps=3, autoreset_mode=AutoresetMode.DISABLED)
    env.reset(seed=2)
    for _ in range(5):
        _, _, _, truncated, info = env.step(np.array([0, 1]))
    assert truncated.all() and "final_obs" not in info
    np.testing.assert_array_equal(env.steps, [5, 5])
    _, info = env.reset(options={"reset_mask": np.array([False, True])})
    np.testing.assert_array_equal(env.steps, [5, 0])
    np.testing.assert_array_equal(info["_x"], [False, True])
    assert info["x"][0] == 0.0  # SyncVectorEnv's layout: zero where the mask is False


# ----------------------------------------------------------------------------------- seeding
def _rollout(env: URISTargetFollowingVectorEnv, seed, steps: int = 600) -> np.ndarray:
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(0)
    out = [obs]
    for _ in range(steps):
        out.append(env.step(rng.integers(0, 4, env.num_envs))[0])
    return np.array(out)


@pytest.mark.parametrize("protocol", ["random", "chase"])
def test_same_seed_same_episodes(protocol: str) -> None:
    env = URISTargetFollowingVectorEnv(4, protocol=protocol)
    a = _rollout(env, 42)
    b = _rollout(env, 42)
    np.testing.assert_array_equal(a, b)
    c = _rollout(env, 43)
    assert not np.array_equal(a[0], c[0])
    np.testing.assert_array_equal(c[0, :3], a[0, 1:])  # vehicle i is seeded seed + i
    d = _rollout(env, [42, 43, 44, 45])  # a list of seeds, one per vehicle
    np.testing.assert_array_equal(d, a)
    assert len(env.np_random) == 4 and all(isinstance(g, np.random.Generator) for g in env.np_random)
    assert env.np_random_seed == (42, 43, 44, 45)


def test_unseeded_resets_continue_the_seeded_streams() -> None:
    a, b = URISTargetFollowingVectorEnv(3), URISTargetFollowingVectorEnv(3)
    a.reset(seed=9)
    b.reset(seed=9)
    for _ in range(4):
        np.testing.assert_array_equal(a.reset()[0], b.reset()[0])
    # a None in a seed list keeps that vehicle's stream
    first = a.reset(seed=[None, 9, None])[0]
    second = b.reset(seed=[None, 9, None])[0]
    np.testing.assert_array_equal(first, second)
    np.testing.assert_array_equal(first[1], URISTargetFollowingEnv().reset(seed=9)[0])


# ------------------------------------------------------------------------------ registration
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_make_vec_vector_entry_point(env_id: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # make_vec warns when metadata["autoreset_mode"] is missing
        envs = gym.make_vec(env_id, num_envs=8, vectorization_mode="vector_entry_point")
    assert isinstance(envs, URISTargetFollowingVectorEnv)
    scalar = gym.make(env_id).unwrapped
    assert (envs.protocol, envs.continuous, envs.num_envs) == (scalar.protocol, scalar.continuous, 8)
    assert envs.single_observation_space == scalar.observation_space
    assert envs.single_action_space == scalar.action_space
    assert envs.observation_space == batch_space(scalar.observation_space, 8)
    assert envs.action_space == batch_space(scalar.action_space, 8)
    assert envs.spec.id == env_id
    assert envs.metadata["autoreset_mode"] is AutoresetMode.SAME_STEP
    obs, info = envs.reset(seed=0)
    assert envs.observation_space.contains(obs)
    obs, *_ = envs.step(envs.action_space.sample())
    assert envs.observation_space.contains(obs)
    envs.close()


def test_make_vec_kwargs_and_modes() -> None:
    envs = gym.make_vec("URIS/TargetFollowing-v0", 2, vectorization_mode="vector_entry_point", gamma_x=2.5)
    assert envs.coefficients.gamma_x == 2.5 and envs.protocol == "random"
    envs = gym.make_vec("URIS/TargetFollowing-v0", 2, vectorization_mode="vector_entry_point", protocol="chase")
    assert envs.protocol == "chase"
    assert isinstance(gym.make_vec("URIS/TargetFollowingFixed-v0", 2), URISTargetFollowingVectorEnv)  # the default
    sync = gym.make_vec("URIS/TargetFollowingFixed-v0", 2, vectorization_mode="sync")
    assert isinstance(sync, SyncVectorEnv)  # scalar envs are still there
    assert gym.spec("URIS/TargetFollowing-v0").vector_entry_point == "uris_auv.vector:URISTargetFollowingVectorEnv"


def test_gymnasium_vector_wrappers() -> None:
    """gymnasium's RecordEpisodeStatistics and DictInfoToList understand its autoreset mode and info layout."""
    envs = gym.make_vec(
        "URIS/TargetFollowingFixed-v0", 3, vectorization_mode="vector_entry_point", max_episode_steps=30
    )
    envs = gym.wrappers.vector.RecordEpisodeStatistics(envs)
    envs = gym.wrappers.vector.DictInfoToList(envs)
    _, infos = envs.reset(seed=0)
    assert isinstance(infos, list) and set(infos[0]) == set(INFO_KEYS)
    total = np.zeros(3)
    for _ in range(30):
        _, rewards, _, truncated, infos = envs.step(np.array([0, 2, 3]))
        total += rewards
    assert truncated.all()
    for i in range(3):
        assert infos[i]["episode"]["r"] == pytest.approx(total[i]) and infos[i]["episode"]["l"] == 30
        assert set(infos[i]["final_info"]) == set(INFO_KEYS)
    assert len(envs.env.return_queue) == 3


# ---------------------------------------------------------------------------------- details
def test_info_arrays_are_fresh_and_read_only() -> None:
    env = URISTargetFollowingVectorEnv(2)
    _, info0 = env.reset(seed=0)
    x0 = info0["x"].copy()
    _, _, _, _, info1 = env.step(np.array([0, 0]))
    np.testing.assert_array_equal(info0["x"], x0)  # the next step did not overwrite the previous info
    assert not np.array_equal(info1["x"], x0)
    with pytest.raises(ValueError, match="read-only"):
        info1["x"][0] = 100.0
    assert set(info1) == set(INFO_KEYS) | {f"_{k}" for k in INFO_KEYS}
    assert all(info1[k].dtype == np.float64 and info1[k].shape == (2,) for k in INFO_KEYS)


def test_continuous_thrusts_are_clipped_and_applied_together() -> None:
    env = URISTargetFollowingVectorEnv(2, continuous=True)
    env.reset(seed=0, options={"robot_pose": (0.0, 0.0, 0.0), "target": (10.0, 10.0)})
    env.step(np.array([[1.0, -1.0], [5.0, -3.0]], dtype=np.float32))
    expected = dynamics.rk4_step(0.0, 0.0, 0.0, 0.0, 0.0, 1.0, -1.0, dynamics.SAMPLE_TIME, *COEF)
    np.testing.assert_allclose(env.state, [expected, expected], rtol=0, atol=TOL)


def test_reset_options_per_vehicle_or_broadcast() -> None:
    env = URISTargetFollowingVectorEnv(3, protocol="fixed")
    _, info = env.reset(seed=0, options={"robot_pose": (1.0, 2.0, 0.5), "target": [[0.0, 0.0], [1.0, 1.0], [2.0, 3.0]]})
    np.testing.assert_array_equal(env.state, [[1.0, 2.0, 0.5, 0.0, 0.0]] * 3)
    np.testing.assert_array_equal(env.target, [[0.0, 0.0], [1.0, 1.0], [2.0, 3.0]])
    assert info["distance"][2] == pytest.approx(math.hypot(1.0, 1.0))


def test_bad_arguments_raise_clear_errors() -> None:
    for n in (0, -1, 2.5, "8", True):
        with pytest.raises(ValueError, match="num_envs"):
            URISTargetFollowingVectorEnv(n)
    with pytest.raises(ValueError, match="spiral"):
        URISTargetFollowingVectorEnv(2, protocol="spiral")
    with pytest.raises(ValueError, match="render_mode"):
        URISTargetFollowingVectorEnv(2, render_mode="human")
    with pytest.raises(ValueError, match="autoreset_mode"):
        URISTargetFollowingVectorEnv(2, autoreset_mode="sometimes")
    with pytest.raises(ValueError, match="max_episode_steps"):
        URISTargetFollowingVectorEnv(2, max_episode_steps=0)
    with pytest.raises(TypeError, match="gamma_z"):
        URISTargetFollowingVectorEnv(2, gamma_z=1.0)

    env = URISTargetFollowingVectorEnv(2)
    with pytest.raises(gym.error.ResetNeeded):
        env.step(np.array([0, 0]))
    with pytest.raises(ValueError, match="first reset"):
        env.reset(seed=0, options={"reset_mask": np.array([True, False])})
    env.reset(seed=0)
    for bad in (np.array([0, 4]), np.array([-1, 0]), np.array([0, 1, 2]), np.array([0.0, 1.0]), 3):
        with pytest.raises(ValueError, match="actions must be 2 integers in 0..3"):
            env.step(bad)
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=[1, 2, 3])
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=1.5)
    with pytest.raises(ValueError, match="bogus"):
        env.reset(options={"bogus": 1})
    for mask in ([True, False], np.array([1, 0]), np.array([True]), np.array([False, False])):
        with pytest.raises(ValueError, match="reset_mask"):
            env.reset(options={"reset_mask": mask})
    with pytest.raises(ValueError, match="robot_pose"):
        env.reset(options={"robot_pose": (1.0, 2.0)})
    with pytest.raises(ValueError, match="target"):
        env.reset(options={"target": [[1.0, 2.0]] * 3})
    continuous = URISTargetFollowingVectorEnv(2, continuous=True)
    continuous.reset(seed=0)
    for bad in (np.zeros(2), np.zeros((2, 3)), np.array([[np.nan, 0.0], [0.0, 0.0]])):
        with pytest.raises(ValueError, match="actions must be finite thrusts"):
            continuous.step(bad)


def test_rgb_array_render_gives_one_frame_per_vehicle(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")
    pytest.importorskip("pygame")
    env = URISTargetFollowingVectorEnv(2, render_mode="rgb_array")
    env.reset(seed=0, options={"robot_pose": (0.0, 0.0, 0.0), "target": (10.0, 10.0)})
    first = env.render()
    assert isinstance(first, tuple) and len(first) == 2
    assert first[0].dtype == np.uint8 and first[0].ndim == 3 and np.array_equal(first[0], first[1])
    for _ in range(20):
        env.step(np.array([0, 2]))  # vehicle 0 moves, vehicle 1 turns on the spot
    moved = env.render()
    assert (moved[0] != first[0]).any(axis=2).sum() > 50
    assert not np.array_equal(moved[0], moved[1])
    env.close()
    with pytest.warns(UserWarning, match="render_mode"):
        assert URISTargetFollowingVectorEnv(1).render() is None
