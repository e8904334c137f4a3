"""OLPOMDP takes what SB3 users pass A2C/PPO: every ``net_arch`` form, ``optimizer_class`` / ``optimizer_kwargs``,
train mode while learning and eval mode to predict.

The cases marked "SB3:" mirror SB3's own tests (``tests/test_custom_policy.py``, ``tests/test_train_eval_mode.py``)
with OLPOMDP where they test A2C/PPO; the cases that need a value function, a rollout buffer or
``collect_rollouts`` (``test_a2c_ppo_collect_rollouts_with_batch_norm``) have no counterpart here.
"""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.preprocessing import get_flattened_obs_dim
from stable_baselines3.common.sb2_compat.rmsprop_tf_like import RMSpropTFLike
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from sb3_olpomdp import OLPOMDP
from sb3_olpomdp.optimizer_step import OptimizerStep
from sb3_olpomdp.score_function import AutogradScore, ClosedFormScore
from sb3_olpomdp.step_rules import make_step_rule

EPS32 = float(np.finfo(np.float32).eps)


def theta_of(model: OLPOMDP) -> np.ndarray:
    return th.cat([p.detach().reshape(-1) for p in model.policy.parameters()]).numpy().copy()


def hidden_sizes(model: OLPOMDP) -> list[int]:
    return [m.out_features for m in model.policy.mlp_extractor if isinstance(m, nn.Linear)]


# --- net_arch ---------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "net_arch, pi, warns",
    [
        ([], [], 0),
        ([4], [4], 0),
        ([4, 4], [4, 4], 0),
        (dict(vf=[16], pi=[8]), [8], 1),
        (dict(vf=[8, 4], pi=[8]), [8], 1),
        (dict(vf=[8], pi=[8, 4]), [8, 4], 1),
        (dict(pi=[8]), [8], 0),
        ([dict(vf=[8])], [], 2),  # SB3's pre-1.8 form: its deprecation warning, and ours for vf
        ([dict(vf=[8], pi=[4])], [4], 2),
    ],
)
def test_flexible_mlp(net_arch, pi, warns):
    """SB3: test_custom_policy.py::test_flexible_mlp. The policy network is ``pi``; a ``vf`` part warns once."""
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        model = OLPOMDP("MlpPolicy", "CartPole-v1", policy_kwargs=dict(net_arch=net_arch)).learn(128)
    ours = [w for w in seen if issubclass(w.category, UserWarning)]
    assert len(ours) == warns, [str(w.message) for w in ours]
    assert sum("no value function" in str(w.message) for w in ours) == (1 if warns else 0)
    assert hidden_sizes(model) == pi
    assert model.options.net_arch == tuple(pi)


@pytest.mark.parametrize(
    "net_arch, match",
    [
        (dict(qf=[8], pi=[8, 4]), r"keys must be 'pi' and 'vf'.*\['qf'\]"),  # SAC/TD3's form
        ([-1], r"\[-1\] is not a list of whole numbers > 0"),
        (dict(pi=[8], vf=[0]), r"\[0\] is not a list of whole numbers > 0"),
        ("64", r"'64' is not a list"),
        ([4.5], r"\[4\.5\] is not a list"),
        ([dict(pi=[4]), dict(pi=[8])], r"holds one dict"),
    ],
)
def test_net_arch_that_a2c_ppo_refuse_is_refused_naming_it(net_arch, match):
    """A2C/PPO's MlpExtractor refuses these (nn.Linear's errors) or, for ``qf``, silently builds nothing from it."""
    with pytest.raises(ValueError, match=r"net_arch=.* is not allowed: .*" + match):
        OLPOMDP("MlpPolicy", "CartPole-v1", policy_kwargs=dict(net_arch=net_arch))


def test_the_fused_engine_takes_the_same_net_arch_forms():
    pytest.importorskip("numba")
    from sb3_olpomdp.fused import FusedOLPOMDP

    paper = FusedOLPOMDP(net_arch=[3])
    assert FusedOLPOMDP(net_arch=dict(pi=[3])).net.n_params == paper.net.n_params == 31
    with pytest.warns(UserWarning, match="no value function") as seen:
        engine = FusedOLPOMDP(net_arch=dict(pi=[3], vf=[64, 64]))
    assert sum("no value function" in str(w.message) for w in seen) == 1 and engine.net_arch == [3]
    np.testing.assert_array_equal(engine.theta, paper.theta)
    with pytest.raises(ValueError, match="keys must be 'pi' and 'vf'"):
        FusedOLPOMDP(net_arch=dict(qf=[3]))
    model = OLPOMDP("MlpPolicy", "CartPole-v1", policy_kwargs=dict(net_arch=dict(pi=[3], vf=[3])))
    assert model.options.net_arch == (3,)  # what FusedOLPOMDP.from_options takes


# --- optimizer_class / optimizer_kwargs -------------------------------------------------------------------------


@pytest.mark.parametrize("optimizer_kwargs", [None, dict(weight_decay=0.0)])
def test_custom_optimizer(optimizer_kwargs):
    """SB3: test_custom_policy.py::test_custom_optimizer (A2C, PPO)."""
    policy_kwargs = dict(optimizer_class=th.optim.AdamW, optimizer_kwargs=optimizer_kwargs, net_arch=[16])
    model = OLPOMDP("MlpPolicy", "Pendulum-v1", policy_kwargs=policy_kwargs, seed=0)
    before = theta_of(model)
    model.learn(256)
    assert isinstance(model.policy.optimizer, th.optim.AdamW) and model._step_rule is None
    assert np.all(np.isfinite(theta_of(model))) and not np.array_equal(theta_of(model), before)


def test_tf_like_rmsprop_optimizer():
    """SB3: test_custom_policy.py::test_tf_like_rmsprop_optimizer (A2C)."""
    model = OLPOMDP("MlpPolicy", "Pendulum-v1", policy_kwargs=dict(optimizer_class=RMSpropTFLike, net_arch=[16]))
    before = theta_of(model)
    model.learn(256)
    assert np.all(np.isfinite(theta_of(model))) and not np.array_equal(theta_of(model), before)


def test_not_given_is_the_papers_plain_step():
    """SB3's policies default to Adam; OLPOMDP's default is Table 1 line 8, and no torch optimizer is built."""
    model = OLPOMDP("MlpPolicy", "CartPole-v1")
    assert model.policy.optimizer is None and model.policy.optimizer_class is None
    assert model._step_rule.name == "sgd" and model.step_rule == "sgd"
    assert "policy.optimizer" not in model._get_torch_save_params()[0]


class _Record(BaseCallback):
    """The ascent direction ``g_t = r_t z_{t+1}`` (one env) and ``alpha_t`` of every step, as ``_run`` computed them."""

    def __init__(self) -> None:
        super().__init__()
        self.directions: list[np.ndarray] = []
        self.alphas: list[float] = []

    def _on_step(self) -> bool:
        signal = self.locals["rewards"].astype(np.float32)
        self.directions.append(np.multiply(self.model.traces[0], signal[0]))
        self.alphas.append(self.model._last_alpha)
        return True


def _real_directions(n_steps: int) -> tuple[np.ndarray, list[np.ndarray]]:
    """theta_0 and the ascent directions of a real CartPole run of Table 1 (alpha 1e-2, beta 0.9)."""
    model = OLPOMDP("MlpPolicy", "CartPole-v1", learning_rate=1e-2, beta=0.9, policy_kwargs=dict(net_arch=[8]), seed=0)
    theta0, record = theta_of(model), _Record()
    model.learn(n_steps, callback=record)
    return theta0, record.directions


def _torch_run(optimizer_class, kwargs, theta0, directions, alpha) -> np.ndarray:
    """theta after ``directions``, each taken by ``optimizer_class`` through :class:`OptimizerStep`."""
    model = OLPOMDP("MlpPolicy", "CartPole-v1", policy_kwargs=dict(net_arch=[8]), seed=0)
    flat = model.policy.flatten_parameters()
    flat.copy_(th.from_numpy(theta0))
    params = list(model.policy.parameters())
    step = OptimizerStep(optimizer_class(params, lr=alpha, **kwargs), params, flat)
    for g in directions:
        assert step(g, alpha)
    return flat.numpy().copy()


def _builtin_run(name, kwargs, theta0, directions, alpha) -> tuple[np.ndarray, np.ndarray]:
    """theta after ``directions`` taken by the built-in rule, and sum_t |theta_t| (per parameter) on the way."""
    rule, theta, size = make_step_rule(name, theta0.size, kwargs), theta0.copy(), np.zeros(theta0.size)
    for g in directions:
        delta = rule.delta(g, alpha)
        rule.commit()
        theta += delta
        size += np.abs(theta)
    return theta, size


#: How much a rounding error of one step's arithmetic can grow in the step (in units of eps32 * alpha):
#: SGD's step alpha*g is one product; Adam's m/sqrt(v) carries m's error (c = 8 roundings, decaying as beta1^k)
#: over sqrt(v) >= sqrt(1 - beta2) |g| (decaying as beta2^(k/2)), a geometric sum
#: c / (sqrt(1 - beta2) (1 - beta1 / sqrt(beta2))); RMSprop's g/sqrt(v), |.| <= 1/sqrt(1 - rho), carries v's
#: relative error c / (1 - rho) halved by the root, plus its own c roundings.
_KAPPA = {
    "sgd": None,  # bounded by |delta| itself: eps |alpha g| per step
    "adam": 8 / (np.sqrt(1 - 0.999) * (1 - 0.9 / np.sqrt(0.999))),
    "rmsprop": 4 * (1 / (2 * (1 - 0.99)) + 1) / np.sqrt(1 - 0.99),
}


@pytest.mark.parametrize(
    "name, rule_kwargs, optimizer_class, optimizer_kwargs, alpha",
    [
        ("sgd", {}, th.optim.SGD, {}, 1e-2),
        ("adam", dict(beta1=0.9, beta2=0.999, eps=1e-8), th.optim.Adam, dict(betas=(0.9, 0.999), eps=1e-8), 1e-3),
        ("rmsprop", dict(rho=0.99, eps=1e-8), th.optim.RMSprop, dict(alpha=0.99, eps=1e-8), 1e-3),
    ],
)
def test_torch_optimizer_equals_the_builtin_rule_within_float32_rounding(
    name, rule_kwargs, optimizer_class, optimizer_kwargs, alpha
):
    """3,000 real ascent directions (a CartPole run) taken by ``th.optim.X`` (handed ``-g``) and by the built-in
    rule from the same theta_0: they agree within the float32 rounding the two orders of operations can make,
    eps32 * sum_t (|theta_t| + kappa alpha) per parameter (every step rounds theta once in each; the step's own
    error is at most kappa eps32 alpha, see :data:`_KAPPA`). The other built-in rules differ far beyond it."""
    theta0, directions = _real_directions(3000)
    ours = _torch_run(optimizer_class, optimizer_kwargs, theta0, directions, alpha)
    builtin, size = _builtin_run(name, rule_kwargs, theta0, directions, alpha)
    if _KAPPA[name] is None:
        steps = alpha * np.sum([np.abs(g) for g in directions], axis=0)
    else:
        steps = _KAPPA[name] * alpha * len(directions)
    tolerance = EPS32 * (size + steps)
    assert np.all(np.abs(ours - builtin) <= tolerance), float(np.max(np.abs(ours - builtin) / tolerance))
    assert np.max(np.abs(builtin - theta0)) > 100 * np.max(tolerance)  # theta moved: the test means something
    for other in {"sgd", "adam", "rmsprop"} - {name}:  # and can tell the rules apart
        theirs, _ = _builtin_run(other, {}, theta0, directions, alpha)
        assert np.max(np.abs(ours - theirs)) > 10 * np.max(tolerance), other


@pytest.mark.parametrize("optimizer_class", [th.optim.Adam, th.optim.Adagrad])
def test_learn_hands_the_optimizer_minus_the_ascent_direction_at_the_scheduled_lr(optimizer_class):
    """What ``learn`` does with ``optimizer_class`` is exactly :class:`OptimizerStep` on the run's own ascent
    directions with the schedule's ``lr`` at each step, replayed on a fresh optimizer: bit for bit."""
    policy_kwargs = dict(net_arch=[8], optimizer_class=optimizer_class)
    model = OLPOMDP(
        "MlpPolicy", "CartPole-v1", learning_rate=lambda p: 1e-2 * p, beta=0.9, policy_kwargs=policy_kwargs, seed=1
    )
    theta0, record = theta_of(model), _Record()
    model.learn(500, callback=record)
    assert len(set(record.alphas)) > 100  # the schedule moved
    replay = OLPOMDP("MlpPolicy", "CartPole-v1", policy_kwargs=policy_kwargs, seed=1)
    flat = replay.policy.flatten_parameters()
    np.testing.assert_array_equal(flat.numpy(), theta0)
    params = list(replay.policy.parameters())
    step = OptimizerStep(replay.policy.make_optimizer(1e-2), params, flat)
    for g, alpha in zip(record.directions, record.alphas):
        assert step(g, alpha)
    np.testing.assert_array_equal(flat.numpy(), theta_of(model))


@pytest.mark.parametrize(
    "policy_kwargs",
    [dict(optimizer_class=th.optim.Adam), dict(optimizer_class=th.optim.Adagrad, optimizer_kwargs=dict(lr_decay=1e-3))],
)
def test_saved_and_loaded_optimizer_continues_bit_identically(policy_kwargs, tmp_path):
    """As SB3 saves A2C/PPO's ``policy.optimizer``: a loaded model goes on exactly as one that did not stop."""

    def make():
        env = make_vec_env("CartPole-v1", n_envs=2, seed=5)
        kwargs = dict(net_arch=[8], **policy_kwargs)
        return OLPOMDP("MlpPolicy", env, learning_rate=1e-2, beta=0.9, policy_kwargs=kwargs, seed=2)

    went_on, stopped = make().learn(600), make().learn(600)
    stopped.save(tmp_path / "m.zip")
    loaded = OLPOMDP.load(tmp_path / "m.zip", env=stopped.env, force_reset=False)
    assert type(loaded.policy.optimizer) is policy_kwargs["optimizer_class"]
    went_on.learn(600, reset_num_timesteps=False)
    loaded.learn(600, reset_num_timesteps=False)
    np.testing.assert_array_equal(theta_of(loaded), theta_of(went_on))
    ours, theirs = loaded.policy.optimizer.state_dict()["state"], went_on.policy.optimizer.state_dict()["state"]
    assert ours.keys() == theirs.keys()
    for index, state in theirs.items():
        for key, value in state.items():
            np.testing.assert_array_equal(th.as_tensor(ours[index][key]).numpy(), th.as_tensor(value).numpy())


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (
            dict(step_rule="adam", policy_kwargs=dict(optimizer_class=th.optim.Adam)),
            r"step_rule='adam' .* and policy_kwargs optimizer_class=Adam are not allowed together",
        ),
        (dict(step_rule="sgd", policy_kwargs=dict(optimizer_class=th.optim.SGD)), r"step_rule='sgd' .* together"),
        (dict(step_rule_kwargs=dict(eps=1e-5), policy_kwargs=dict(optimizer_class=th.optim.Adam)), r"together"),
        (dict(policy_kwargs=dict(optimizer_kwargs=dict(eps=1e-5))), r"optimizer_kwargs=.* without optimizer_class"),
        (dict(policy_kwargs=dict(optimizer_class="Adam")), r"optimizer_class='Adam' is not allowed: .*Optimizer"),
        (dict(policy_kwargs=dict(optimizer_class=th.optim.LBFGS)), r"LBFGS is not allowed: it needs a closure"),
        (dict(policy_kwargs=dict(optimizer_class=th.optim.Adam, optimizer_kwargs=dict(lr=1e-3))), r"'lr' is set by"),
        (
            dict(policy_kwargs=dict(optimizer_class=th.optim.Adam, optimizer_kwargs=dict(maximize=True))),
            r"maximize=True would descend",
        ),
        (
            dict(policy_kwargs=dict(optimizer_class=th.optim.Adam, optimizer_kwargs=dict(momentum=0.9))),
            r"do not fit optimizer_class=Adam: .*momentum",
        ),
        (
            dict(policy_kwargs=dict(optimizer_class=th.optim.Adam, optimizer_kwargs=dict(eps=-1.0))),
            r"do not fit optimizer_class=Adam: .*epsilon",
        ),
    ],
)
def test_bad_optimizer_arguments_are_one_value_error(kwargs, match):
    with pytest.raises(ValueError, match=match) as err:
        OLPOMDP("MlpPolicy", "CartPole-v1", **kwargs)
    assert "\n" not in str(err.value)


def test_an_optimizer_model_has_no_fused_options():
    model = OLPOMDP("MlpPolicy", "CartPole-v1", policy_kwargs=dict(optimizer_class=th.optim.Adam))
    with pytest.raises(ValueError, match="taken by Adam .* 'sgd', 'adam' and 'rmsprop'"):
        model.options  # noqa: B018


# --- train and eval modes ---------------------------------------------------------------------------------------


class FlattenBatchNormDropoutExtractor(BaseFeaturesExtractor):
    """SB3's test extractor (test_train_eval_mode.py): flatten, batch norm, dropout."""

    def __init__(self, observation_space: gym.Space):
        super().__init__(observation_space, get_flattened_obs_dim(observation_space))
        self.flatten = nn.Flatten()
        self.batch_norm = nn.BatchNorm1d(self._features_dim)
        self.dropout = nn.Dropout(0.5)

    def forward(self, observations: th.Tensor) -> th.Tensor:
        return self.dropout(self.batch_norm(self.flatten(observations)))


BN_DROPOUT = dict(net_arch=[16, 16], features_extractor_class=FlattenBatchNormDropoutExtractor)


def batch_norm_stats(model: OLPOMDP) -> tuple[th.Tensor, th.Tensor]:
    batch_norm = model.policy.features_extractor.batch_norm
    return batch_norm.bias.detach().clone(), batch_norm.running_mean.clone()


@pytest.mark.parametrize("env_id", ["Pendulum-v1", "CartPole-v1"])
def test_train_with_batch_norm(env_id):
    """SB3: test_train_eval_mode.py::test_a2c_ppo_train_with_batch_norm, on 2 envs: A2C/PPO normalise over a
    rollout's minibatch; OLPOMDP's batch is one step of every env, and one env gives one value per channel."""
    model = OLPOMDP("MlpPolicy", make_vec_env(env_id, n_envs=2, seed=1), policy_kwargs=BN_DROPOUT, seed=1)
    bias_before, running_mean_before = batch_norm_stats(model)
    model.learn(total_timesteps=200)
    bias_after, running_mean_after = batch_norm_stats(model)
    assert type(model._score) is AutogradScore and not ClosedFormScore.supports(model.policy)
    assert ~th.isclose(bias_before, bias_after).all()
    assert ~th.isclose(running_mean_before, running_mean_after).all()


def test_batch_norm_on_one_env_is_a_clear_error_before_anything_changes():
    model = OLPOMDP("MlpPolicy", "CartPole-v1", policy_kwargs=BN_DROPOUT, seed=1)
    theta, (bias, running_mean) = theta_of(model), batch_norm_stats(model)
    with pytest.raises(ValueError, match=r"n_envs=1 a batch-norm layer sees one value per channel.*n_envs >= 2"):
        model.learn(200)
    np.testing.assert_array_equal(theta_of(model), theta)
    assert th.equal(batch_norm_stats(model)[0], bias) and th.equal(batch_norm_stats(model)[1], running_mean)


@pytest.mark.parametrize("env_id", ["Pendulum-v1", "CartPole-v1"])
def test_predict_with_dropout_batch_norm(env_id):
    """SB3: test_train_eval_mode.py::test_predict_with_dropout_batch_norm (A2C, PPO): eval mode in predict."""
    model = OLPOMDP("MlpPolicy", env_id, policy_kwargs=BN_DROPOUT, seed=1, verbose=1)
    stats_before = batch_norm_stats(model)
    env = model.get_env()
    observation = env.reset()
    first_prediction, _ = model.predict(observation, deterministic=True)
    for _ in range(5):
        prediction, _ = model.predict(observation, deterministic=True)
        np.testing.assert_allclose(first_prediction, prediction)
    for before, after in zip(stats_before, batch_norm_stats(model)):
        assert th.isclose(before, after).all()


class _Modes(BaseCallback):
    def __init__(self) -> None:
        super().__init__()
        self.modes: set[bool] = set()

    def _on_step(self) -> bool:
        self.modes.update(module.training for module in self.model.policy.modules())
        return True


def test_learn_is_in_train_mode_and_predict_after_it_in_eval_mode():
    model = OLPOMDP("MlpPolicy", make_vec_env("CartPole-v1", n_envs=2, seed=0), policy_kwargs=BN_DROPOUT, seed=0)
    modes = _Modes()
    model.learn(100, callback=modes)
    assert modes.modes == {True}
    observation = model.get_env().reset()
    predictions = [model.predict(observation, deterministic=True)[0] for _ in range(5)]
    assert not any(module.training for module in model.policy.modules())
    assert all(np.array_equal(p, predictions[0]) for p in predictions)


def test_dropout_is_active_for_the_sampled_action_and_its_score():
    """In train mode the action is drawn from the dropped-out network and the score is grad log mu of that draw
    through the same dropout mask: rebuilt here with the same torch seed (the mask) and autograd."""
    model = OLPOMDP("MlpPolicy", make_vec_env("CartPole-v1", n_envs=2, seed=0), policy_kwargs=BN_DROPOUT, seed=0)
    model.policy.set_training_mode(True)
    obs = model.get_env().reset()
    flat = model.policy.flatten_parameters()
    score = AutogradScore(model.policy, 2, np.random.default_rng(0))
    running = [b.clone() for b in model.policy.features_extractor.batch_norm.buffers()]
    th.manual_seed(7)
    actions, _ = score(obs)
    for buffer, before in zip(model.policy.features_extractor.batch_norm.buffers(), running):
        buffer.copy_(before)
    th.manual_seed(7)  # the same dropout mask
    dist = model.policy.get_distribution(model.policy.obs_to_tensor(obs)[0])
    log_prob = dist.log_prob(th.as_tensor(actions))
    for i in range(2):
        grads = th.autograd.grad(log_prob[i], list(model.policy.parameters()), retain_graph=True, allow_unused=True)
        expected = th.cat(
            [(g if g is not None else th.zeros_like(p)).reshape(-1) for g, p in zip(grads, model.policy.parameters())]
        )
        np.testing.assert_array_equal(score.grad[i], expected.numpy())
    probs = dist.distribution.probs.detach().clone()  # (the policy's one distribution object is reused)
    th.manual_seed(8)  # another mask: another distribution (dropout is on)
    other = model.policy.get_distribution(model.policy.obs_to_tensor(obs)[0])
    assert not th.equal(other.distribution.probs, probs)
    assert flat.numel() == score.n_params


class _PredictEveryStep(BaseCallback):
    """What EvalCallback does: ``model.predict`` inside ``learn`` (predict puts the policy in eval mode)."""

    def _on_step(self) -> bool:
        self.model.predict(self.locals["new_obs"], deterministic=True)
        return True


@pytest.mark.parametrize("callback", [None, _PredictEveryStep])
def test_every_learning_step_is_in_train_mode_even_after_a_callback_predicts(callback):
    """Batch norm counts its train-mode forward passes: one per step of learn (the score), none for predict."""
    model = OLPOMDP("MlpPolicy", make_vec_env("CartPole-v1", n_envs=2, seed=0), policy_kwargs=BN_DROPOUT, seed=0)
    model.learn(200, callback=callback() if callback else None)
    assert int(model.policy.features_extractor.batch_norm.num_batches_tracked) == 100
