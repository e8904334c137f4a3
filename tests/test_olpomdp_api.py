"""OLPOMDP honours the SB3 contract: learn/predict/save/load, callbacks, logging, seeding, VecNormalize."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
import torch as th
import uris_auv  # noqa: F401
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.distributions import CategoricalDistribution, DiagGaussianDistribution
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.envs import BitFlippingEnv
from stable_baselines3.common.torch_layers import CombinedExtractor, NatureCNN
from stable_baselines3.common.vec_env import VecNormalize

from sb3_olpomdp import OLPOMDP, OLPOMDPPolicy
from sb3_olpomdp.harness.zoo.dropin_envs import make_identity_image
from sb3_olpomdp.policies import CnnPolicy, MultiInputPolicy


def bit_flipping_images():
    """SB3's goal env with a Dict of channel-last images (SB3 transposes them; CombinedExtractor's CNNs)."""
    return BitFlippingEnv(n_bits=4, image_obs_space=True, channel_first=False)


ENV = "URIS/TargetFollowingFixed-v0"
PAPER = dict(learning_rate=1e-3, beta=0.99, policy_kwargs=dict(net_arch=[3]))


def params_of(model):
    return th.cat([p.detach().reshape(-1) for p in model.policy.parameters()]).numpy().copy()


class StopAfter(BaseCallback):
    def __init__(self, n_calls: int):
        super().__init__()
        self.stop_at = n_calls

    def _on_step(self) -> bool:
        return self.n_calls < self.stop_at


def test_defaults_construct_and_learn():
    model = OLPOMDP("MlpPolicy", "CartPole-v1")
    model.learn(64)
    assert model.num_timesteps == 64


@pytest.mark.parametrize("n_envs", [1, 4])
def test_learn_stops_at_exactly_total_timesteps(n_envs):
    model = OLPOMDP("MlpPolicy", make_vec_env(ENV, n_envs=n_envs, seed=0), seed=0, **PAPER)
    model.learn(1000)
    assert model.num_timesteps == 1000
    assert model._n_updates == 1000 // n_envs  # one update of theta per vectorised step
    model.learn(200, reset_num_timesteps=False)
    assert model.num_timesteps == 1200
    assert model._n_updates == 1200 // n_envs


def test_total_timesteps_must_be_multiple_of_n_envs():
    model = OLPOMDP("MlpPolicy", make_vec_env(ENV, n_envs=3, seed=0), seed=0)
    with pytest.raises(ValueError, match=r"total_timesteps=100 .* n_envs=3.*multiple"):
        model.learn(100)


def test_callback_returning_false_stops_learning():
    model = OLPOMDP("MlpPolicy", make_vec_env(ENV, n_envs=2, seed=0), seed=0)
    callback = StopAfter(7)
    model.learn(1000, callback=callback)
    assert callback.n_calls == 7
    assert model.num_timesteps == 14


def test_same_seed_bit_identical_parameters_different_seed_differs():
    runs = []
    for seed in (5, 5, 6):
        model = OLPOMDP("MlpPolicy", make_vec_env(ENV, n_envs=2, seed=seed), seed=seed, **PAPER)
        model.learn(1000)
        runs.append(params_of(model))
    assert np.array_equal(runs[0], runs[1])
    assert not np.array_equal(runs[0], runs[2])


def test_save_load_round_trip_keeps_parameters_traces_and_resumes(tmp_path):
    env = make_vec_env(ENV, n_envs=2, seed=0)
    model = OLPOMDP("MlpPolicy", env, seed=0, **PAPER)
    model.learn(1000)
    assert np.abs(model.traces).max() > 0
    model.save(tmp_path / "olpomdp.zip")
    loaded = OLPOMDP.load(tmp_path / "olpomdp.zip")
    assert np.array_equal(params_of(loaded), params_of(model))
    assert np.array_equal(loaded.traces, model.traces)
    assert loaded.beta == model.beta and loaded.num_timesteps == 1000
    obs = np.random.default_rng(0).normal(0, 5, (16, 4)).astype(np.float32)
    np.testing.assert_array_equal(loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0])
    # the action generator's state is restored too: both draw the same next actions
    assert loaded._rng.bit_generator.state == model._rng.bit_generator.state

    # training continues from the saved traces and step count
    resumed = OLPOMDP.load(tmp_path / "olpomdp.zip", env=make_vec_env(ENV, n_envs=2, seed=1))
    before = params_of(resumed)
    resumed.learn(400, reset_num_timesteps=False)
    assert resumed.num_timesteps == 1400
    assert not np.array_equal(params_of(resumed), before)


def test_save_load_keeps_obs_scale(tmp_path):
    scale = [0.05, 0.25, 0.5, 2.0]
    model = OLPOMDP("MlpPolicy", ENV, seed=0, **(PAPER | dict(policy_kwargs=dict(net_arch=[3], obs_scale=scale))))
    model.learn(200)
    model.save(tmp_path / "scaled.zip")
    loaded = OLPOMDP.load(tmp_path / "scaled.zip")
    assert loaded.policy.obs_scale == scale
    obs = np.random.default_rng(0).normal(0, 5, (16, 4)).astype(np.float32)
    np.testing.assert_array_equal(loaded.policy.extract_features(th.as_tensor(obs)).numpy(), obs * np.float32(scale))
    np.testing.assert_array_equal(loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0])


def test_load_with_other_n_envs_resets_traces_with_warning(tmp_path):
    model = OLPOMDP("MlpPolicy", make_vec_env(ENV, n_envs=2, seed=0), seed=0, **PAPER)
    model.learn(100)
    model.save(tmp_path / "m.zip")
    with pytest.warns(UserWarning, match="traces are reset"):
        loaded = OLPOMDP.load(tmp_path / "m.zip", env=make_vec_env(ENV, n_envs=3, seed=0))
    assert loaded.traces.shape == (3, model.traces.shape[1]) and not loaded.traces.any()


def test_predict_and_get_distribution():
    model = OLPOMDP("MlpPolicy", ENV, seed=0, policy_kwargs=dict(net_arch=[3]))
    assert isinstance(model.policy, OLPOMDPPolicy)
    obs = np.zeros(4, dtype=np.float32)
    action, state = model.predict(obs, deterministic=True)
    assert state is None and model.action_space.contains(int(action))
    dist = model.policy.get_distribution(th.zeros((5, 4)))
    assert isinstance(dist, CategoricalDistribution)
    probs = dist.distribution.probs
    assert probs.shape == (5, 4) and th.allclose(probs.sum(1), th.ones(5))
    # the paper's network: 4 inputs -> 3 tanh -> 4 outputs
    assert sum(p.numel() for p in model.policy.parameters()) == 4 * 3 + 3 + 3 * 4 + 4


def test_gaussian_policy_on_box_actions():
    model = OLPOMDP("MlpPolicy", "Pendulum-v1", seed=0, learning_rate=1e-4)
    assert isinstance(model.policy.get_distribution(th.zeros((2, 3))), DiagGaussianDistribution)
    model.learn(300)
    action, _ = model.predict(np.zeros(3, dtype=np.float32))
    assert action.shape == (1,) and -2.0 <= action[0] <= 2.0


def test_vec_normalize_and_multi_env():
    env = VecNormalize(make_vec_env(ENV, n_envs=4, seed=0), norm_reward=False)
    model = OLPOMDP("MlpPolicy", env, seed=0, **PAPER)
    model.learn(2000)
    assert model.num_timesteps == 2000
    assert env.obs_rms.count > 2000  # statistics were updated from the observations OLPOMDP saw
    assert np.abs(model._last_obs).max() < 10.0  # normalized observations reached the policy


class TraceAtEpisodeEnd(BaseCallback):
    """Records the total trace magnitude right after each episode end of env 0."""

    def __init__(self) -> None:
        super().__init__()
        self.seen: list[float] = []

    def _on_step(self) -> bool:
        if self.locals["dones"][0]:
            self.seen.append(float(np.abs(self.model.traces).sum()))
        return True


def test_trace_persists_across_episodes_unless_reset():
    for trace_reset in (False, True):
        env = make_vec_env("CartPole-v1", n_envs=1, seed=0)
        model = OLPOMDP("MlpPolicy", env, seed=0, trace_reset=trace_reset, learning_rate=1e-3)
        watch = TraceAtEpisodeEnd()
        model.learn(400, callback=watch)
        assert watch.seen, "CartPole episodes should end within 400 steps"
        assert (max(watch.seen) == 0.0) == trace_reset


def test_tensorboard_logs_standard_and_olpomdp_keys(tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    model = OLPOMDP("MlpPolicy", ENV, seed=0, tensorboard_log=str(tmp_path), **PAPER)
    model.learn(2000, log_interval=1, tb_log_name="run")
    (run_dir,) = list(tmp_path.iterdir())
    acc = EventAccumulator(str(run_dir))
    acc.Reload()
    tags = set(acc.Tags()["scalars"])
    expected = {
        "rollout/ep_rew_mean",
        "rollout/ep_len_mean",
        "time/fps",
        "train/learning_rate",
        "train/trace_norm",
        "train/entropy",
        "train/param_norm",
    }
    assert expected <= tags, tags
    steps = [e.step for e in acc.Scalars("rollout/ep_rew_mean")]
    assert steps[:4] == [500, 1000, 1500, 2000]
    entropy = [e.value for e in acc.Scalars("train/entropy")]
    assert all(0.0 < h <= np.log(4) + 1e-6 for h in entropy)
    lr = [e.value for e in acc.Scalars("train/learning_rate")]
    assert lr[0] == pytest.approx(1e-3)


def test_learning_rate_schedule_is_followed():
    seen = []

    class Watch(BaseCallback):
        def _on_step(self) -> bool:
            seen.append(self.model._last_alpha)
            return True

    model = OLPOMDP("MlpPolicy", ENV, seed=0, learning_rate=lambda progress: 1e-3 * progress)
    model.learn(100, callback=Watch())
    assert seen[0] == pytest.approx(1e-3) and seen[-1] == pytest.approx(1e-3 * 0.01)
    assert all(a > b for a, b in zip(seen, seen[1:]))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(beta=1.0), r"beta=1\.0 .*\[0, 1\)"),
        (dict(beta=-0.1), r"beta=-0\.1 .*\[0, 1\)"),
        (dict(beta="0.9"), r"beta='0\.9'"),
        (dict(learning_rate=0.0), r"learning_rate=0\.0 .*> 0"),
        (dict(learning_rate=-1e-3), r"learning_rate=-0\.001"),
        (dict(learning_rate=float("inf")), r"learning_rate=inf .*finite"),
        (dict(learning_rate=lambda p: -1.0), r"learning_rate schedule .*-1\.0"),
        (dict(device="gpu"), r"device='gpu' is not allowed: use 'auto', 'cpu', 'cuda'"),
        (dict(baseline="median"), r"baseline='median' .*None, 'average'"),
        (dict(baseline="average", baseline_rate=0.0), r"baseline_rate=0\.0 .*\(0, 1\]"),
        (dict(step_rule="lbfgs"), r"step_rule='lbfgs' .*adam.*rmsprop.*sgd"),
        (dict(step_rule="adam", step_rule_kwargs=dict(momentum=0.9)), r"step_rule_kwargs=.*momentum"),
        (dict(policy_kwargs=dict(net_arch=dict(qf=[3]))), r"net_arch=\{'qf': \[3\]\} .*keys must be 'pi' and 'vf'"),
        (dict(policy_kwargs=dict(net_arch=dict(pi=[3, 0]))), r"net_arch=.*\[3, 0\] is not a list of whole numbers > 0"),
        (dict(closed_form="yes"), r"closed_form='yes' is not allowed"),
        (dict(policy_kwargs=dict(obs_scale=[0.05, 0.3])), r"obs_scale=\[0\.05, 0\.3\] .*4 finite, non-zero"),
        (dict(policy_kwargs=dict(obs_scale=[1, 0, 1, 1])), r"obs_scale=.*non-zero"),
        (dict(policy_kwargs=dict(obs_scale="small")), r"obs_scale='small' .*list of numbers"),
    ],
)
def test_bad_arguments_raise_value_error_naming_them(kwargs, match):
    with pytest.raises(ValueError, match=match):
        OLPOMDP("MlpPolicy", ENV, **kwargs)


@pytest.mark.parametrize(
    "space",
    [
        gym.spaces.Tuple([gym.spaces.Discrete(2), gym.spaces.Discrete(3)]),
        gym.spaces.Dict({"a": gym.spaces.Discrete(2)}),
        gym.spaces.MultiDiscrete([[2, 3], [2, 2]]),
        gym.spaces.MultiBinary([2, 2]),
        gym.spaces.Box(-np.inf, np.inf, (2,)),
    ],
)
def test_unsupported_action_space_names_it_and_lists_the_allowed(space):
    class Env(gym.Env):
        observation_space = gym.spaces.Box(-1, 1, (2,))
        action_space = space

    with pytest.raises(ValueError, match=r"does not support the action space") as err:
        OLPOMDP("MlpPolicy", Env())
    assert str(space) in str(err.value)
    allowed = "Discrete" if isinstance(space, gym.spaces.Box) else "MultiDiscrete with a 1-D nvec"
    assert allowed in str(err.value) or "finite bounds" in str(err.value)


@pytest.mark.parametrize(
    "space",
    [
        gym.spaces.Tuple([gym.spaces.Box(-1, 1, (2,))]),
        gym.spaces.Dict({"a": gym.spaces.Dict({"b": gym.spaces.Box(-1, 1, (2,))})}),
        gym.spaces.Text(5),
    ],
)
def test_unsupported_observation_space_names_it_and_lists_the_allowed(space):
    class Env(gym.Env):
        observation_space = space
        action_space = gym.spaces.Discrete(2)

    with pytest.raises(ValueError, match=r"observation space .*allowed are Box, Discrete, MultiDiscrete and "):
        OLPOMDP("MultiInputPolicy", Env())


def test_dict_observations_need_multi_input_policy_as_in_sb3():
    from stable_baselines3.common.envs import SimpleMultiObsEnv

    with pytest.raises(ValueError, match="MultiInputPolicy"):
        OLPOMDP("MlpPolicy", SimpleMultiObsEnv())


class RewardAt(gym.Wrapper):
    """Returns ``value`` as the reward at step ``at``."""

    def __init__(self, env, at, value):
        super().__init__(env)
        self.at, self.value, self.t = at, value, 0

    def step(self, action):
        obs, r, term, trunc, info = self.env.step(action)
        self.t += 1
        return obs, (self.value if self.t == self.at else r), term, trunc, info


def test_non_finite_reward_stops_learning_naming_the_step():
    from sb3_olpomdp import NonFiniteError

    model = OLPOMDP("MlpPolicy", RewardAt(gym.make(ENV), 37, float("nan")), seed=0)
    with pytest.raises(NonFiniteError, match=r"non-finite reward \[nan\] at step 37"):
        model.learn(100)
    assert np.isfinite(params_of(model)).all()


def test_diverging_parameters_stop_learning_naming_the_step():
    from sb3_olpomdp import NonFiniteError

    model = OLPOMDP("MlpPolicy", RewardAt(gym.make(ENV), 12, -1e38), seed=0, learning_rate=1e3)
    with pytest.raises(NonFiniteError, match=r"update at step 12 would make the policy parameters non-finite"):
        model.learn(100)
    assert np.isfinite(params_of(model)).all()


def test_save_load_keeps_adaptive_step_and_baseline_state(tmp_path):
    model = OLPOMDP("MlpPolicy", ENV, seed=0, step_rule="adam", baseline="average", **PAPER)
    model.learn(600)
    model.save(tmp_path / "adam.zip")
    loaded = OLPOMDP.load(tmp_path / "adam.zip")
    assert loaded._step_rule.t == 600 and np.array_equal(loaded._step_rule.v, model._step_rule.v)
    assert loaded.baseline_value == model.baseline_value < 0


def test_progress_bar(capsys):
    model = OLPOMDP("MlpPolicy", ENV, seed=0)
    model.learn(300, progress_bar=True)
    assert model.num_timesteps == 300


@pytest.mark.parametrize(
    "policy, make_env, policy_class",
    [
        ("CnnPolicy", make_identity_image, CnnPolicy),
        ("MultiInputPolicy", bit_flipping_images, MultiInputPolicy),
    ],
)
def test_cnn_and_multi_input_policies_learn_save_load(policy, make_env, policy_class, tmp_path):
    model = OLPOMDP(policy, make_vec_env(make_env, n_envs=2, seed=0), seed=0, learning_rate=1e-3)
    assert type(model.policy) is policy_class
    extractor = {"CnnPolicy": NatureCNN, "MultiInputPolicy": CombinedExtractor}[policy]
    assert isinstance(model.policy.features_extractor, extractor)
    assert model.policy.net_arch == ([] if policy == "CnnPolicy" else [64, 64])  # SB3's defaults
    model.learn(60)
    model.save(tmp_path / "model.zip")
    loaded = OLPOMDP.load(tmp_path / "model.zip", env=make_vec_env(make_env, n_envs=2, seed=1))
    assert type(loaded.policy) is policy_class
    assert np.array_equal(params_of(loaded), params_of(model))
    assert np.array_equal(loaded.traces, model.traces)
    obs = loaded.env.reset()
    np.testing.assert_array_equal(loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0])
    loaded.learn(20, reset_num_timesteps=False)
    assert loaded.num_timesteps == 80


@pytest.mark.parametrize("device", ["auto", "cpu", "cuda", th.device("cpu")])
def test_device_is_resolved_as_sb3_does(device):
    from stable_baselines3.common.utils import get_device

    from sb3_olpomdp.score_function import ClosedFormScore

    model = OLPOMDP("MlpPolicy", ENV, seed=0, device=device, **PAPER)
    assert model.device == get_device(device) and model.policy.device == model.device
    model.learn(50)
    assert isinstance(model._score, ClosedFormScore) == (model.device.type == "cpu")


@pytest.mark.skipif(not th.cuda.is_available(), reason="needs a CUDA device")
def test_mlp_policy_on_cuda_warns_once_and_learns_as_on_the_cpu():
    runs = []
    for device in ("cpu", "cuda"):
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always")
            model = OLPOMDP("MlpPolicy", ENV, seed=0, device=device, closed_form=False, **PAPER)
            model.learn(200)
        assert sum("closed-form score" in str(w.message) for w in seen) == (device == "cuda")
        runs.append(params_of(model))
    np.testing.assert_allclose(runs[0], runs[1], atol=1e-5)


def test_loading_a_zip_saved_by_another_algorithm_says_so(tmp_path):
    from stable_baselines3 import PPO

    PPO("MlpPolicy", "CartPole-v1", n_steps=64, batch_size=64, seed=0).save(tmp_path / "ppo.zip")
    with pytest.raises(ValueError, match=r"ppo\.zip.*saved by another algorithm .*ActorCriticPolicy") as err:
        OLPOMDP.load(tmp_path / "ppo.zip")
    assert "\n" not in str(err.value)


def test_a_policy_class_that_is_not_an_olpomdp_policy_is_a_value_error():
    from stable_baselines3.common.policies import ActorCriticPolicy

    with pytest.raises(ValueError, match=r"policy=.*ActorCriticPolicy is not allowed.*'CnnPolicy'"):
        OLPOMDP(ActorCriticPolicy, "CartPole-v1")
