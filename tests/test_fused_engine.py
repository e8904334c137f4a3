"""The fused engine: seeded reproducibility, chunking invariance, protocols, learning, errors."""

from __future__ import annotations

import numpy as np
import pytest
from uris_auv.dynamics import ARENA_HALF_WIDTH

from sb3_olpomdp.fused import FusedOLPOMDP, evaluate, net_layout, replay
from sb3_olpomdp.fused.engine import action_probabilities, init_weights


def _engine(**kw) -> FusedOLPOMDP:
    args = {"n_runs": 3, "learning_rate": 1e-4, "beta": 0.99, "protocol": "fixed", "seed": 3}
    return FusedOLPOMDP(**(args | kw))


def test_layout_of_the_paper_network():
    net = net_layout([3])
    assert net.n_params == 4 * 3 + 3 + 3 * 4 + 4 == 31
    np.testing.assert_array_equal(net.layout, [[0, 12, 4, 3], [15, 27, 3, 4]])
    assert net_layout([5, 2]).n_params == 4 * 5 + 5 + 5 * 2 + 2 + 2 * 4 + 4


def test_same_seed_same_returns_and_weights():
    a, b = _engine(), _engine()
    ra, rb = a.learn_episodes(3), b.learn_episodes(3)
    np.testing.assert_array_equal(ra, rb)
    np.testing.assert_array_equal(a.theta, b.theta)
    c = _engine(seed=4)
    c.learn_episodes(3)
    assert not np.array_equal(a.theta, c.theta)


def test_a_run_depends_on_its_own_seed_only():
    """Run r of seed S is the same learner whatever the number of runs (SeedSequence.spawn)."""
    small, big = _engine(n_runs=2), _engine(n_runs=5)
    rs, rb = small.learn_episodes(2), big.learn_episodes(2)
    np.testing.assert_array_equal(rs, rb[:2])
    np.testing.assert_array_equal(small.theta, big.theta[:2])
    assert not np.array_equal(big.theta[0], big.theta[1])


def test_chunks_and_mid_episode_stops_do_not_change_the_result():
    a, b, c = _engine(), _engine(), _engine()
    ra = a.learn_episodes(4, chunk_episodes=4)
    rb = b.learn_episodes(4, chunk_episodes=1)
    c.learn_steps(777)
    c.learn_steps(4 * 500 - 777)
    np.testing.assert_array_equal(ra, rb)
    np.testing.assert_array_equal(a.theta, b.theta)
    np.testing.assert_array_equal(a.theta, c.theta)
    np.testing.assert_array_equal(a.state, c.state)


@pytest.mark.parametrize("protocol, net_arch", [("fixed", [3]), ("chase", [5, 2]), ("random", [3])])
def test_lock_step_blocks_are_bit_identical_to_one_loop_per_run(protocol, net_arch):
    """The structure-of-arrays block kernel changes the memory layout, never a number (7 runs: uneven blocks)."""
    engines = [
        FusedOLPOMDP(n_runs=7, learning_rate=1e-3, beta=0.99, net_arch=net_arch, protocol=protocol, seed=4, block=b)
        for b in (1, 3, 16)
    ]
    for n_steps in (730, 270, 1000):  # the first call stops mid-episode: blocks resume mid-episode too
        results = [e.learn_steps(n_steps) for e in engines]
        for e, (returns, n_done) in zip(engines[1:], results[1:]):
            np.testing.assert_array_equal(returns, results[0][0])
            np.testing.assert_array_equal(n_done, results[0][1])
            for name in e.STATE_ARRAYS:
                np.testing.assert_array_equal(getattr(e, name), getattr(engines[0], name), err_msg=name)
    assert np.abs(engines[0].theta - engines[0].state_dict()["theta"]).max() == 0
    assert (engines[0].z != 0).any()


def test_given_initial_weights_are_used():
    theta0 = init_weights(net_layout([3]), np.random.default_rng(0))
    a, b = _engine(initial_theta=theta0), _engine(initial_theta=np.stack([theta0] * 3))
    np.testing.assert_array_equal(a.theta[1], theta0)
    a.learn_episodes(1)
    b.learn_episodes(1)
    np.testing.assert_array_equal(a.theta, b.theta)
    assert not np.array_equal(a.theta[0], theta0)
    with pytest.raises(ValueError, match="initial_theta"):
        _engine(initial_theta=np.zeros(30))


def test_fixed_protocol_starts_at_a_corner():
    e = _engine(n_runs=16, learning_rate=1e-9)
    e.learn_steps(1)
    # one 0.1-s step from rest moves the robot by less than 0.02
    corner = np.abs(np.abs(e.state[:, :2]) - ARENA_HALF_WIDTH)
    assert corner.max() < 0.02
    np.testing.assert_array_equal(e.target, 0.0)
    assert len({tuple(np.sign(s[:2])) for s in e.state}) > 1


def test_chase_protocol_keeps_the_pose_and_moves_the_target():
    e = _engine(protocol="chase", n_runs=4)
    e.learn_steps(500)
    pose, target = e.state.copy(), e.target.copy()
    e.learn_steps(1)
    assert np.abs(e.state[:, :2] - pose[:, :2]).max() < 0.5  # kept, then one step of motion
    assert np.abs(e.target - target).min() > 0


def test_random_protocol_spreads_targets():
    e = _engine(protocol="random", n_runs=8)
    e.learn_steps(1)
    assert np.all(np.abs(e.target) <= ARENA_HALF_WIDTH) and np.unique(e.target).size == 16


def test_replay_learns_to_stay_at_the_target():
    """Table 1 in the kernel improves the return: started 0.5 from the target, it learns not to leave.

    (From the far corners of the fixed protocol nothing is reached in thousands of episodes, see
    comparisons/results/paper/README.md, so the learning signal is set up close to the target.)
    """
    rng = np.random.default_rng(0)
    n_eps, length = 1000, 100
    finals, firsts = [], []
    for run in range(2):
        theta0 = init_weights(net_layout([3]), np.random.default_rng(run))
        psi = rng.uniform(-np.pi, np.pi, n_eps)
        zeros = np.zeros(n_eps)
        starts = np.c_[np.full(n_eps, 0.5), zeros, psi, zeros, zeros, zeros, zeros]
        out = replay(theta0, rng.random(n_eps * length, dtype=np.float32), starts, 1e-3, 0.95, episode_steps=length)
        returns = out["rewards"].reshape(n_eps, length).sum(axis=1)
        firsts.append(returns[:100].mean())
        finals.append(returns[-100:].mean())
    assert np.mean(firsts) < -20
    assert np.mean(finals) > np.mean(firsts) + 15


def test_evaluate_shapes_and_greedy_policy():
    theta = init_weights(net_layout([3]), np.random.default_rng(0))
    out = evaluate(np.stack([theta, theta]), 3, protocol="fixed", seed=1)
    assert out.shape == (2, 3) and np.all((out <= 0) & (out >= -500))
    np.testing.assert_array_equal(out, evaluate(np.stack([theta, theta]), 3, protocol="fixed", seed=1))
    p = action_probabilities(theta, [3], np.array([28.0, 1.0, 0.0, 0.0], dtype=np.float32))
    assert p.shape == (4,) and abs(p.sum() - 1) < 1e-6


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"beta": 1.0}, "beta"),
        ({"learning_rate": 0.0}, "learning_rate"),
        ({"protocol": "spiral"}, "protocol"),
        ({"n_runs": 0}, "n_runs"),
        ({"net_arch": [0]}, "net_arch"),
        ({"block": 0}, "block"),
    ],
)
def test_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        _engine(**kwargs)
