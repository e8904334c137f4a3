"""The fused engine computes exactly Table 1 as the SB3 path does, on exactly the ``uris_auv`` dynamics.

From the same initial weights and the same random draws, ``k`` steps (spanning episode resets) of
:func:`sb3_olpomdp.fused.replay` give the SB3 ``OLPOMDP`` parameters to 1e-6, the same actions and
rewards, and the env states that stepping ``URISTargetFollowingEnv`` with those actions gives, to 1e-12: both
compute in IEEE-754 double precision, operation for operation, but the engine's ``sin``/``cos``/``atan2`` are its
own (within 1 ulp of libm), and which libm a machine has decides whether a last bit differs somewhere (over these
1,200 steps the states were equal, or within 4.4e-16, with glibc on x86-64).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import uris_auv  # noqa: F401  (registers the env ids)
from stable_baselines3.common.callbacks import BaseCallback
from uris_auv.target_following import URISTargetFollowingEnv

from sb3_olpomdp import OLPOMDP
from sb3_olpomdp.fused import replay

K_STEPS = 1200  # 2.4 episodes of 500 steps: two resets
# The observations are unscaled (d ~ 28), so theta's sensitivity to its own past rounding grows like
# exp(c * alpha * |y|^2 / (1 - beta) * t): at alpha = 1e-4 the BLAS-vs-sequential rounding of the two
# paths reaches 1e-5 after 1200 steps, at 3e-5 it stays ~4e-8 while theta moves by ~0.05.
ALPHA = 3e-5
BETA = 0.99
SEED = 7


class _Recorder(BaseCallback):
    """Keep the action and the post-step state of every SB3 step."""

    def __init__(self) -> None:
        super().__init__()
        self.actions: list[int] = []
        self.rewards: list[float] = []
        self.states: list[list[float]] = []

    def _on_step(self) -> bool:
        self.actions.append(int(self.locals["actions"][0]))
        self.rewards.append(float(self.locals["rewards"][0]))
        info = self.locals["infos"][0]
        self.states.append([info[k] for k in ("x", "y", "psi", "v_x", "v_psi")])
        return True


def _episode_starts(env_id: str, seed: int, n: int) -> np.ndarray:
    """The start states the SB3 path's env draws: first reset seeded, later ones not (VecEnv auto-reset)."""
    env = gym.make(env_id)
    starts = []
    for i in range(n):
        _, info = env.reset(seed=seed if i == 0 else None)
        starts.append([info[k] for k in ("x", "y", "psi", "v_x", "v_psi", "target_x", "target_y")])
    return np.array(starts)


def _sb3_model(env, k: int = K_STEPS, **variant) -> tuple[OLPOMDP, np.ndarray, np.ndarray, _Recorder]:
    """Train ``OLPOMDP(..., **variant)`` for ``k`` steps on ``env``; the model, initial and final theta, the record."""
    policy_kwargs = {"net_arch": [3]}
    if "obs_scale" in variant:  # a policy option on the SB3 path, an engine option on the fused one
        variant = dict(variant)
        policy_kwargs["obs_scale"] = variant.pop("obs_scale")
    model = OLPOMDP("MlpPolicy", env, learning_rate=ALPHA, beta=BETA, policy_kwargs=policy_kwargs, seed=SEED, **variant)
    theta0 = model.policy.flatten_parameters().numpy().copy()
    rec = _Recorder()
    model.learn(k, callback=rec)
    theta_k = np.concatenate([p.detach().numpy().reshape(-1) for p in model.policy.parameters()])
    return model, theta0, theta_k, rec


def _sb3_run(env, k: int = K_STEPS) -> tuple[np.ndarray, np.ndarray, _Recorder]:
    """Train the SB3 path for ``k`` steps on ``env`` (an id or an env); initial and final theta, the record."""
    return _sb3_model(env, k)[1:]


def _sb3_uniforms(k: int = K_STEPS) -> np.ndarray:
    """The action uniforms the SB3 path draws (one (1, 1) float32 draw per step)."""
    rng = np.random.default_rng(SEED)
    return np.array([rng.random((1, 1), dtype=np.float32)[0, 0] for _ in range(k)])


@pytest.fixture(scope="module", params=["URIS/TargetFollowingFixed-v0", "URIS/TargetFollowing-v0"])
def runs(request):
    env_id = request.param
    theta0, theta_k, rec = _sb3_run(env_id)
    # the SB3 path draws its action uniforms like this (one (1, 1) float32 draw per step)
    rng = np.random.default_rng(SEED)
    uniforms = np.array([rng.random((1, 1), dtype=np.float32)[0, 0] for _ in range(K_STEPS)])
    starts = _episode_starts(env_id, SEED, K_STEPS // 500 + 1)
    fused = replay(theta0, uniforms, starts, ALPHA, BETA, net_arch=[3])
    return env_id, theta0, theta_k, rec, starts, fused


def test_parameters_equal_sb3_path(runs):
    _, theta0, theta_k, rec, _, fused = runs
    assert np.abs(theta_k - theta0).max() > 1e-2, "the SB3 path must have learnt something to compare"
    np.testing.assert_array_equal(fused["actions"], np.array(rec.actions))
    np.testing.assert_array_equal(fused["rewards"], np.array(rec.rewards))
    np.testing.assert_allclose(fused["theta"], theta_k, rtol=0, atol=1e-6)


def test_states_equal_uris_env(runs):
    env_id, _, _, rec, starts, fused = runs
    protocol = "fixed" if "Fixed" in env_id else "random"
    env = URISTargetFollowingEnv(protocol=protocol)
    env.reset(seed=SEED)
    np.testing.assert_array_equal(np.r_[env.state, env.target], starts[0])
    for t, a in enumerate(fused["actions"]):
        _, _, _, truncated, _ = env.step(int(a))
        np.testing.assert_allclose(fused["states"][t], env.state, rtol=0, atol=1e-12, err_msg=f"step {t}")
        if truncated:
            env.reset()
    # and the SB3 path saw the same states (its infos are those of the step, before any auto-reset)
    np.testing.assert_allclose(fused["states"], np.array(rec.states), rtol=0, atol=1e-12)


def test_replay_detects_a_different_draw(runs):
    """The comparison can fail: one flipped early uniform changes the parameters beyond the tolerance."""
    _, theta0, theta_k, _rec, starts, _fused = runs
    rng = np.random.default_rng(SEED)
    uniforms = np.array([rng.random((1, 1), dtype=np.float32)[0, 0] for _ in range(K_STEPS)])
    uniforms[3] = 1.0 - uniforms[3]
    other = replay(theta0, uniforms, starts, ALPHA, BETA, net_arch=[3])
    assert np.abs(other["theta"] - theta_k).max() > 1e-6


class _NearTarget(gym.Wrapper):
    """Every episode starts 0.5 from the target, so the window mixes r = 0 and r = -1 steps."""

    def reset(self, *, seed=None, options=None):
        self._n = 0 if seed is not None else getattr(self, "_n", 0) + 1
        psi = -3.0 + 0.7 * self._n
        return self.env.reset(seed=seed, options={"robot_pose": (0.5, 0.0, psi), "target": (0.0, 0.0)})


def test_parameters_equal_sb3_path_with_zero_rewards():
    """Both branches of eq. (7) (r = 0 and r = -1) and the resets agree with the SB3 path."""
    k = 1200
    theta0, theta_k, rec = _sb3_run(_NearTarget(URISTargetFollowingEnv(protocol="fixed")), k)
    rng = np.random.default_rng(SEED)
    uniforms = np.array([rng.random((1, 1), dtype=np.float32)[0, 0] for _ in range(k)])
    starts = np.array([[0.5, 0.0, -3.0 + 0.7 * n, 0.0, 0.0, 0.0, 0.0] for n in range(k // 500 + 1)])
    fused = replay(theta0, uniforms, starts, ALPHA, BETA, net_arch=[3])
    rewards = np.array(rec.rewards)
    assert (rewards == 0).sum() > 20 and (rewards == -1).sum() > 20
    np.testing.assert_array_equal(fused["actions"], np.array(rec.actions))
    np.testing.assert_array_equal(fused["rewards"], rewards)
    np.testing.assert_allclose(fused["states"], np.array(rec.states), rtol=0, atol=1e-12)
    np.testing.assert_allclose(fused["theta"], theta_k, rtol=0, atol=1e-6)


# ----------------------------------------------------------------------------------------------
# The variants (issue 5): the fused engine runs OLPOMDP(..., baseline=, trace_reset=, step_rule=) too
# ----------------------------------------------------------------------------------------------
VARIANTS = {
    "olgarb": {"baseline": "average"},
    "olgarb-exponential": {"baseline": "average", "baseline_rate": 0.05},
    "trace-reset": {"trace_reset": True},
    "adam": {"step_rule": "adam"},
    "rmsprop": {"step_rule": "rmsprop"},
    "all": {
        "baseline": "average",
        "trace_reset": True,
        "step_rule": "adam",
        "step_rule_kwargs": {"beta1": 0.8, "eps": 1e-6},
    },
    "obs-scale": {"obs_scale": [1 / 20, 1 / np.pi, 1 / 3, 1 / 3]},
    "olgarb-adam-scaled": {
        "baseline": "average",
        "baseline_rate": 1e-3,
        "trace_reset": True,
        "step_rule": "adam",
        "obs_scale": [1 / 20, 1 / np.pi, 1 / 3, 1 / 3],
    },
}
# Near the target every variant has a signal (rewards 0 and -1; from the fixed protocol's corners every
# reward is -1, so OLGARB's r - b is 0 after the first step); far from it the inputs are large (d ~ 28).
CASES = [(v, "near") for v in VARIANTS] + [(v, "fixed") for v in ("trace-reset", "adam", "rmsprop", "obs-scale")]


@pytest.mark.parametrize("variant, where", CASES, ids=[f"{v}-{w}" for v, w in CASES])
def test_variant_parameters_equal_sb3_path(variant, where):
    kw = VARIANTS[variant]
    if where == "near":
        env = _NearTarget(URISTargetFollowingEnv(protocol="fixed"))
        starts = np.array([[0.5, 0.0, -3.0 + 0.7 * n, 0.0, 0.0, 0.0, 0.0] for n in range(K_STEPS // 500 + 1)])
    else:
        env = "URIS/TargetFollowingFixed-v0"
        starts = _episode_starts(env, SEED, K_STEPS // 500 + 1)
    model, theta0, theta_k, rec = _sb3_model(env, **kw)
    fused = replay(theta0, _sb3_uniforms(), starts, ALPHA, BETA, net_arch=[3], **kw)
    assert np.abs(theta_k - theta0).max() > 5e-3, "the SB3 path must have learnt something to compare"
    np.testing.assert_array_equal(fused["actions"], np.array(rec.actions))
    np.testing.assert_array_equal(fused["rewards"], np.array(rec.rewards))
    np.testing.assert_allclose(fused["theta"], theta_k, rtol=0, atol=1e-6)
    np.testing.assert_allclose(fused["z"], model.traces[0], rtol=0, atol=1e-5)  # |z| ~ 5
    if kw.get("trace_reset"):  # the trace holds the last 200 steps only
        assert np.abs(fused["z"]).max() > 0
    if "baseline" in kw:
        assert fused["baseline_value"] == model.baseline_value and -1 < model.baseline_value < 0
    rule = model._step_rule
    if rule.name == "adam":
        assert rule.t == K_STEPS
        np.testing.assert_allclose(fused["adam_m"], rule.m, rtol=0, atol=1e-5)
        np.testing.assert_allclose(fused["adam_v"], rule.v, rtol=1e-4, atol=1e-9)
    if rule.name == "rmsprop":
        np.testing.assert_allclose(fused["rmsprop_v"], rule.v, rtol=1e-4, atol=1e-9)
    plain = replay(theta0, _sb3_uniforms(), starts, ALPHA, BETA, net_arch=[3])
    assert np.abs(plain["theta"] - fused["theta"]).max() > 1e-4, "the variant must change the numbers"
