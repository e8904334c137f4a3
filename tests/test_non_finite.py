"""A NaN reward or observation stops learning with NonFiniteError and leaves ALL learner state (parameters,
traces, OLGARB baseline, step-rule statistics) at its last finite values: the model learns on and
round-trips through save/load."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.vec_env import DummyVecEnv

from sb3_olpomdp import OLPOMDP
from sb3_olpomdp.olpomdp import NonFiniteError

NAN_AT = 37  # the env step (1-based) whose reward or next observation is NaN


class _NaNAt(gym.Wrapper):
    """CartPole whose ``NAN_AT``-th step returns a NaN reward (``what="reward"``) or observation."""

    def __init__(self, env: gym.Env, what: str) -> None:
        super().__init__(env)
        self.what, self.n_steps, self.armed = what, 0, True

    def step(self, action):  # noqa: ANN001, ANN201
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.n_steps += 1
        if self.armed and self.n_steps == NAN_AT:
            if self.what == "reward":
                reward = float("nan")
            else:
                obs = np.full_like(obs, np.nan)
        return obs, reward, terminated, truncated, info


def _model(what: str, step_rule: str) -> OLPOMDP:
    env = DummyVecEnv([lambda: _NaNAt(gym.make("CartPole-v1"), what)])
    return OLPOMDP("MlpPolicy", env, learning_rate=1e-2, beta=0.9, baseline="average", step_rule=step_rule,
                   policy_kwargs=dict(net_arch=[8]), seed=3)  # fmt: skip


def _state(model: OLPOMDP) -> dict[str, np.ndarray]:
    rule = model._step_rule
    state = {"theta": model.policy.flatten_parameters().numpy().copy(), "traces": model.traces.copy(),
             "baseline": np.array([model.baseline_value])}  # fmt: skip
    for name in ("m", "v", "t"):
        if hasattr(rule, name):
            state[name] = np.array(getattr(rule, name), copy=True)
    return state


@pytest.mark.parametrize("step_rule", ["adam", "rmsprop", "sgd"])
def test_nan_reward_leaves_every_piece_of_state_at_its_last_finite_value(step_rule: str, tmp_path: Path) -> None:
    model = _model("reward", step_rule)
    with pytest.raises(NonFiniteError, match="non-finite reward"):
        model.learn(200)
    after = _state(model)
    reference = _model("reward", step_rule).learn(NAN_AT - 1)  # the same run, stopped one step earlier
    expected = _state(reference)
    assert set(after) == set(expected)
    for name, value in expected.items():
        assert np.all(np.isfinite(after[name])), name
        np.testing.assert_array_equal(after[name], value, err_msg=name)

    model.env.envs[0].armed = False  # the env is fixed: learning goes on from the finite state
    model.learn(100, reset_num_timesteps=False)
    assert np.all(np.isfinite(_state(model)["theta"]))
    model.save(tmp_path / "m.zip")
    loaded = OLPOMDP.load(tmp_path / "m.zip", env=model.env)
    for name, value in _state(model).items():
        np.testing.assert_array_equal(_state(loaded)[name], value, err_msg=name)
    loaded.learn(50, reset_num_timesteps=False)
    assert all(np.all(np.isfinite(v)) for v in _state(loaded).values())


def test_nan_observation_is_named_as_one() -> None:
    model = _model("obs", "adam")
    with pytest.raises(NonFiniteError) as info:
        model.learn(200)
    message = str(info.value)
    assert "observation" in message and "learning_rate" not in message
    assert all(np.all(np.isfinite(v)) for v in _state(model).values())
