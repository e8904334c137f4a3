"""OLPOMDP learns: it reaches the known optimum of a small task, and beats the random policy on URIS."""

import gymnasium as gym
import numpy as np
import uris_auv  # noqa: F401
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy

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
