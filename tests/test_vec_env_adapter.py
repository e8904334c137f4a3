"""``sb3_olpomdp.GymnasiumVectorEnvAdapter``: a Gymnasium vector env with SB3's VecEnv semantics.

It must give what SB3's own ``DummyVecEnv`` of the same scalar envs gives (observations, rewards, dones,
``terminal_observation``, ``TimeLimit.truncated``, ``reset_infos``), on the native URIS vector env and on
gymnasium's ``SyncVectorEnv`` of any env (CartPole here, which terminates), and OLPOMDP must learn through it.
"""

from __future__ import annotations

import csv
import math

import gymnasium as gym
import numpy as np
import pytest
import uris_auv  # noqa: F401  (registers the ids)
from gymnasium.vector import AutoresetMode, SyncVectorEnv
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.logger import configure
from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor
from uris_auv import URISTargetFollowingEnv, URISTargetFollowingVectorEnv

from sb3_olpomdp import OLPOMDP, GymnasiumVectorEnvAdapter
from sb3_olpomdp.vec_env import split_info

ENV_ID = "URIS/TargetFollowingFixed-v0"
PAPER = dict(learning_rate=1e-5, beta=0.999, policy_kwargs=dict(net_arch=[3]))


def assert_infos_equal(got: list[dict], expected: list[dict], where: str = "") -> None:
    assert len(got) == len(expected)
    for i, (g, e) in enumerate(zip(got, expected)):
        assert g.keys() == e.keys(), (where, i, sorted(g), sorted(e))
        for key in g:
            if isinstance(e[key], np.ndarray):
                np.testing.assert_allclose(g[key], e[key], rtol=1e-6, err_msg=f"{where} env {i} {key}")
            elif isinstance(e[key], float):
                assert type(g[key]) is float and g[key] == pytest.approx(e[key], rel=1e-12, abs=1e-12), (where, key)
            else:
                assert g[key] == e[key] and type(g[key]) is type(e[key]), (where, i, key, g[key], e[key])


def step_both(a, b, steps: int, seed: int) -> int:
    """Step two SB3 VecEnvs with the same random actions; assert they agree. Returns the number of dones."""
    a.seed(seed)
    b.seed(seed)
    np.testing.assert_allclose(a.reset(), b.reset(), rtol=1e-6)
    assert_infos_equal(a.reset_infos, b.reset_infos, "reset")
    rng = np.random.default_rng(seed)
    n_done = 0
    for t in range(steps):
        actions = rng.integers(0, a.action_space.n, a.num_envs)
        obs_a, rew_a, done_a, info_a = a.step(actions)
        obs_b, rew_b, done_b, info_b = b.step(actions)
        np.testing.assert_allclose(obs_a, obs_b, rtol=1e-6, err_msg=f"step {t}")
        assert rew_a.dtype == rew_b.dtype == np.float32 and done_a.dtype == done_b.dtype == bool
        np.testing.assert_array_equal(rew_a, rew_b)
        np.testing.assert_array_equal(done_a, done_b)
        assert_infos_equal(info_a, info_b, f"step {t}")
        if done_a.any():
            assert_infos_equal(a.reset_infos, b.reset_infos, f"reset infos at step {t}")
        n_done += int(done_a.sum())
    return n_done


# ------------------------------------------------------------------------- SB3 semantics
def test_uris_vector_env_equals_dummy_vec_env_of_scalar_envs() -> None:
    n = 3
    dummy = DummyVecEnv([lambda: URISTargetFollowingEnv(protocol="random") for _ in range(n)])
    adapter = GymnasiumVectorEnvAdapter(
        gym.make_vec("URIS/TargetFollowing-v0", n, vectorization_mode="vector_entry_point")
    )
    assert adapter.num_envs == n
    assert adapter.observation_space == dummy.observation_space and adapter.action_space == dummy.action_space
    dones = step_both(adapter, dummy, 1001, seed=4)
    assert dones == 2 * n  # every env truncated at 500 and at 1000


def test_dones_at_500_with_terminal_observation_and_time_limit_flag() -> None:
    adapter = GymnasiumVectorEnvAdapter(URISTargetFollowingVectorEnv(2, protocol="fixed"))
    adapter.seed(0)
    obs = adapter.reset()
    for t in range(1, 501):
        last = obs
        obs, rewards, dones, infos = adapter.step(np.array([0, 2]))
        assert dones.all() == (t == 500) and dones.any() == (t == 500)
        assert all(info["TimeLimit.truncated"] is (t == 500) for info in infos)
        if t < 500:
            assert all("terminal_observation" not in info for info in infos)
    for i in range(2):
        terminal = infos[i]["terminal_observation"]
        assert terminal.shape == (4,) and terminal.dtype == np.float32
        assert not np.array_equal(terminal, obs[i]) and not np.array_equal(terminal, last[i])
        # infos[i] is the last step of the ended episode, reset_infos[i] the first of the next one
        assert infos[i]["distance"] == pytest.approx(float(terminal[0]), rel=1e-6)
        assert adapter.reset_infos[i]["distance"] == pytest.approx(math.hypot(20.0, 20.0))
        assert obs[i, 0] == pytest.approx(math.hypot(20.0, 20.0))
        assert "TimeLimit.truncated" not in adapter.reset_infos[i]


@pytest.mark.parametrize("mode", [AutoresetMode.SAME_STEP, AutoresetMode.DISABLED])
def test_generic_sync_vector_env_with_terminations(mode: AutoresetMode) -> None:
    """Not URIS-specific: CartPole in a SyncVectorEnv terminates often; same as SB3's DummyVecEnv."""
    n = 3
    dummy = DummyVecEnv([lambda: gym.make("CartPole-v1") for _ in range(n)])
    venv = gym.make_vec("CartPole-v1", n, vectorization_mode="sync", vector_kwargs={"autoreset_mode": mode})
    adapter = GymnasiumVectorEnvAdapter(venv)
    assert adapter.autoreset_mode is mode
    dones = step_both(adapter, dummy, 300, seed=1)
    assert dones > 10
    adapter.close()


def test_same_step_equals_disabled_and_sync_vector_env() -> None:
    """The URIS vector env in DISABLED mode (the adapter resets) and a SyncVectorEnv of scalar envs agree."""
    n, kwargs = 2, dict(protocol="chase", max_episode_steps=40)
    same = GymnasiumVectorEnvAdapter(URISTargetFollowingVectorEnv(n, **kwargs))
    disabled = GymnasiumVectorEnvAdapter(URISTargetFollowingVectorEnv(n, autoreset_mode="Disabled", **kwargs))
    sync = GymnasiumVectorEnvAdapter(
        SyncVectorEnv([lambda: URISTargetFollowingEnv(**kwargs) for _ in range(n)], autoreset_mode="SameStep")
    )
    assert step_both(same, disabled, 130, seed=2) == 3 * n
    assert step_both(same, sync, 130, seed=2) == 3 * n


def test_seed_and_options_reach_the_vector_env() -> None:
    adapter = GymnasiumVectorEnvAdapter(URISTargetFollowingVectorEnv(3, protocol="random"))
    assert adapter.seed(7) == [7, 8, 9]
    obs = adapter.reset()
    np.testing.assert_array_equal(obs, URISTargetFollowingVectorEnv(3).reset(seed=7)[0])
    unseeded = adapter.reset()  # the seeds are used once
    assert not np.array_equal(unseeded, obs)
    adapter.set_options({"robot_pose": (1.0, 2.0, 0.0), "target": (1.0, 5.0)})
    obs = adapter.reset()
    np.testing.assert_allclose(obs[:, 0], 3.0)
    adapter.set_options([{"target": (0.0, 0.0)}, {"target": (1.0, 1.0)}, {"target": (2.0, 2.0)}])
    with pytest.raises(ValueError, match="one options dict"):
        adapter.reset()


def test_attributes_and_methods() -> None:
    native = GymnasiumVectorEnvAdapter(URISTargetFollowingVectorEnv(2, protocol="fixed"))
    assert native.get_attr("protocol") == ["fixed", "fixed"]
    assert native.get_attr("protocol", indices=[1]) == ["fixed"]
    assert native.has_attr("coefficients") and not native.has_attr("no_such_thing")
    native.set_attr("max_episode_steps", 7)
    native.reset()
    dones = [native.step(np.array([0, 0]))[2].all() for _ in range(7)]
    assert dones == [False] * 6 + [True]
    with pytest.raises(ValueError, match="indices=None"):
        native.set_attr("max_episode_steps", 9, indices=[0])
    with pytest.raises(ValueError, match="indices=None"):
        native.env_method("reset", indices=[1])
    obs, _ = native.env_method("reset", seed=3)[0]
    np.testing.assert_array_equal(obs, URISTargetFollowingVectorEnv(2, protocol="fixed").reset(seed=3)[0])
    assert native.env_is_wrapped(gym.Wrapper) == [False, False]

    sync = GymnasiumVectorEnvAdapter(
        SyncVectorEnv(
            [lambda p=p: URISTargetFollowingEnv(protocol=p) for p in ("fixed", "random", "chase")],
            autoreset_mode="SameStep",
        )
    )
    assert sync.get_attr("protocol") == ["fixed", "random", "chase"]
    assert sync.get_attr("protocol", indices=[0, 2]) == ["fixed", "chase"]
    sync.set_attr("max_episode_steps", 9, indices=[1])
    assert sync.get_attr("max_episode_steps") == [500, 9, 500]
    assert [info["x"] for _, info in sync.env_method("reset", seed=0, indices=[1])] == [
        URISTargetFollowingEnv().reset(seed=0)[1]["x"]
    ]
    assert sync.env_is_wrapped(gym.Wrapper) == [False] * 3


def test_vec_monitor_records_episodes() -> None:
    venv = VecMonitor(GymnasiumVectorEnvAdapter(gym.make_vec(ENV_ID, 4, vectorization_mode="vector_entry_point")))
    venv.reset()
    total = np.zeros(4)
    for _ in range(500):
        _, rewards, dones, infos = venv.step(np.zeros(4, dtype=np.int64))
        total += rewards
    assert dones.all()
    for i in range(4):
        assert infos[i]["episode"]["l"] == 500 and infos[i]["episode"]["r"] == pytest.approx(total[i])


# ------------------------------------------------------------------------------- OLPOMDP
def test_olpomdp_through_adapter_equals_dummy_vec_env_and_logs(tmp_path) -> None:
    """OLPOMDP on VecMonitor(adapter(vector env)) learns exactly what it learns on make_vec_env, and logs it."""
    steps = 8 * 1100
    reference = OLPOMDP("MlpPolicy", make_vec_env(ENV_ID, 8, seed=0), seed=0, **PAPER).learn(steps)
    venv = VecMonitor(GymnasiumVectorEnvAdapter(gym.make_vec(ENV_ID, 8, vectorization_mode="vector_entry_point")))
    model = OLPOMDP("MlpPolicy", venv, seed=0, **PAPER)
    theta0 = model.policy.flatten_parameters().numpy().copy()
    model.set_logger(configure(str(tmp_path), ["csv"]))
    model.learn(steps, log_interval=1)
    theta = model.policy.flatten_parameters().numpy()
    assert model.num_timesteps == steps and np.abs(theta - theta0).max() > 1e-4
    np.testing.assert_allclose(theta, reference.policy.flatten_parameters().numpy(), rtol=0, atol=1e-6)
    assert len(model.ep_info_buffer) == 16 and all(ep["l"] == 500 for ep in model.ep_info_buffer)
    assert [ep["r"] for ep in model.ep_info_buffer] == pytest.approx([ep["r"] for ep in reference.ep_info_buffer])
    with open(tmp_path / "progress.csv") as f:
        rows = list(csv.DictReader(f))
    logged = [float(r["rollout/ep_rew_mean"]) for r in rows if r.get("rollout/ep_rew_mean")]
    assert len(logged) >= 2 and all(-500.0 <= v <= 0.0 for v in logged)
    assert logged[-1] == pytest.approx(np.mean([ep["r"] for ep in model.ep_info_buffer]))


# ---------------------------------------------------------------------------------- errors
def test_bad_inputs_raise_value_errors() -> None:
    with pytest.raises(ValueError, match="gymnasium.vector.VectorEnv"):
        GymnasiumVectorEnvAdapter(gym.make(ENV_ID))
    with pytest.raises(ValueError, match="NextStep"):
        GymnasiumVectorEnvAdapter(gym.make_vec(ENV_ID, 2, vectorization_mode="sync"))  # gymnasium's default mode
    with pytest.raises(ValueError, match="NextStep"):
        GymnasiumVectorEnvAdapter(URISTargetFollowingVectorEnv(2, autoreset_mode=AutoresetMode.NEXT_STEP))
    venv = URISTargetFollowingVectorEnv(2)
    venv.metadata = {key: value for key, value in venv.metadata.items() if key != "autoreset_mode"}
    with pytest.raises(ValueError, match="autoreset_mode"):
        GymnasiumVectorEnvAdapter(venv)


def test_split_info_honours_masks_and_nesting() -> None:
    info = {
        "a": np.array([1, 2, 3]),
        "_a": np.array([True, False, True]),
        "b": {"r": np.array([1.5, 0.0, 2.5]), "l": np.array([4, 0, 5])},
        "_b": np.array([True, False, True]),
        "rows": np.arange(6.0).reshape(3, 2),
        "objects": np.array([None, "x", None], dtype=object),
        "constant": 7,
    }
    rows = split_info(info, 3)
    np.testing.assert_array_equal(rows[0].pop("rows"), [0.0, 1.0])
    assert rows[0] == {"a": 1, "b": {"r": 1.5, "l": 4}, "objects": None, "constant": 7}
    assert set(rows[1]) == {"rows", "objects", "constant"} and rows[1]["objects"] == "x"
    assert type(rows[2]["a"]) is int and type(rows[2]["b"]["r"]) is float
    assert split_info({}, 2) == [{}, {}]
    assert split_info({"x": np.array([1.0, 2.0]), "_x": np.array([True, True])}, 2, extra={"k": [True, False]}) == [
        {"x": 1.0, "k": True},
        {"x": 2.0, "k": False},
    ]
    assert split_info({"final_obs": np.array([None, None]), "x": np.zeros(2)}, 2, frozenset({"final_obs"})) == [
        {"x": 0.0},
        {"x": 0.0},
    ]


def test_rgb_array_render_through_sb3(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")
    pytest.importorskip("pygame")
    adapter = GymnasiumVectorEnvAdapter(URISTargetFollowingVectorEnv(2, render_mode="rgb_array"))
    adapter.reset()
    images = adapter.get_images()
    assert len(images) == 2 and images[0].ndim == 3
    tiled = adapter.render(mode="rgb_array")
    assert tiled.shape[2] == 3 and tiled.shape[0] * tiled.shape[1] >= 2 * images[0].shape[0] * images[0].shape[1]
    adapter.close()
