"""Tests of the reference pursuit controller and the evaluation helper."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
import uris_auv  # noqa: F401  (registers the ids)
from uris_auv import PursuitController
from uris_auv.controllers import evaluate
from uris_auv.dynamics import TARGET_RADIUS


def test_pursuit_controller_scores_like_the_paper() -> None:
    """200 fixed-protocol episodes: the mean return is pinned in [-130, -90] (spec: about -113)."""
    controller = PursuitController()
    fixed = evaluate("URIS/TargetFollowingFixed-v0", controller, n_episodes=200, seed=0)
    random_ = evaluate("URIS/TargetFollowing-v0", controller, n_episodes=200, seed=0)
    message = f"fixed mean {fixed.mean():.2f}, random mean {random_.mean():.2f} (200 episodes, seed 0)"
    assert fixed.shape == (200,)
    assert -130.0 <= fixed.mean() <= -90.0, message
    assert -120.0 <= random_.mean() <= -60.0, message


def test_continuous_pursuit_controller_reaches_the_target() -> None:
    controller = PursuitController(continuous=True)
    returns = evaluate("URIS/TargetFollowingContinuous-v0", controller, n_episodes=30, seed=1)
    assert returns.mean() > -150.0, returns.mean()


def test_controller_reaches_and_holds_inside_the_circle() -> None:
    env = gym.make("URIS/TargetFollowingFixed-v0")
    controller = PursuitController()
    for seed in range(4):
        obs, _ = env.reset(seed=seed)
        distances = []
        for _ in range(500):
            obs, *_, info = env.step(controller(obs))
            distances.append(info["distance"])
        distances = np.array(distances)
        first_inside = int(np.argmax(distances < TARGET_RADIUS))
        assert distances[first_inside] < TARGET_RADIUS
        assert np.all(distances[first_inside:] < TARGET_RADIUS), seed  # it stays there


def test_predict_single_and_batch() -> None:
    controller = PursuitController()
    obs = np.array([10.0, 1.0, 0.0, 0.0], dtype=np.float32)
    action, state = controller.predict(obs, deterministic=True)
    assert state is None
    assert int(action) == controller(obs) == 2  # target to the left: positive yaw torque
    assert isinstance(controller(obs), int)
    batch = np.array([[10.0, 1.0, 0.0, 0.0], [10.0, -1.0, 0.0, 0.0], [10.0, 0.0, 0.0, 0.0]], dtype=np.float32)
    actions, _ = controller.predict(batch)
    assert actions.shape == (3,)
    assert actions.tolist() == [2, 3, 0]  # turn left, turn right, surge when aligned
    with pytest.raises(ValueError, match="shape"):
        controller.predict(np.zeros(3))


def test_controller_brakes_when_close_and_fast() -> None:
    controller = PursuitController()
    # aligned, 1.6 units away, closing at 3 units/s: stopping distance exceeds what is left
    assert controller(np.array([1.6, 0.0, -3.0, 0.0])) == 1
    # aligned, far away, closing: keep surging
    assert controller(np.array([15.0, 0.0, -3.0, 0.0])) == 0
    # e_dot anticipates overshoot: e > 0 but swinging fast toward 0 -> counter-torque
    assert controller(np.array([15.0, 0.3, 0.0, -1.5])) == 3


def test_continuous_predict() -> None:
    controller = PursuitController(continuous=True)
    actions, _ = controller.predict(np.array([[10.0, 0.0, 0.0, 0.0], [10.0, math.pi / 2, 0.0, 0.0]]))
    assert actions.shape == (2, 2) and actions.dtype == np.float32
    assert np.all(np.abs(actions) <= 1.0)
    assert actions[0, 0] == pytest.approx(1.0) and actions[1, 1] > 0.0


def test_evaluate_accepts_env_instances_and_callables() -> None:
    env = gym.make("URIS/TargetFollowingFixed-v0")
    a = evaluate(env, PursuitController(), n_episodes=3, seed=5)
    b = evaluate(env, PursuitController(), n_episodes=3, seed=5)
    np.testing.assert_array_equal(a, b)
    always_yaw = evaluate(env, lambda obs: 2, n_episodes=3, seed=5)
    np.testing.assert_array_equal(always_yaw, [-500.0, -500.0, -500.0])
