"""OLPOMDP's update equals Table 1 (autograd gradient of log mu, same actions and rewards) to 1e-6.

With all-negative rewards the update has positive feedback (it lowers the probability of taken actions,
which raises that of the others), so float32 rounding differences grow exponentially with
alpha * steps; step sizes and lengths are chosen so that exact arithmetic, not rounding, is what is tested
(a wrong term shows up at the first step, as a difference of order alpha).
"""

import copy

import numpy as np
import pytest
import torch as th
import uris_auv  # noqa: F401  (registers the URIS ids)
from olpomdp_reference import RecordSteps, table1
from stable_baselines3.common.env_util import make_vec_env
from torch import nn

from sb3_olpomdp import OLPOMDP
from sb3_olpomdp.score_function import AutogradScore, ClosedFormScore, make_score_function

PAPER_NET = dict(net_arch=[3])


def run_and_compare(
    env_id, n_envs, policy_kwargs, steps=200, alpha=1e-3, beta=0.9, trace_reset=False, seed=1, **variant
):
    env = make_vec_env(env_id, n_envs=n_envs, seed=seed)
    model = OLPOMDP(
        "MlpPolicy",
        env,
        learning_rate=alpha,
        beta=beta,
        trace_reset=trace_reset,
        policy_kwargs=policy_kwargs,
        seed=seed,
        **variant,
    )
    initial = copy.deepcopy(model.policy)
    record = RecordSteps()
    model.learn(steps * n_envs, callback=record)
    assert len(record.steps) == steps
    reference_variant = dict(variant)
    if "step_rule" in reference_variant:
        reference_variant["optimizer"] = reference_variant.pop("step_rule")
    expected, expected_z = table1(initial, record.steps, alpha, beta, trace_reset=trace_reset, **reference_variant)
    got = [p.detach().double() for p in model.policy.parameters()]
    moved = max(float((g - p0.detach().double()).abs().max()) for g, p0 in zip(got, initial.parameters()))
    assert moved > 1e-3, "the parameters did not move: the comparison would be vacuous"
    for (name, _), g, e in zip(model.policy.named_parameters(), got, expected):
        np.testing.assert_allclose(g.numpy(), e.numpy(), atol=1e-6, rtol=0, err_msg=name)
    np.testing.assert_allclose(model.traces, expected_z, atol=1e-5, rtol=1e-6)
    return model, record


@pytest.mark.parametrize("n_envs", [1, 3])
def test_softmax_update_matches_table1(n_envs):
    model, _ = run_and_compare("URIS/TargetFollowingFixed-v0", n_envs, PAPER_NET)
    assert isinstance(model._score, ClosedFormScore)


def test_trace_reset_matches_table1_with_reset():
    # short episodes so that resets happen inside the compared window
    run_and_compare("CartPole-v1", 2, PAPER_NET, steps=150, alpha=1e-3, beta=0.95, trace_reset=True)


@pytest.mark.parametrize("activation", [nn.ReLU, nn.ELU, nn.LeakyReLU, nn.Sigmoid, nn.SiLU])
def test_closed_form_for_other_activations(activation):
    run_and_compare("CartPole-v1", 2, dict(net_arch=[8, 5], activation_fn=activation), steps=100)


@pytest.mark.parametrize("n_envs", [1, 3])
def test_gaussian_update_matches_table1(n_envs):
    model, record = run_and_compare(
        "URIS/TargetFollowingContinuous-v0", n_envs, dict(net_arch=[4]), steps=100 // n_envs, alpha=1e-3, beta=0.9
    )
    assert model.policy.is_gaussian
    assert record.steps[0][1].dtype == np.float32


def test_linear_policy_no_hidden_layer():
    run_and_compare("CartPole-v1", 1, dict(net_arch=[]), steps=100)


def test_closed_form_and_autograd_paths_agree():
    """Same seed, same draws: the closed-form score and the autograd fallback give the same learner."""
    runs = []
    for closed_form in (True, False):
        model = OLPOMDP(
            "MlpPolicy",
            "CartPole-v1",
            learning_rate=1e-2,
            beta=0.9,
            closed_form=closed_form,
            policy_kwargs=PAPER_NET,
            seed=3,
        )
        model.learn(300)
        runs.append(model)
    assert isinstance(runs[0]._score, ClosedFormScore)
    assert isinstance(runs[1]._score, AutogradScore)
    for a, b in zip(runs[0].policy.parameters(), runs[1].policy.parameters()):
        np.testing.assert_allclose(a.detach().numpy(), b.detach().numpy(), atol=1e-6)


def test_custom_activation_falls_back_to_autograd():
    class Square(nn.Module):
        def forward(self, x):
            return x * x

    model = OLPOMDP("MlpPolicy", "CartPole-v1", policy_kwargs=dict(net_arch=[4], activation_fn=Square), seed=0)
    theta = model.policy.flatten_parameters().numpy()
    score = make_score_function(model.policy, theta, 1, np.random.default_rng(0))
    assert isinstance(score, AutogradScore)
    run_and_compare("CartPole-v1", 2, dict(net_arch=[4], activation_fn=Square), steps=60, alpha=1e-3)


def test_score_is_grad_log_mu():
    """ClosedFormScore.grad row i is d log mu(a_i | y_i) / d theta, checked against autograd directly."""
    model = OLPOMDP("MlpPolicy", "URIS/TargetFollowing-v0", policy_kwargs=dict(net_arch=[5, 4]), seed=0)
    theta = model.policy.flatten_parameters().numpy()
    theta += np.random.default_rng(0).normal(0, 0.5, theta.shape).astype(np.float32)
    score = ClosedFormScore(model.policy, theta, 4, np.random.default_rng(1))
    obs = np.random.default_rng(2).normal(0, 3, (4, 4)).astype(np.float32)
    actions, _ = score(obs)
    for i in range(4):
        logp = model.policy.get_distribution(th.as_tensor(obs[i : i + 1])).log_prob(th.as_tensor(actions[i : i + 1]))
        grads = th.autograd.grad(logp.sum(), list(model.policy.parameters()))
        np.testing.assert_allclose(score.grad[i], th.cat([g.reshape(-1) for g in grads]).numpy(), atol=1e-6)


@pytest.mark.parametrize("baseline_rate", [None, 0.05])
def test_average_reward_baseline_matches_olgarb(baseline_rate):
    model, _ = run_and_compare(
        "URIS/TargetFollowing-v0", 3, PAPER_NET, steps=150, alpha=1e-2, baseline="average", baseline_rate=baseline_rate
    )
    assert model.baseline_value < 0


@pytest.mark.parametrize("rule", ["adam", "rmsprop"])
def test_adaptive_step_rules_match_torch_optim(rule):
    run_and_compare("CartPole-v1", 2, PAPER_NET, steps=120, alpha=1e-3, step_rule=rule)


URIS_SCALE = [1 / 20, 1 / np.pi, 1 / 3, 1 / 3]


@pytest.mark.parametrize(
    "env_id, steps", [("URIS/TargetFollowingFixed-v0", 200), ("URIS/TargetFollowingContinuous-v0", 50)]
)
def test_obs_scale_update_matches_table1(env_id, steps):
    """With a fixed input scale the score is taken at the scaled input y (the reference differentiates
    log mu through ``extract_features``, which applies the scale)."""
    model, _ = run_and_compare(env_id, 2, dict(net_arch=[3], obs_scale=URIS_SCALE), steps=steps)
    assert isinstance(model._score, ClosedFormScore)


def test_obs_scale_changes_the_policy_input():
    obs = th.as_tensor(np.array([[28.0, 1.0, -2.0, 0.5]], dtype=np.float32))
    plain = OLPOMDP("MlpPolicy", "URIS/TargetFollowingFixed-v0", policy_kwargs=dict(net_arch=[3]), seed=0).policy
    scaled = OLPOMDP(
        "MlpPolicy", "URIS/TargetFollowingFixed-v0", policy_kwargs=dict(net_arch=[3], obs_scale=URIS_SCALE), seed=0
    ).policy
    scaled.load_state_dict(plain.state_dict() | {"obs_scale_factors": scaled.obs_scale_factors})
    features = scaled.extract_features(obs)
    np.testing.assert_allclose(features.numpy(), obs.numpy() * np.float32(URIS_SCALE), rtol=1e-7)
    assert not th.allclose(plain.action_logits(obs), scaled.action_logits(obs))
    np.testing.assert_allclose(
        scaled.action_logits(obs).detach().numpy(), plain.action_logits(features).detach().numpy(), rtol=1e-6
    )
