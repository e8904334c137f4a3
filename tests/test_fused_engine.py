"""The fused engine: seeded reproducibility, chunking invariance, protocols, learning, errors."""

from __future__ import annotations

import numpy as np
import pytest
from uris_auv.dynamics import ARENA_HALF_WIDTH

from sb3_olpomdp.fused import FusedOLPOMDP, evaluate, kernel, net_layout, replay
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


def _assert_lock_step_equal(engines: list[FusedOLPOMDP], state_names) -> None:
    """Engines differing only in ``block`` give the same returns and states, call after call.

    The first call stops mid-episode (episodes end at steps 499, 999, 1499, 1999), so blocks resume
    mid-episode too.
    """
    for n_steps in (730, 270, 1000):
        results = [e.learn_steps(n_steps) for e in engines]
        for e, (returns, n_done) in zip(engines[1:], results[1:]):
            np.testing.assert_array_equal(returns, results[0][0])
            np.testing.assert_array_equal(n_done, results[0][1])
            for name in state_names:
                np.testing.assert_array_equal(getattr(e, name), getattr(engines[0], name), err_msg=name)


@pytest.mark.parametrize("n_runs", [37, 100])
def test_vector_lanes_remainders_and_padding_change_no_number(n_runs):
    """Blocks whose lanes fill whole vectors, leave a remainder or are padded (37 runs: 19 + 18 padded to 32;
    100: 50 padded to 64, or 4 x 25 with block 32) give what one scalar loop per run gives."""
    engines = [
        FusedOLPOMDP(n_runs=n_runs, learning_rate=1e-3, beta=0.99, net_arch=[3], protocol="random", seed=5, block=b)
        for b in (1, 32, 64)
    ]
    _assert_lock_step_equal(engines, FusedOLPOMDP.STATE_ARRAYS)


def test_padded_width():
    assert [kernel.padded_width(n, 16) for n in (1, 3, 4, 5, 16, 17, 19, 50, 64)] == [1, 3, 16, 16, 16, 32, 32, 64, 64]
    assert kernel.padded_width(5, 1) == 5


def test_lanes_have_the_fields_of_runs_but_ep_step():
    """A block's lane-major copy holds every array of the runs but the episode step, in the same order."""
    assert kernel.Lanes._fields == tuple(name for name in kernel.Runs._fields if name != "ep_step")


@pytest.mark.parametrize("protocol, net_arch", [("fixed", [3]), ("chase", [5, 2]), ("random", [3])])
def test_lock_step_blocks_are_bit_identical_to_one_loop_per_run(protocol, net_arch):
    """The structure-of-arrays block kernel changes the memory layout, never a number (7 runs: uneven blocks;
    block 16 and 64: blocks of 4 padded to 16 lanes)."""
    engines = [
        FusedOLPOMDP(n_runs=7, learning_rate=1e-3, beta=0.99, net_arch=net_arch, protocol=protocol, seed=4, block=b)
        for b in (1, 3, 16, 64)
    ]
    _assert_lock_step_equal(engines, FusedOLPOMDP.STATE_ARRAYS)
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


# ----------------------------------------------------------------------------------------------
# Variants (issue 5): OLGARB's baseline, trace reset, Adam / RMSprop; the default init of nn.Linear
# ----------------------------------------------------------------------------------------------
VARIANTS = {
    "olgarb": {"baseline": "average"},
    "olgarb-exponential": {"baseline": "average", "baseline_rate": 0.05},
    "trace-reset": {"trace_reset": True},
    "adam": {"step_rule": "adam"},
    "rmsprop": {"step_rule": "rmsprop", "step_rule_kwargs": {"rho": 0.9}},
    "all": {"baseline": "average", "trace_reset": True, "step_rule": "adam", "step_rule_kwargs": {"beta1": 0.8}},
}


def _near_target(engine: FusedOLPOMDP) -> FusedOLPOMDP:
    """Start every run mid-episode 0.5 from its target, so rewards mix 0 and -1 (the baseline has work to do)."""
    rng = np.random.default_rng(engine.seed)
    engine.target[:] = rng.uniform(-10, 10, engine.target.shape)
    engine.state[:] = 0.0
    engine.state[:, :2] = engine.target + [0.5, 0.0]
    engine.state[:, 2] = rng.uniform(-np.pi, np.pi, engine.n_runs)
    engine.ep_step[:] = 1
    engine.started[:] = True
    return engine


def _variant_engine(variant: str, **kw) -> FusedOLPOMDP:
    args = {"n_runs": 7, "learning_rate": 1e-3, "beta": 0.99, "protocol": "random", "seed": 4} | VARIANTS[variant]
    return _near_target(FusedOLPOMDP(**(args | kw)))


@pytest.mark.parametrize("variant", VARIANTS)
def test_variant_blocks_are_bit_identical_to_one_loop_per_run(variant):
    engines = [_variant_engine(variant, block=b) for b in (1, 3, 16)]
    _assert_lock_step_equal(engines, engines[0].state_names)
    e = engines[0]
    assert len(e.state_names) > len(e.STATE_ARRAYS) or variant == "trace-reset"
    if e.baseline is not None:  # the baseline saw r = 0 and r = -1
        assert np.all((e.baseline_value > -1) & (e.baseline_value < 0))
    if e.step_rule == "adam":
        assert np.abs(e.adam_m).max() > 0 and e.adam_v.min() >= 0 and e.adam_v.max() > 0
    if e.step_rule == "rmsprop":
        assert e.rmsprop_v.max() > 0


def test_trace_reset_zeroes_the_trace_at_episode_ends_only():
    e = _engine(trace_reset=True)
    e.learn_steps(500)
    np.testing.assert_array_equal(e.z, 0.0)
    e.learn_steps(1)
    assert np.all(np.abs(e.z).max(axis=1) > 0)
    plain = _engine()
    plain.learn_steps(500)
    assert np.all(np.abs(plain.z).max(axis=1) > 0)


def test_variants_change_the_numbers_and_the_defaults_do_not():
    ref = _engine()
    ref.learn_steps(600)
    same = _engine(baseline=None, baseline_rate=None, trace_reset=False, step_rule="sgd", init="ortho")
    same.learn_steps(600)
    np.testing.assert_array_equal(same.theta, ref.theta)
    assert set(same.state_dict()) == {*FusedOLPOMDP.STATE_ARRAYS, "num_timesteps"}  # as before the variants
    for variant in VARIANTS:
        e = _engine(**VARIANTS[variant])
        e.learn_steps(600)
        assert not np.array_equal(e.theta, ref.theta), variant


@pytest.mark.parametrize("variant", ["all", "rmsprop", "olgarb-exponential"])
def test_variant_state_dict_resumes_bit_identically(variant, tmp_path):
    a = _variant_engine(variant)
    a.learn_steps(1200)  # stops mid-episode
    np.savez(tmp_path / "ckpt.npz", **a.state_dict())
    with np.load(tmp_path / "ckpt.npz") as data:
        state = dict(data)
    b = FusedOLPOMDP(n_runs=7, learning_rate=1e-3, beta=0.99, protocol="random", seed=4, **VARIANTS[variant])
    b.load_state_dict(state)
    ra, rb = a.learn_steps(900), b.learn_steps(900)
    np.testing.assert_array_equal(ra[0], rb[0])
    for name in a.state_names:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    # a state of another variant is refused, naming what differs
    with pytest.raises(ValueError, match="variant arrays"):
        _engine(n_runs=7).load_state_dict(state)
    with pytest.raises(ValueError, match="misses"):
        b.load_state_dict(_engine(n_runs=7).state_dict())


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"baseline": "mean"}, r"baseline='mean' is not allowed: choose one of \[None, 'average'\]"),
        ({"baseline": "average", "baseline_rate": 0.0}, r"baseline_rate=0.0 .*None .* \(0, 1\]"),
        ({"baseline_rate": 1.5}, "baseline_rate=1.5"),
        ({"trace_reset": "yes"}, "trace_reset='yes' is not allowed: use True or False"),
        ({"step_rule": "sgdm"}, r"step_rule='sgdm' is not allowed: choose one of \['sgd', 'adam', 'rmsprop'\]"),
        ({"step_rule": "adam", "step_rule_kwargs": {"rho": 0.9}}, "step_rule_kwargs"),
        ({"step_rule_kwargs": {"eps": 1e-8}}, "step_rule_kwargs"),
        ({"step_rule": "adam", "step_rule_kwargs": {"beta1": 1.0}}, r"beta1 must be a number in \[0, 1\)"),
        ({"step_rule": "rmsprop", "step_rule_kwargs": {"eps": 0.0}}, "eps must be a number > 0"),
        ({"init": "xavier"}, r"init='xavier' is not allowed: choose one of \['ortho', 'default', 'uniform'\]"),
    ],
)
def test_bad_variant_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        _engine(**kwargs)


def test_replay_rejects_bad_variants():
    theta0 = init_weights(net_layout([3]), np.random.default_rng(0))
    with pytest.raises(ValueError, match="step_rule"):
        replay(theta0, np.zeros(10, dtype=np.float32), np.zeros((1, 7)), 1e-3, 0.9, step_rule="nesterov")


@pytest.mark.parametrize("net_arch", [[3], [5, 2]])
def test_default_init_is_pytorch_linear_init(net_arch):
    """init="default": every entry of a layer with n_in inputs is U(-1/sqrt(n_in), 1/sqrt(n_in)), as nn.Linear's."""
    import torch as th
    from gymnasium import spaces

    from sb3_olpomdp.policies import OLPOMDPPolicy

    n_runs = 400
    theta = FusedOLPOMDP(n_runs=n_runs, net_arch=net_arch, init="default", seed=1).theta
    obs_space, act_space = spaces.Box(-np.inf, np.inf, (4,), np.float32), spaces.Discrete(4)
    torch_theta = []
    for i in range(100):
        th.manual_seed(i)
        policy = OLPOMDPPolicy(obs_space, act_space, net_arch=net_arch, ortho_init=False)
        torch_theta.append(policy.flatten_parameters())
    torch_theta = th.stack(torch_theta).numpy()
    net = net_layout(net_arch)
    for w_off, b_off, n_in, n_out in net.layout:
        bound = 1 / np.sqrt(n_in)
        for lo, hi in ((w_off, b_off), (b_off, b_off + n_out)):
            ours, theirs = theta[:, lo:hi].ravel(), torch_theta[:, lo:hi].ravel()
            assert np.abs(ours).max() <= np.float32(bound) and np.abs(theirs).max() <= np.float32(bound)
            assert np.abs(ours).max() > 0.95 * bound  # the whole range is used
            # U(-b, b): mean 0, variance b^2 / 3 (400 runs: standard errors of 2-5%)
            n = ours.size
            assert abs(ours.mean()) < 4 * bound / np.sqrt(3 * n)
            assert ours.var() == pytest.approx(bound**2 / 3, rel=0.1)
            assert theirs.var() == pytest.approx(bound**2 / 3, rel=0.3)
    assert np.unique(theta[:, 0]).size == n_runs  # every run draws its own
    np.testing.assert_array_equal(theta, FusedOLPOMDP(n_runs=n_runs, net_arch=net_arch, init="default", seed=1).theta)
    ortho = FusedOLPOMDP(n_runs=2, net_arch=net_arch, seed=1).theta
    assert not np.any(ortho[:, net.layout[0, 1] : net.layout[0, 1] + net.layout[0, 3]])  # ortho: zero biases
