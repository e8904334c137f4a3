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
from gymnasium import spaces
from olpomdp_reference import RecordSteps, table1
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.envs import BitFlippingEnv, IdentityEnv, IdentityEnvMultiBinary, IdentityEnvMultiDiscrete
from torch import nn

from sb3_olpomdp import OLPOMDP, OLPOMDPPolicy
from sb3_olpomdp.harness.zoo.dropin_envs import make_identity_image
from sb3_olpomdp.score_function import (
    KERNELS_ENV,
    AutogradScore,
    ClosedFormScore,
    CompiledScore,
    make_score_function,
)

#: The closed form's two implementations: compiled (numba, the default) and NumPy (the fallback without numba)
CLOSED_FORMS = {"numba": CompiledScore, "numpy": ClosedFormScore}


@pytest.fixture(params=list(CLOSED_FORMS))
def closed_form(request, monkeypatch):
    """Run the test with each implementation of the closed form; the score class it must get."""
    if request.param == "numba":
        pytest.importorskip("numba")
    monkeypatch.setenv(KERNELS_ENV, request.param)
    return CLOSED_FORMS[request.param]


def bit_flipping_images():
    """SB3's goal env with a Dict of channel-last images (SB3 transposes them; CombinedExtractor's CNNs)."""
    return BitFlippingEnv(n_bits=4, image_obs_space=True, channel_first=False)


PAPER_NET = dict(net_arch=[3])


def params_of(model):
    return th.cat([p.detach().reshape(-1) for p in model.policy.parameters()]).numpy()


def learn_and_record(
    env_id,
    n_envs,
    policy_kwargs,
    steps=200,
    alpha=1e-3,
    beta=0.9,
    trace_reset=False,
    seed=1,
    policy="MlpPolicy",
    score_class=None,
    **variant,
):
    """OLPOMDP trained for ``steps`` steps, its initial policy, what it saw, and the reference's options."""
    env = make_vec_env(env_id, n_envs=n_envs, seed=seed)
    model = OLPOMDP(
        policy,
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
    if score_class is not None:  # the implementation under test is the one that ran
        assert type(model._score) is score_class
    reference_variant = dict(variant, alpha=alpha, beta=beta, trace_reset=trace_reset)
    if "step_rule" in reference_variant:
        reference_variant["optimizer"] = reference_variant.pop("step_rule")
    return model, initial, record, reference_variant


def assert_moved(model, initial):
    pairs = zip(model.policy.parameters(), initial.parameters())
    moved = max(float((g.detach() - p0.detach()).abs().max()) for g, p0 in pairs)
    assert moved > 1e-3, "the parameters did not move: the comparison would be vacuous"


def run_and_compare(env_id, n_envs, policy_kwargs, **kwargs):
    model, initial, record, reference = learn_and_record(env_id, n_envs, policy_kwargs, **kwargs)
    expected, expected_z = table1(initial, record.steps, **reference)
    assert_moved(model, initial)
    got = [p.detach().double() for p in model.policy.parameters()]
    for (name, _), g, e in zip(model.policy.named_parameters(), got, expected):
        np.testing.assert_allclose(g.numpy(), e.numpy(), atol=1e-6, rtol=0, err_msg=name)
    np.testing.assert_allclose(model.traces, expected_z, atol=1e-5, rtol=1e-6)
    return model, record


@pytest.mark.parametrize("n_envs", [1, 3])
def test_softmax_update_matches_table1(n_envs, closed_form):
    model, _ = run_and_compare("URIS/TargetFollowingFixed-v0", n_envs, PAPER_NET, score_class=closed_form)
    assert isinstance(model._score, ClosedFormScore)


def test_trace_reset_matches_table1_with_reset(closed_form):
    # short episodes so that resets happen inside the compared window
    run_and_compare(
        "CartPole-v1", 2, PAPER_NET, steps=150, alpha=1e-3, beta=0.95, trace_reset=True, score_class=closed_form
    )


@pytest.mark.parametrize("activation", [nn.ReLU, nn.ELU, nn.LeakyReLU, nn.Sigmoid, nn.SiLU])
def test_closed_form_for_other_activations(activation, closed_form):
    net = dict(net_arch=[8, 5], activation_fn=activation)
    run_and_compare("CartPole-v1", 2, net, steps=100, score_class=closed_form)


@pytest.mark.parametrize("n_envs", [1, 3])
def test_gaussian_update_matches_table1(n_envs, closed_form):
    model, record = run_and_compare(
        "URIS/TargetFollowingContinuous-v0",
        n_envs,
        dict(net_arch=[4]),
        steps=100 // n_envs,
        alpha=1e-3,
        beta=0.9,
        score_class=closed_form,
    )
    assert model.policy.is_gaussian
    assert record.steps[0][1].dtype == np.float32


def test_linear_policy_no_hidden_layer(closed_form):
    run_and_compare("CartPole-v1", 1, dict(net_arch=[]), steps=100, score_class=closed_form)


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


ACTION_SPACES = {
    "Discrete": spaces.Discrete(4),
    "Box": spaces.Box(-1.0, 1.0, (3,), np.float32),
    "MultiDiscrete": spaces.MultiDiscrete([3, 2, 4]),
    "MultiBinary": spaces.MultiBinary(5),
}


@pytest.mark.parametrize("action_space", ACTION_SPACES.values(), ids=ACTION_SPACES.keys())
@pytest.mark.parametrize("implementation", list(CLOSED_FORMS))
def test_score_is_grad_log_mu(action_space, implementation):
    """The score's row i (``grad``) is d log mu(a_i | y_i) / d theta, checked against autograd directly, for the
    soft-max (eq. 4), the Gaussian, independent soft-maxes (MultiDiscrete) and Bernoullis (MultiBinary), in both
    implementations of the closed form; and its step() writes line 7, beta z + score."""
    th.manual_seed(0)  # the initial weights: the same case whichever tests ran before
    policy = OLPOMDPPolicy(spaces.Box(-10, 10, (4,), np.float32), action_space, net_arch=[5, 4])
    theta = policy.flatten_parameters().numpy()
    theta += np.random.default_rng(0).normal(0, 0.5, theta.shape).astype(np.float32)
    if implementation == "numba":
        kernels = pytest.importorskip("sb3_olpomdp.kernels")
        score = CompiledScore(policy, theta, 4, np.random.default_rng(1), kernels)
    else:
        score = ClosedFormScore(policy, theta, 4, np.random.default_rng(1))
    obs = np.random.default_rng(2).normal(0, 3, (4, 4)).astype(np.float32)
    actions, env_actions = score(obs)
    assert action_space.contains(env_actions[0].astype(action_space.dtype).reshape(action_space.shape))
    entropies = []
    for i in range(4):
        dist = policy.get_distribution(th.as_tensor(obs[i : i + 1]))
        logp = dist.log_prob(th.as_tensor(actions[i : i + 1]))
        grads = th.autograd.grad(logp.sum(), list(policy.parameters()))
        np.testing.assert_allclose(score.grad[i], th.cat([g.reshape(-1) for g in grads]).numpy(), rtol=1e-5, atol=1e-6)
        entropies.append(float(dist.entropy().sum().detach()))
    assert score.entropy_sum == pytest.approx(np.mean(entropies), rel=1e-5)  # train/entropy is SB3's entropy
    # line 7 from the same generator state: the same actions, and beta z + the same score
    traces = np.random.default_rng(3).normal(0, 1, score.grad.shape).astype(np.float32)
    grad, state = score.grad.copy(), score.rng.bit_generator.state
    score.rng.bit_generator.state = state
    again, _ = score(obs)
    score.rng.bit_generator.state = state
    next_traces = np.empty_like(traces)
    stepped, _ = score.step(obs, traces, np.float32(0.9), next_traces)
    np.testing.assert_array_equal(stepped, again)
    np.testing.assert_allclose(next_traces, np.float32(0.9) * traces + score.grad, rtol=1e-6, atol=1e-6)
    assert not np.array_equal(grad, 0)


@pytest.mark.parametrize(
    "make_env",
    [lambda: IdentityEnvMultiDiscrete(4), lambda: IdentityEnvMultiBinary(4), lambda: IdentityEnv(4)],
    ids=["MultiDiscrete", "MultiBinary", "Discrete-observations"],
)
@pytest.mark.parametrize("n_envs", [1, 3])
def test_identity_env_updates_match_table1(make_env, n_envs, closed_form):
    """SB3's identity envs: MultiDiscrete / MultiBinary actions, and Discrete, MultiDiscrete and MultiBinary
    observations (one-hot / float inputs as SB3's preprocess_obs makes them), in closed form."""
    model, record = run_and_compare(
        make_env, n_envs, dict(net_arch=[6]), steps=300 // n_envs, alpha=1e-2, score_class=closed_form
    )
    assert isinstance(model._score, ClosedFormScore)
    assert np.shape(record.steps[0][1]) == (n_envs, *model.action_space.shape)


def test_mlp_policy_on_images_divides_by_255_as_sb3(closed_form):
    """A uint8 image Box with MlpPolicy: the closed form normalises the pixels as SB3's preprocess_obs does."""
    model, _ = run_and_compare(
        make_identity_image, 2, dict(net_arch=[4]), steps=100, alpha=1e-2, score_class=closed_form
    )
    assert isinstance(model._score, ClosedFormScore) and model.policy.normalize_images


def test_cnn_policy_update_matches_table1():
    """CnnPolicy (NatureCNN; the env's channel-last images transposed by SB3): the autograd score is Table 1."""
    model, record = run_and_compare(make_identity_image, 2, None, steps=40, alpha=1e-3, policy="CnnPolicy")
    assert isinstance(model._score, AutogradScore)
    assert record.steps[0][0].shape == (2, 1, 36, 36)  # channel-first, as SB3's VecTransposeImage makes them


def test_multi_input_policy_update_matches_table1():
    """MultiInputPolicy (CombinedExtractor) on a Dict observation: the autograd score is Table 1."""
    model, _ = run_and_compare(
        bit_flipping_images, 2, dict(net_arch=[8]), steps=30, alpha=1e-3, policy="MultiInputPolicy"
    )
    assert isinstance(model._score, AutogradScore)


@pytest.mark.parametrize("make_env", [lambda: IdentityEnvMultiDiscrete(3), lambda: IdentityEnvMultiBinary(3)])
def test_closed_form_and_autograd_agree_on_multi_action_spaces(make_env):
    runs = []
    for closed_form in (True, False):
        env = make_vec_env(make_env, n_envs=2, seed=4)
        model = OLPOMDP("MlpPolicy", env, learning_rate=1e-2, beta=0.9, closed_form=closed_form, seed=4)
        model.learn(400)
        runs.append(params_of(model))
    np.testing.assert_allclose(runs[0], runs[1], atol=1e-6)


@pytest.mark.parametrize("baseline_rate", [None, 0.05])
def test_average_reward_baseline_matches_olgarb(baseline_rate, closed_form):
    model, _ = run_and_compare(
        "URIS/TargetFollowing-v0",
        3,
        PAPER_NET,
        steps=150,
        alpha=1e-2,
        baseline="average",
        baseline_rate=baseline_rate,
        score_class=closed_form,
    )
    assert model.baseline_value < 0


@pytest.mark.parametrize("rule", ["adam", "rmsprop"])
def test_adaptive_step_rules_match_torch_optim(rule, closed_form):
    """Adam and RMSprop divide by the root of a second moment, so their step is scale-free: a parameter whose
    ascent direction is small moves by about alpha whatever its size, and float32 rounding in that direction
    moves the step by as much, relative to alpha, as it moves the direction relative to itself. How far that
    carries over 120 steps depends on the trajectory and on the CPU's float32 kernels, not on a constant.

    So the tolerance is measured on this trajectory: the reference (``torch.optim`` on autograd's gradients)
    run in float32 and in float64 shows how far float32 rounding alone moves each parameter; OLPOMDP's float32
    parameters must lie within a few times that of the float64 reference. A wrong rule (a missing bias
    correction, a wrong moment decay) changes the first step by a fraction of its size (about alpha = 1e-3 for
    Adam, alpha / sqrt(1 - rho) = 1e-2 for RMSprop), far more than the tolerance, which must stay below alpha / 4.
    """
    model, initial, record, reference = learn_and_record(
        "CartPole-v1", 2, PAPER_NET, steps=120, step_rule=rule, score_class=closed_form
    )
    assert_moved(model, initial)
    exact, exact_z = table1(initial, record.steps, dtype=th.float64, **reference)
    rounded, rounded_z = table1(initial, record.steps, dtype=th.float32, **reference)
    rounding = max(float((r.double() - e).abs().max()) for r, e in zip(rounded, exact))
    tolerance = 4 * rounding + 1e-7  # 1e-7: about an ulp of the parameters themselves (|theta| < 1)
    assert tolerance < 2.5e-4, f"float32 rounding moved the reference by {rounding:.2e}: the test would be vacuous"
    for (name, p), e in zip(model.policy.named_parameters(), exact):
        np.testing.assert_allclose(p.detach().double().numpy(), e.numpy(), atol=tolerance, rtol=0, err_msg=name)
    trace_tolerance = 4 * float(np.abs(rounded_z - exact_z).max()) + 1e-5
    np.testing.assert_allclose(model.traces, exact_z, atol=trace_tolerance, rtol=0)


URIS_SCALE = [1 / 20, 1 / np.pi, 1 / 3, 1 / 3]


@pytest.mark.parametrize(
    "env_id, steps", [("URIS/TargetFollowingFixed-v0", 200), ("URIS/TargetFollowingContinuous-v0", 50)]
)
def test_obs_scale_update_matches_table1(env_id, steps, closed_form):
    """With a fixed input scale the score is taken at the scaled input y (the reference differentiates
    log mu through ``extract_features``, which applies the scale)."""
    net = dict(net_arch=[3], obs_scale=URIS_SCALE)
    model, _ = run_and_compare(env_id, 2, net, steps=steps, score_class=closed_form)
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
