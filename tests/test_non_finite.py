"""A NaN reward or observation stops learning with NonFiniteError and leaves ALL learner state (parameters,
traces, OLGARB baseline, step-rule statistics) at its last finite values: the model learns on and
round-trips through save/load."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch as th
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
    return OLPOMDP(
        "MlpPolicy",
        env,
        learning_rate=1e-2,
        beta=0.9,
        baseline="average",
        step_rule=step_rule,
        policy_kwargs=dict(net_arch=[8]),
        seed=3,
    )


def _state(model: OLPOMDP) -> dict[str, np.ndarray]:
    rule = model._step_rule
    state = {
        "theta": model.policy.flatten_parameters().numpy().copy(),
        "traces": model.traces.copy(),
        "baseline": np.array([model.baseline_value]),
    }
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


class _HugeRewardFrom(gym.Wrapper):
    """CartPole whose rewards from the ``NAN_AT``-th step on are ``scale`` (1e20): finite, but g_t^2 ~ 1e40 is not a
    float32."""

    def __init__(self, env: gym.Env, scale: float) -> None:
        super().__init__(env)
        self.n_steps, self.armed, self.scale = 0, True, scale

    def step(self, action):  # noqa: ANN001, ANN201
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.n_steps += 1
        if self.armed and self.n_steps >= NAN_AT:
            reward = self.scale * reward
        return obs, reward, terminated, truncated, info


def _huge_reward_model(scale: float = 1e20, **kwargs) -> OLPOMDP:
    env = DummyVecEnv([lambda: _HugeRewardFrom(gym.make("CartPole-v1"), scale)])
    return OLPOMDP(
        "MlpPolicy",
        env,
        learning_rate=1e-2,
        beta=0.9,
        baseline="average",
        seed=3,
        **{"policy_kwargs": dict(net_arch=[8]), **kwargs},
    )


def _optimizer_state(model: OLPOMDP) -> dict[str, np.ndarray]:
    return {
        f"{index}.{key}": th.as_tensor(value).numpy().copy()
        for index, state in model.policy.optimizer.state_dict()["state"].items()
        for key, value in state.items()
    }


@pytest.mark.parametrize("step_rule", ["adam", "rmsprop"])
def test_a_step_rules_moment_overflowing_is_non_finite_and_leaves_the_state(step_rule: str) -> None:
    """A reward of 1e20 is finite, but Adam's and RMSprop's average of g_t^2 overflows float32 to inf (and would
    freeze those parameters for good with a zero step): the same NonFiniteError as a NaN, naming the moment and
    VecNormalize, with theta, traces, baseline, the rule's moments and step count as before the step."""
    model = _huge_reward_model(step_rule=step_rule)
    with pytest.raises(NonFiniteError, match=r"at step 37 .*overflow float32 .*1e\+20.*VecNormalize") as info:
        model.learn(200)
    assert ("second moment" if step_rule == "adam" else "average v of g_t^2") in str(info.value)
    reference = _huge_reward_model(step_rule=step_rule).learn(NAN_AT - 1)
    after, expected = _state(model), _state(reference)
    assert set(after) == set(expected) and {"m", "v", "t"} >= set(after) - {"theta", "traces", "baseline"}
    for name, value in expected.items():
        np.testing.assert_array_equal(after[name], value, err_msg=name)
    model.env.envs[0].armed = False  # rewards back to 1: learning goes on, every parameter free to move
    model.learn(100, reset_num_timesteps=False)
    assert np.all(np.isfinite(model._step_rule.v)) and np.all(model._step_rule.v > 0)


def test_a_torch_optimizers_state_overflowing_is_undone_the_same_way() -> None:
    """``th.optim.Adam`` (policy_kwargs optimizer_class) on rewards of 1e30 (it forms (1 - beta2) g g, which 1e20
    does not overflow): its ``exp_avg_sq`` overflows; the step is undone, parameters and optimizer state as before."""
    kwargs = dict(scale=1e30, policy_kwargs=dict(net_arch=[8], optimizer_class=th.optim.Adam))
    model = _huge_reward_model(**kwargs)
    with pytest.raises(NonFiniteError, match=r"at step 37 the optimizer's state 'exp_avg_sq' would overflow"):
        model.learn(200)
    reference = _huge_reward_model(**kwargs).learn(NAN_AT - 1)
    for name, value in _state(reference).items():
        np.testing.assert_array_equal(_state(model)[name], value, err_msg=name)
    ours, theirs = _optimizer_state(model), _optimizer_state(reference)
    assert ours.keys() == theirs.keys() and any(k.endswith("exp_avg_sq") for k in ours)
    for name, value in theirs.items():
        np.testing.assert_array_equal(ours[name], value, err_msg=name)
    model.env.envs[0].armed = False
    model.learn(100, reset_num_timesteps=False)
    assert all(np.all(np.isfinite(v)) for v in _optimizer_state(model).values())


class _NaNOnce(_NaNAt):
    """``_NaNAt`` whose NaN reward comes once in the process: the first trial diverges, the next ones do not."""

    fired = False

    def step(self, action):  # noqa: ANN001, ANN201
        self.armed = self.armed and not _NaNOnce.fired
        _NaNOnce.fired = _NaNOnce.fired or (self.armed and self.n_steps + 1 == NAN_AT)
        return super().step(action)


def _nan_reward_cartpole() -> gym.Env:
    return _NaNOnce(gym.make("CartPole-v1"), "reward")


def test_a_diverging_optuna_trial_is_pruned_and_the_study_goes_on(tmp_path: Path) -> None:
    """rl-zoo3's objective prunes a trial that raises ValueError (SB3's NaN error): NonFiniteError is one, so a
    trial whose OLPOMDP diverges does not end ``train -optimize`` (nor a cell of ``tune``): the next one runs."""
    import optuna
    import yaml

    from sb3_olpomdp.harness.zoo.commands import train_main

    env_id = "NaNRewardCartPole-v0"
    if env_id not in gym.registry:
        gym.register(env_id, entry_point=_nan_reward_cartpole, max_episode_steps=500)
    conf = tmp_path / "olpomdp.yml"
    conf.write_text(yaml.safe_dump({env_id: {"policy": "MlpPolicy", "n_timesteps": 400}}))
    journal = tmp_path / "study.log"
    argv = [
        "--algo", "olpomdp", "--env", env_id, "--conf-file", str(conf), "-optimize", "--n-trials", "2",
        "--n-timesteps", "400", "--n-evaluations", "1", "--eval-episodes", "1", "--n-startup-trials", "2",
        "--sampler", "random", "--pruner", "none", "--storage", str(journal), "--study-name", "nan",
        "-f", str(tmp_path / "logs"), "--no-optim-plots", "--vec-env", "dummy", "--verbose", "0",
    ]  # fmt: skip
    assert train_main(argv) == 0
    storage = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(journal)))
    states = [t.state for t in optuna.load_study(study_name="nan", storage=storage).trials]
    assert states == [optuna.trial.TrialState.PRUNED, optuna.trial.TrialState.COMPLETE]
