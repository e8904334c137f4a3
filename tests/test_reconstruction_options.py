"""The options of the reconstruction study (issue 11): what the paper leaves open, each on every path.

* ``actions="combined"``: every action applies a surge and a yaw force (the env, the vector env, the fused
  engine, the pursuit controller);
* ``init="uniform", init_scale=s``: every weight and bias uniform in [-s, s] (``OLPOMDPPolicy`` and the engine);
* ``reproduce --coefficients / --eval-protocol / --actions / --init uniform``.
"""

from __future__ import annotations

import json
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
import uris_auv
from gymnasium import spaces
from test_fused_equivalence import ALPHA, BETA, SEED, _episode_starts, _Recorder, _sb3_uniforms
from uris_auv.controllers import PursuitController, evaluate
from uris_auv.dynamics import COMBINED_THRUSTS, SAMPLE_TIME, URISCoefficients, rk4_step
from uris_auv.target_following import URISTargetFollowingEnv

from sb3_olpomdp import OLPOMDP
from sb3_olpomdp.fused import FusedOLPOMDP, replay
from sb3_olpomdp.fused.engine import init_weights, net_layout
from sb3_olpomdp.policies import OLPOMDPPolicy, check_init

ENV_IDS = ["URIS/TargetFollowing-v0", "URIS/TargetFollowingFixed-v0", "URIS/TargetFollowingChase-v0"]


# ------------------------------------------------------------------------------------------------ the env
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_combined_actions_apply_both_forces(env_id):
    env = gym.make(env_id, actions="combined")
    env.reset(seed=3)
    coef = URISCoefficients().as_tuple()
    for a in (0, 1, 2, 3, 3, 0, 2, 1):
        before = tuple(env.unwrapped.state)
        env.step(a)
        expected = rk4_step(*before, *COMBINED_THRUSTS[a], SAMPLE_TIME, *coef)
        np.testing.assert_array_equal(env.unwrapped.state, expected)
    assert COMBINED_THRUSTS == ((1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0))


def test_single_is_the_default_and_differs_from_combined():
    states = {}
    for actions in ("single", "combined"):
        env = URISTargetFollowingEnv(protocol="fixed", actions=actions)
        env.reset(seed=0)
        for _ in range(5):
            env.step(0)
        states[actions] = env.state.copy()
    env = URISTargetFollowingEnv(protocol="fixed")
    env.reset(seed=0)
    for _ in range(5):
        env.step(0)
    np.testing.assert_array_equal(env.state, states["single"])
    assert states["combined"][4] != 0.0 and states["single"][4] == 0.0  # action 0 turns only when combined


def test_vector_env_matches_scalar_env_with_combined_actions():
    n = 3
    vec = uris_auv.URISTargetFollowingVectorEnv(num_envs=n, protocol="fixed", actions="combined")
    vec.reset(seed=11)
    scalars = [URISTargetFollowingEnv(protocol="fixed", actions="combined") for _ in range(n)]
    for i, env in enumerate(scalars):
        env.reset(seed=11 + i)
    rng = np.random.default_rng(0)
    for _ in range(20):
        a = rng.integers(0, 4, n)
        obs, rew, *_ = vec.step(a)
        for i, env in enumerate(scalars):
            o, r, *_ = env.step(int(a[i]))
            np.testing.assert_array_equal(obs[i], o)
            assert rew[i] == r


@pytest.mark.parametrize("bad", ["both", "", None, 2])
def test_bad_action_set_is_named(bad):
    with pytest.raises(ValueError, match=r"actions=.* is not allowed: choose one of \['single', 'combined'\]"):
        URISTargetFollowingEnv(actions=bad)
    with pytest.raises(ValueError, match="is not allowed"):
        uris_auv.URISTargetFollowingVectorEnv(num_envs=2, actions=bad)


def test_combined_with_continuous_is_refused():
    with pytest.raises(ValueError, match="with continuous=True the action is the thrust"):
        gym.make("URIS/TargetFollowingContinuous-v0", actions="combined")


@pytest.mark.parametrize("protocol, expected", [("fixed", -106.065), ("random", -78.91)])
def test_combined_pursuit_controller_score(protocol, expected):
    """The reference controller for the combined action set scores about as the single-force one (-110 / -82)."""
    returns = evaluate(
        "URIS/TargetFollowing-v0", PursuitController(actions="combined"), 200, 0, protocol=protocol, actions="combined"
    )
    assert returns.mean() == pytest.approx(expected, abs=1e-9)
    # the single-force controller on the combined env is not a controller of it
    wrong = evaluate("URIS/TargetFollowing-v0", PursuitController(), 50, 0, protocol=protocol, actions="combined")
    assert wrong.mean() < returns.mean() - 50


# ------------------------------------------------------------------------------------------- fused engine
def test_fused_combined_actions_equal_sb3_path_and_env():
    """From the same weights and draws, the engine with actions="combined" gives the SB3 path's parameters (1e-6),
    actions and rewards, and the env's states (1e-12)."""
    env_id, kw = "URIS/TargetFollowingFixed-v0", {"actions": "combined"}
    policy_kwargs = {
        "net_arch": [3],
        "init": "uniform",
        "init_scale": 1.0,
        "obs_scale": [1 / 20, 1 / np.pi, 1 / 3, 1 / 3],
    }
    model = OLPOMDP(
        "MlpPolicy", gym.make(env_id, **kw), learning_rate=ALPHA, beta=BETA, policy_kwargs=policy_kwargs, seed=SEED
    )
    theta0 = model.policy.flatten_parameters().numpy().copy()
    rec = _Recorder()
    model.learn(1200, callback=rec)
    theta_k = np.concatenate([p.detach().numpy().reshape(-1) for p in model.policy.parameters()])
    starts = np.array(_episode_starts_kw(env_id, kw, 3))
    fused = replay(
        theta0,
        _sb3_uniforms(1200),
        starts,
        ALPHA,
        BETA,
        net_arch=[3],
        actions="combined",
        obs_scale=policy_kwargs["obs_scale"],
    )
    assert len(set(rec.actions)) == 4
    np.testing.assert_array_equal(fused["actions"], np.array(rec.actions))
    np.testing.assert_array_equal(fused["rewards"], np.array(rec.rewards))
    np.testing.assert_allclose(fused["states"], np.array(rec.states), rtol=0, atol=1e-12)
    np.testing.assert_allclose(fused["theta"], theta_k, rtol=0, atol=1e-6)
    single = replay(
        theta0, _sb3_uniforms(1200), starts, ALPHA, BETA, net_arch=[3], obs_scale=policy_kwargs["obs_scale"]
    )
    assert np.abs(single["states"] - fused["states"]).max() > 1.0, "the action set must change the states"


def _episode_starts_kw(env_id: str, kw: dict, n: int) -> list:
    env = gym.make(env_id, **kw)
    out = []
    for i in range(n):
        _, info = env.reset(seed=SEED if i == 0 else None)
        out.append([info[k] for k in ("x", "y", "psi", "v_x", "v_psi", "target_x", "target_y")])
    assert np.allclose(out, _episode_starts(env_id, SEED, n))  # the action set does not change the starts
    return out


def test_fused_training_with_combined_actions_matches_evaluate_protocol():
    """train_blocks and train_runs (the two layouts) agree with the combined action set too."""
    kw = dict(n_runs=20, learning_rate=1e-4, actions="combined", init="uniform", init_scale=2.0, seed=4)
    blocks, loops = FusedOLPOMDP(**kw), FusedOLPOMDP(**kw, block=1)
    np.testing.assert_array_equal(blocks.learn_episodes(3), loops.learn_episodes(3))
    np.testing.assert_array_equal(blocks.theta, loops.theta)
    other = FusedOLPOMDP(**(kw | {"actions": "single"}))
    other.learn_episodes(3)
    assert not np.array_equal(other.state, blocks.state)


# ----------------------------------------------------------------------------------------- initial weights
@pytest.mark.parametrize("scale", [0.5, 4.0])
def test_uniform_init_same_law_on_both_paths(scale):
    """init="uniform": every weight and bias in [-s, s] with variance s^2/3, on the SB3 policy and the engine."""
    import torch as th

    net = net_layout([3])
    engine = FusedOLPOMDP(n_runs=300, init="uniform", init_scale=scale, seed=1).theta
    obs_space, act_space = spaces.Box(-np.inf, np.inf, (4,), np.float32), spaces.Discrete(4)
    torch_theta = []
    for i in range(100):
        th.manual_seed(i)
        policy = OLPOMDPPolicy(obs_space, act_space, net_arch=[3], init="uniform", init_scale=scale)
        torch_theta.append(policy.flatten_parameters().numpy())
    torch_theta = np.stack(torch_theta)
    for theta, rel in ((engine, 0.05), (torch_theta, 0.08)):
        assert theta.shape[1] == net.n_params
        assert np.abs(theta).max() <= scale and np.abs(theta).max() > 0.99 * scale
        for w_off, b_off, _, n_out in net.layout:  # weights and biases alike
            for part in (theta[:, w_off:b_off], theta[:, b_off : b_off + n_out]):
                assert part.var() == pytest.approx(scale**2 / 3, rel=4 * rel)
        assert theta.var() == pytest.approx(scale**2 / 3, rel=rel)
    np.testing.assert_array_equal(
        engine[3], init_weights(net, np.random.default_rng(np.random.SeedSequence(1).spawn(300)[3]), "uniform", scale)
    )


def test_uniform_init_save_load_round_trip(tmp_path):
    model = OLPOMDP(
        "MlpPolicy",
        "URIS/TargetFollowingFixed-v0",
        policy_kwargs=dict(net_arch=[3], init="uniform", init_scale=2.0),
        seed=0,
    )
    theta = model.policy.flatten_parameters().numpy().copy()
    assert np.abs(theta).max() > 1.0  # not SB3's orthogonal 0.01-gain output layer
    model.save(tmp_path / "m.zip")
    loaded = OLPOMDP.load(tmp_path / "m.zip")
    assert (loaded.policy.init, loaded.policy.init_scale) == ("uniform", 2.0)
    np.testing.assert_array_equal(loaded.policy.flatten_parameters().numpy(), theta)


@pytest.mark.parametrize(
    "init, scale, match",
    [
        ("uniform", None, r"init_scale=None is not allowed: init='uniform' needs a finite number > 0"),
        ("uniform", -1.0, r"init_scale=-1.0 is not allowed"),
        ("uniform", float("inf"), r"init_scale=inf is not allowed"),
        ("ortho", 1.0, r"init_scale=1.0 is only used with init='uniform'"),
        ("xavier", None, r"init='xavier' is not allowed: choose one of \['ortho', 'default', 'uniform'\]"),
    ],
)
def test_bad_init_is_named(init, scale, match):
    with pytest.raises(ValueError, match=match):
        check_init(init, scale)
    with pytest.raises(ValueError, match=match):
        FusedOLPOMDP(n_runs=1, init=init, init_scale=scale)
    with pytest.raises(ValueError, match=match):
        OLPOMDPPolicy(
            spaces.Box(-1, 1, (4,), np.float32), spaces.Discrete(4), net_arch=[3], init=init, init_scale=scale
        )


# ------------------------------------------------------------------------------------------- reproduce
def _reproduce(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sb3_olpomdp.cli", "reproduce", *args], capture_output=True, text=True)


def test_reproduce_eval_protocol_points_are_fixed_corner_evaluations(tmp_path):
    """--protocol random --eval-protocol fixed: one point per --eval-every training episodes, the mean of --bin
    fixed-corner episodes of the policy at that moment (the engine trained alike, evaluated alike)."""
    from sb3_olpomdp.fused.engine import evaluate

    out = tmp_path / "r"
    coefs = {"gamma_x": 6.0, "gamma_psi": 5.2}
    args = [
        "--alpha",
        "1e-4",
        "--beta",
        "0.999",
        "--runs",
        "3",
        "--episodes",
        "40",
        "--bin",
        "10",
        "--eval-every",
        "20",
        "--protocol",
        "random",
        "--eval-protocol",
        "fixed",
        "--actions",
        "combined",
        "--init",
        "uniform",
        "--init-scale",
        "2",
        "--coefficients",
        json.dumps(coefs),
        "--out",
        str(out),
        "--no-progress",
        "--no-figures",
    ]
    done = _reproduce(*args)
    assert done.returncode == 0, done.stderr
    with np.load(out / "settings" / "a0.0001_b0.999.npz") as d:
        meta, binned = json.loads(str(d["meta"])), d["binned"]
    assert binned.shape == (3, 2)
    assert {k: meta[k] for k in ("eval_protocol", "eval_every", "actions", "init", "init_scale", "coefficients")} == {
        "eval_protocol": "fixed",
        "eval_every": 20,
        "actions": "combined",
        "init": "uniform",
        "init_scale": 2.0,
        "coefficients": coefs,
    }
    engine = FusedOLPOMDP(
        n_runs=3,
        learning_rate=1e-4,
        protocol="random",
        actions="combined",
        init="uniform",
        init_scale=2.0,
        coefficients=coefs,
    )
    expected = []
    for k in range(2):
        engine.learn_episodes(20)
        ev = evaluate(engine.theta, 10, [3], "fixed", seed=1_000 + k, coefficients=coefs, actions="combined")
        expected.append(ev.mean(axis=1))
    np.testing.assert_allclose(binned, np.stack(expected, axis=1), rtol=0, atol=1e-4)
    curves = (out / "curves.csv").read_text().splitlines()
    assert [line.split(",")[3] for line in curves[1:]] == ["20", "40"]  # the x axis is training episodes


@pytest.mark.parametrize(
    "args, message",
    [
        (["--coefficients", "{gamma_x: 2}"], "--coefficients '{gamma_x: 2}' is not JSON"),
        (["--coefficients", '{"gama_x": 2}'], "Unknown coefficient(s) ['gama_x']"),
        (["--coefficients", "[1, 2]"], "--coefficients '[1, 2]' must be a JSON object"),
        (["--init", "uniform"], "--init-scale None is not allowed"),
        (["--init-scale", "2"], "--init-scale 2.0 is only used with init='uniform'"),
        (["--actions", "both"], "argument --actions: invalid choice: 'both'"),
        (["--eval-protocol", "fixed", "--eval-every", "3"], "must be a positive multiple of --eval-every 3"),
    ],
)
def test_reproduce_bad_options_exit_2_with_one_line(tmp_path, args, message):
    done = _reproduce("--runs", "1", "--episodes", "100", "--out", str(tmp_path / "o"), *args)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], done.stderr
    assert not (tmp_path / "o").exists()


def test_fused_comparison_takes_the_options():
    from sb3_olpomdp.harness.run.fused import engine_config

    cfg = engine_config(
        "URIS/TargetFollowingFixed-v0",
        {"actions": "combined", "gamma_x": 6.0},
        {"policy_kwargs": {"net_arch": [3], "init": "uniform", "init_scale": 1.0}},
    )
    assert (cfg.task.actions, cfg.options.init, cfg.options.init_scale, cfg.task.coefficients.gamma_x) == (
        "combined",
        "uniform",
        1.0,
        6.0,
    )
    with pytest.raises(ValueError, match="actions='both' is not allowed"):
        engine_config("URIS/TargetFollowingFixed-v0", {"actions": "both"}, {})
