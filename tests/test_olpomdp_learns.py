"""OLPOMDP learns: it reaches the known optimum of a small task, solves SB3's identity envs to SB3's thresholds,
and beats the random policy on URIS."""

import gymnasium as gym
import numpy as np
import pytest
import uris_auv  # noqa: F401
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.envs import IdentityEnv, IdentityEnvBox, IdentityEnvMultiBinary, IdentityEnvMultiDiscrete
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.vec_env import DummyVecEnv

from sb3_olpomdp import OLPOMDP


class MatchTheSign(gym.Env):
    """A continuing task with a known optimum: observe y in {-1, +1}; action 0 is right when y < 0, 1 when y > 0.

    Reward 0 for the right action and -1 otherwise (the URIS reward's scale); the next y is random, so the
    optimal policy scores 0 per step and the uniform one -0.5.
    """

    observation_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    action_space = gym.spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.y = self.np_random.choice([-1.0, 1.0])
        self.t = 0
        return np.array([self.y], np.float32), {}

    def step(self, action):
        reward = 0.0 if int(action) == int(self.y > 0) else -1.0
        self.y = self.np_random.choice([-1.0, 1.0])
        self.t += 1
        return np.array([self.y], np.float32), reward, False, self.t >= 100, {}


def test_reaches_the_known_optimum():
    model = OLPOMDP("MlpPolicy", MatchTheSign(), learning_rate=0.05, beta=0.5, policy_kwargs=dict(net_arch=[3]), seed=0)
    model.learn(5_000)
    for y, best in ((-1.0, 0), (1.0, 1)):
        obs = np.array([[y]], np.float32)
        import torch as th

        probs = model.policy.get_distribution(th.as_tensor(obs)).distribution.probs[0].detach().numpy()
        assert probs[best] > 0.95, (y, probs)
    mean, _ = evaluate_policy(model, MatchTheSign(), n_eval_episodes=10, deterministic=False)
    assert mean > -5.0  # per 100-step episode; uniform scores -50, optimum 0


class NearStarts(gym.Wrapper):
    """URIS with the robot started 2-6 units from a target at the origin (heading uniform).

    The full task's starts are up to 57 units apart, and a policy that has not learned anything almost
    never reaches the target from there, so within a test's budget there is no reward signal at all (the
    paper needs ~10^4 episodes). From near starts the uniform policy reaches the target now and then,
    which is what the gradient estimate needs.
    """

    def reset(self, *, seed=None, options=None):
        if seed is not None or not hasattr(self, "_starts"):
            self._starts = np.random.default_rng(seed)
        angle, radius = self._starts.uniform(-np.pi, np.pi), self._starts.uniform(2.0, 6.0)
        pose = (radius * np.cos(angle), radius * np.sin(angle), self._starts.uniform(-np.pi, np.pi))
        return self.env.reset(seed=seed, options={"robot_pose": pose, "target": (0.0, 0.0)})


def near_starts(n_envs, seed):
    return make_vec_env("URIS/TargetFollowing-v0", n_envs=n_envs, seed=seed, wrapper_class=NearStarts)


def test_beats_the_random_policy_on_uris():
    model = OLPOMDP(
        "MlpPolicy",
        near_starts(8, seed=0),
        learning_rate=1e-3,
        beta=0.99,
        baseline="average",
        step_rule="adam",
        policy_kwargs=dict(net_arch=[3]),
        seed=0,
    )
    uniform, _ = evaluate_policy(model, near_starts(1, seed=123), n_eval_episodes=30, deterministic=False)
    model.learn(96_000)
    learned, _ = evaluate_policy(model, near_starts(1, seed=123), n_eval_episodes=30, deterministic=False)
    # 100 more steps (10 s of the 50-s episode) inside the target circle than the untrained, uniform policy
    assert learned > uniform + 100, (uniform, learned)


def test_the_convergence_variant_learns_uris_where_the_paper_settings_do_not():
    """Issue 5's variant (OLGARB + Adam + trace reset + input scale, comparisons/convergence_random_starts.yml),
    on the fused engine: trained from the random protocol's starts for 4,000 episodes, its policies score far
    above -500 from the fixed protocol's corners; the paper's settings, same budget, stay at -500."""
    from sb3_olpomdp.fused import FusedOLPOMDP, evaluate

    variant = dict(
        learning_rate=5e-5,
        beta=0.998,
        baseline="average",
        baseline_rate=1e-3,
        trace_reset=True,
        step_rule="adam",
        init="default",
        obs_scale=[0.05, 0.3183099, 0.3333333, 0.3333333],
    )
    scores = {}
    for name, kwargs in (("variant", variant), ("paper", dict(learning_rate=1e-5, beta=0.999))):
        engine = FusedOLPOMDP(n_runs=8, protocol="random", seed=0, **kwargs)
        engine.learn_episodes(4000)
        returns = evaluate(engine.theta, 20, protocol="fixed", seed=1, obs_scale=kwargs.get("obs_scale"))
        scores[name] = returns.mean(axis=1)
    assert np.median(scores["variant"]) > -300, scores
    assert (scores["variant"] > -250).sum() >= 3, scores
    assert scores["paper"].max() < -450, scores


IDENTITY_ENVS = {
    "Discrete": lambda: IdentityEnv(4),
    "MultiDiscrete": lambda: IdentityEnvMultiDiscrete(4),
    "MultiBinary": lambda: IdentityEnvMultiBinary(4),
    "Box": lambda: IdentityEnvBox(eps=0.5),
}


@pytest.mark.parametrize("make_env", IDENTITY_ENVS.values(), ids=IDENTITY_ENVS.keys())
def test_solves_sb3_identity_envs_to_sb3_threshold(make_env):
    """SB3's tests/test_identity.py: dimension 4 (Box: eps 0.5), 3,000 env steps (its PPO budget), then 20
    deterministic episodes above 90 of 100. One setting for the four action spaces: beta = 0.4 (SB3's gamma
    there), OLGARB baseline, Adam."""
    env = DummyVecEnv([make_env])
    model = OLPOMDP(
        "MlpPolicy",
        env,
        learning_rate=3e-3,
        beta=0.4,
        baseline="average",
        step_rule="adam",
        policy_kwargs=dict(net_arch=[64]),
        seed=1,
    )
    model.learn(3_000)
    evaluate_policy(model, env, n_eval_episodes=20, reward_threshold=90, warn=False)
    obs = env.reset()
    assert np.shape(model.predict(obs)[0]) == (1, *env.action_space.shape)
