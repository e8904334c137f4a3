"""Tests of the URIS target-following env (``uris_auv``): dynamics, observations, protocols, API."""

from __future__ import annotations

import importlib
import math
import os
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
import uris_auv
from uris_auv import ENV_IDS, URISCoefficients, URISTargetFollowingEnv
from uris_auv.dynamics import (
    ARENA_HALF_WIDTH,
    DISCRETE_THRUSTS,
    EPISODE_STEPS,
    SAMPLE_TIME,
    TARGET_RADIUS,
    accelerations,
    observe,
    reward,
    rk4_step,
    wrap_angle,
)
from uris_auv.protocols import PROTOCOLS, sample_start

COEF = URISCoefficients().as_tuple()
INFO_KEYS = {"x", "y", "psi", "v_x", "v_psi", "target_x", "target_y", "distance"}


def make_raw(**kwargs) -> URISTargetFollowingEnv:
    return URISTargetFollowingEnv(**kwargs)


# ----------------------------------------------------------------------------------- checkers
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_gymnasium_and_sb3_env_checkers(env_id: str) -> None:
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(env_id)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*infinity.*")  # d_dot, e_dot are unbounded
        check_env(env.unwrapped)
        sb3_check_env(env.unwrapped, warn=True)
    env.close()


def test_registered_ids_and_kwargs() -> None:
    assert set(ENV_IDS) == {
        "URIS/TargetFollowing-v0",
        "URIS/TargetFollowingFixed-v0",
        "URIS/TargetFollowingChase-v0",
        "URIS/TargetFollowingContinuous-v0",
    }
    expected = {
        "URIS/TargetFollowing-v0": ("random", False),
        "URIS/TargetFollowingFixed-v0": ("fixed", False),
        "URIS/TargetFollowingChase-v0": ("chase", False),
        "URIS/TargetFollowingContinuous-v0": ("random", True),
    }
    for env_id, (protocol, continuous) in expected.items():
        spec = gym.spec(env_id)
        assert spec.max_episode_steps is None  # the env truncates itself
        env = gym.make(env_id)
        assert env.unwrapped.protocol == protocol
        assert env.unwrapped.continuous is continuous
        assert "TimeLimit" not in str(env)
    assert gym.make("URIS/TargetFollowing-v0", protocol="fixed").unwrapped.protocol == "fixed"
    assert uris_auv.__version__ == "0.1.0"


def test_reimport_does_not_reregister() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # gymnasium warns when overriding an existing id
        importlib.reload(uris_auv)
    assert gym.spec("URIS/TargetFollowing-v0").entry_point == "uris_auv.target_following:URISTargetFollowingEnv"


def test_package_imports_no_sb3_or_torch() -> None:
    """The scalar and the vector env run with nothing of torch, SB3 or sb3_olpomdp imported."""
    code = (
        "import sys, numpy as np, uris_auv, gymnasium as gym; e = gym.make('URIS/TargetFollowing-v0');"
        "e.reset(seed=0); e.step(0);"
        "v = gym.make_vec('URIS/TargetFollowing-v0', 4, vectorization_mode='vector_entry_point');"
        "v.reset(seed=0); v.step(np.zeros(4, dtype=int));"
        "bad = [m for m in sys.modules if m.split('.')[0] in ('torch', 'stable_baselines3', 'sb3_olpomdp')];"
        "assert not bad, bad"
    )
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [os.path.dirname(os.path.dirname(uris_auv.__file__)), env.get("PYTHONPATH", "")]
    )
    result = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True, env=env)
    assert result.returncode == 0, result.stderr


# ----------------------------------------------------------------------------------- episode
def test_truncates_exactly_at_500_and_never_terminates() -> None:
    env = gym.make("URIS/TargetFollowing-v0")
    env.reset(seed=0)
    for t in range(1, EPISODE_STEPS + 1):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        assert terminated is False
        assert truncated is (t == EPISODE_STEPS), t
    assert EPISODE_STEPS == 500


def test_max_episode_steps_argument() -> None:
    env = make_raw(max_episode_steps=7)
    env.reset(seed=0)
    flags = [env.step(0)[3] for _ in range(7)]
    assert flags == [False] * 6 + [True]
    with pytest.raises(ValueError, match="max_episode_steps"):
        make_raw(max_episode_steps=0)


def test_reward_inside_and_outside_radius() -> None:
    env = make_raw()
    # at rest, facing away, 0.5 units from the target: one sample of yaw keeps it inside
    env.reset(seed=0, options={"robot_pose": (0.5, 0.0, 0.0), "target": (0.0, 0.0)})
    _, r, *_ = env.step(2)
    assert r == 0.0
    env.reset(seed=0, options={"robot_pose": (1.5, 0.0, 0.0), "target": (0.0, 0.0)})
    _, r, *_ = env.step(2)
    assert r == -1.0
    assert reward(TARGET_RADIUS - 1e-9) == 0.0
    assert reward(TARGET_RADIUS) == -1.0
    assert reward(30.0) == -1.0


def test_reward_uses_distance_after_the_step() -> None:
    env = make_raw()
    # start just outside the circle, facing the target: the step itself brings it inside
    env.reset(seed=0, options={"robot_pose": (1.005, 0.0, math.pi), "target": (0.0, 0.0)})
    _, r, _, _, info = env.step(0)
    assert info["distance"] < TARGET_RADIUS  # the surge force pulled it inside during the sample
    assert r == 0.0


def test_info_keys_and_values() -> None:
    env = make_raw()
    _, info = env.reset(seed=3)
    assert set(info) == INFO_KEYS
    _, _, _, _, info = env.step(0)
    assert set(info) == INFO_KEYS
    assert all(type(v) is float for v in info.values())
    x, y, psi, vx, vpsi = env.state
    assert (info["x"], info["y"], info["psi"], info["v_x"], info["v_psi"]) == (x, y, psi, vx, vpsi)
    assert (info["target_x"], info["target_y"]) == tuple(env.target)
    assert info["distance"] == pytest.approx(math.hypot(env.target[0] - x, env.target[1] - y))
    assert env.state.dtype == np.float64 and env.state.shape == (5,)
    assert env.target.shape == (2,)


def test_step_before_reset_and_bad_actions() -> None:
    env = make_raw()
    with pytest.raises(gym.error.ResetNeeded):
        env.step(0)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(4)
    with pytest.raises(ValueError, match="robot_pose"):
        env.reset(options={"robot_pose": (1.0, 2.0)})
    with pytest.raises(ValueError, match="bogus"):
        env.reset(options={"bogus": 1})


# ------------------------------------------------------------------------------ observations
def test_observation_matches_geometry() -> None:
    env = make_raw()
    rng = np.random.default_rng(1)
    env.reset(seed=1)
    for _ in range(200):
        obs, _, _, _, _ = env.step(int(rng.integers(4)))
        assert obs.dtype == np.float32 and obs.shape == (4,)
        assert env.observation_space.contains(obs)
        x, y, psi, _, _ = env.state
        tx, ty = env.target
        d = math.hypot(tx - x, ty - y)
        bearing = math.atan2(ty - y, tx - x)
        assert obs[0] == pytest.approx(d, rel=1e-6)
        # e equals bearing - psi up to a multiple of 2 pi, and lies in [-pi, pi]
        diff = (obs[1] - (bearing - psi)) / (2 * math.pi)
        assert abs(diff - round(diff)) < 1e-5
        assert -math.pi - 1e-6 <= obs[1] <= math.pi + 1e-6


def test_observation_derivatives_match_finite_differences() -> None:
    rng = np.random.default_rng(7)
    h = 1e-6
    for _ in range(50):
        x, y = rng.uniform(-20, 20, size=2)
        tx, ty = rng.uniform(-20, 20, size=2)
        if math.hypot(tx - x, ty - y) < 2.0:
            continue
        psi = rng.uniform(-math.pi, math.pi)
        vx, vpsi = rng.uniform(-3, 3), rng.uniform(-1.5, 1.5)
        d0, _, d_dot, e_dot = observe(x, y, psi, vx, vpsi, tx, ty)
        # tiny RK4 step forward and backward (central difference)
        fwd = rk4_step(x, y, psi, vx, vpsi, 0.0, 0.0, h, *COEF)
        bwd = rk4_step(x, y, psi, vx, vpsi, 0.0, 0.0, -h, *COEF)
        d1, e1, _, _ = observe(*fwd, tx, ty)
        dm, em, _, _ = observe(*bwd, tx, ty)
        assert d_dot == pytest.approx((d1 - dm) / (2 * h), abs=1e-5)
        assert e_dot == pytest.approx(wrap_angle(e1 - em) / (2 * h), abs=1e-5)
        assert d0 == pytest.approx(math.hypot(tx - x, ty - y))


def test_observation_at_heading_error_pi_stays_in_space() -> None:
    env = make_raw()
    # target straight behind: atan2(0, -1) - 0 = pi, which wraps to -pi
    obs, _ = env.reset(seed=0, options={"robot_pose": (0.0, 0.0, 0.0), "target": (-5.0, 0.0)})
    assert env.observation_space.contains(obs)
    assert obs[1] == pytest.approx(-math.pi)
    obs, _ = env.reset(seed=0, options={"robot_pose": (0.0, 0.0, math.pi - 1e-12), "target": (5.0, 1e-15)})
    assert env.observation_space.contains(obs)
    # at the target itself e_dot stays finite
    obs, _ = env.reset(seed=0, options={"robot_pose": (2.0, 2.0, 0.3), "target": (2.0, 2.0)})
    obs, *_ = env.step(0)
    assert np.all(np.isfinite(obs))


def test_wrap_angle_range() -> None:
    for a in [-1e-20, -math.pi, math.pi, 7.0, -7.0, 3 * math.pi, -math.pi - 1e-16, 100.0, 0.0]:
        w = wrap_angle(a)
        assert -math.pi <= w < math.pi, a
        k = (a - w) / (2 * math.pi)
        assert abs(k - round(k)) < 1e-9
    assert wrap_angle(math.pi) == -math.pi
    assert wrap_angle(0.5) == 0.5
    # exact (no rounding) for angles already inside, and in range at every edge, scalars and arrays alike
    rng = np.random.default_rng(0)
    inside = rng.uniform(-math.pi, math.pi, 1000)
    assert all(wrap_angle(float(a)) == a for a in inside)
    edges = [m * math.pi for m in (-5, -3, -1, 1, 3, 5)]
    near = np.array([np.nextafter(e, d) for e in edges for d in (-np.inf, np.inf)] + edges)
    for a in np.concatenate([near, rng.uniform(-40, 40, 1000)]):
        w = wrap_angle(float(a))
        assert -math.pi <= w < math.pi, a
        assert abs(math.remainder(float(a) - w, 2 * math.pi)) < 1e-12, a


# ----------------------------------------------------------------------------------- dynamics
def test_accelerations_are_eq_10_and_11() -> None:
    ax, bx, gx, dx, ap, bp, gp, dp = -0.3, -0.25, 2.0, 0.1, -0.9, -0.4, 1.7, -0.05
    for vx, vpsi, tx, tp in [(1.2, -0.7, 1.0, -1.0), (-2.0, 0.5, -1.0, 0.0), (0.0, 0.0, 0.3, 0.8)]:
        dvx, dvpsi = accelerations(vx, vpsi, tx, tp, ax, bx, gx, dx, ap, bp, gp, dp)
        assert dvx == pytest.approx(ax * vx + bx * vx * abs(vx) + gx * tx + dx)
        assert dvpsi == pytest.approx(ap * vpsi + bp * vpsi * abs(vpsi) + gp * tp + dp)
    # quadratic damping opposes the motion in both directions
    assert accelerations(-2.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)[0] == pytest.approx(4.0)


def test_rk4_step_against_hand_computed_classical_rk4() -> None:
    ax, bx, gx, dx, ap, bp, gp, dp = COEF
    s0 = np.array([1.0, -2.0, 0.4, 1.5, -0.7])
    tau_x, tau_psi, h = 1.0, -1.0, 0.1

    def f(s: np.ndarray) -> np.ndarray:
        _, _, psi, vx, vpsi = s
        return np.array(
            [
                vx * math.cos(psi),
                vx * math.sin(psi),
                vpsi,
                ax * vx + bx * vx * abs(vx) + gx * tau_x + dx,
                ap * vpsi + bp * vpsi * abs(vpsi) + gp * tau_psi + dp,
            ]
        )

    k1 = f(s0)
    k2 = f(s0 + h / 2 * k1)
    k3 = f(s0 + h / 2 * k2)
    k4 = f(s0 + h * k3)
    expected = s0 + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    got = rk4_step(*s0, tau_x, tau_psi, h, *COEF)
    assert isinstance(got, tuple) and len(got) == 5
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)


def test_rk4_step_wraps_heading() -> None:
    out = rk4_step(0.0, 0.0, math.pi - 0.01, 0.0, 1.0, 0.0, 1.0, SAMPLE_TIME, *COEF)
    assert -math.pi <= out[2] < 0.0


def test_env_step_is_one_rk4_step() -> None:
    env = make_raw()
    env.reset(seed=5)
    for a in [0, 2, 1, 3, 0]:
        before = tuple(float(v) for v in env.state)
        env.step(a)
        expected = rk4_step(*before, *DISCRETE_THRUSTS[a], SAMPLE_TIME, *COEF)
        assert tuple(env.state) == expected


def test_top_speed_is_three() -> None:
    vx_top, vpsi_top = URISCoefficients().top_speeds()
    assert vx_top == pytest.approx(3.0)
    assert vpsi_top == pytest.approx(-1.0 + math.sqrt(6.2))
    # and the integrator reaches it under sustained unit thrust
    s = (0.0, 0.0, 0.0, 0.0, 0.0)
    for _ in range(300):
        s = rk4_step(*s, 1.0, 1.0, SAMPLE_TIME, *COEF)
    assert s[3] == pytest.approx(3.0, abs=1e-6)
    assert s[4] == pytest.approx(vpsi_top, abs=1e-6)


def test_coefficients_dataclass() -> None:
    c = URISCoefficients()
    assert c.as_tuple() == (-0.4, -0.2, 3.0, 0.0, -1.0, -0.5, 2.6, 0.0)
    c2 = c.replace(gamma_x=2.5)
    assert c2.gamma_x == 2.5 and c.gamma_x == 3.0
    with pytest.raises(ValueError, match="beta_psi.*nan"):
        URISCoefficients(beta_psi=float("nan"))
    with pytest.raises(ValueError, match="gamma_x"):
        c.replace(gamma_x=float("inf"))


def test_numba_compiles_the_kernels() -> None:
    numba = pytest.importorskip("numba")
    args = (1.0, -2.0, 3.1, 1.5, -0.7, 1.0, -1.0, SAMPLE_TIME, *COEF)
    assert numba.njit(rk4_step)(*args) == rk4_step(*args)
    assert numba.njit(accelerations)(1.5, -0.7, 1.0, -1.0, *COEF) == accelerations(1.5, -0.7, 1.0, -1.0, *COEF)
    obs_args = (1.0, 2.0, 0.3, 1.2, 0.4, 5.0, -3.0)
    assert numba.njit(observe)(*obs_args) == observe(*obs_args)
    assert numba.njit(wrap_angle)(-1e-20) == wrap_angle(-1e-20)
    assert numba.njit(reward)(0.5) == 0.0 and numba.njit(reward)(1.5) == -1.0


# ------------------------------------------------------------------------- coefficients / args
def test_coefficient_overrides_change_dynamics() -> None:
    def vx_after(env: URISTargetFollowingEnv) -> float:
        env.reset(seed=0, options={"robot_pose": (0.0, 0.0, 0.0), "target": (10.0, 0.0)})
        env.step(0)
        return float(env.state[3])

    default = vx_after(make_raw())
    override = vx_after(make_raw(gamma_x=1.5))
    assert override == pytest.approx(default / 2, rel=0.05)
    assert override != default
    env = make_raw(coefficients=URISCoefficients(gamma_x=1.5))
    assert vx_after(env) == override
    env = make_raw(coefficients={"gamma_x": 1.5})
    assert vx_after(env) == override
    env = gym.make("URIS/TargetFollowing-v0", gamma_x=1.5)
    assert env.unwrapped.coefficients.gamma_x == 1.5
    # overrides apply on top of a given dataclass
    env = make_raw(coefficients=URISCoefficients(alpha_x=-1.0), gamma_x=1.5)
    assert env.coefficients.alpha_x == -1.0 and env.coefficients.gamma_x == 1.5


def test_bad_kwargs_and_protocol_raise_with_names() -> None:
    with pytest.raises(TypeError, match="gamma_z") as info:
        make_raw(gamma_z=1.0)
    assert "gamma_x" in str(info.value)  # lists the allowed names
    with pytest.raises(TypeError, match="foo"):
        make_raw(coefficients={"foo": 1.0})
    with pytest.raises(ValueError, match="spiral") as info:
        gym.make("URIS/TargetFollowing-v0", protocol="spiral")
    assert all(p in str(info.value) for p in PROTOCOLS)
    with pytest.raises(ValueError, match="spiral"):
        sample_start("spiral", np.random.default_rng(0))
    with pytest.raises(ValueError, match="render_mode"):
        make_raw(render_mode="ascii")


# ------------------------------------------------------------------------------- determinism
def rollout(env: gym.Env, seed: int, steps: int = 500) -> tuple[np.ndarray, np.ndarray]:
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    observations, rewards = [obs], []
    for _ in range(steps):
        obs, r, *_ = env.step(env.action_space.sample())
        observations.append(obs)
        rewards.append(r)
    return np.array(observations), np.array(rewards)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_same_seed_same_episode(env_id: str) -> None:
    env = gym.make(env_id)
    o1, r1 = rollout(env, 42)
    o2, r2 = rollout(env, 42)
    np.testing.assert_array_equal(o1, o2)
    np.testing.assert_array_equal(r1, r2)
    o3, _ = rollout(env, 43)
    assert not np.array_equal(o1, o3)


def test_unseeded_resets_continue_the_seeded_stream() -> None:
    a, b = make_raw(), make_raw()
    a.reset(seed=9)
    b.reset(seed=9)
    for _ in range(5):
        assert np.array_equal(a.reset()[0], b.reset()[0])


# --------------------------------------------------------------------------------- protocols
def test_fixed_protocol_start() -> None:
    env = make_raw(protocol="fixed")
    env.reset(seed=0)
    corners = set()
    for _ in range(400):
        _, info = env.reset()
        assert (info["target_x"], info["target_y"]) == (0.0, 0.0)
        assert abs(info["x"]) == ARENA_HALF_WIDTH and abs(info["y"]) == ARENA_HALF_WIDTH
        assert info["v_x"] == 0.0 and info["v_psi"] == 0.0
        assert -math.pi <= info["psi"] < math.pi
        corners.add((info["x"], info["y"]))
    assert corners == {(20.0, 20.0), (-20.0, 20.0), (-20.0, -20.0), (20.0, -20.0)}


def test_random_protocol_start_is_uniform() -> None:
    env = make_raw(protocol="random")
    env.reset(seed=0)
    starts = []
    for _ in range(2000):
        _, info = env.reset()
        starts.append([info["x"], info["y"], info["target_x"], info["target_y"], info["psi"]])
        assert info["v_x"] == 0.0 and info["v_psi"] == 0.0
    starts = np.array(starts)
    pos = starts[:, :4]
    assert np.all(np.abs(pos) <= ARENA_HALF_WIDTH)
    assert np.all(np.abs(pos.mean(axis=0)) < 1.5)
    np.testing.assert_allclose(pos.std(axis=0), 40 / math.sqrt(12), rtol=0.06)
    psi = starts[:, 4]
    assert np.all((psi >= -math.pi) & (psi < math.pi))
    assert abs(psi.mean()) < 0.2
    assert psi.std() == pytest.approx(2 * math.pi / math.sqrt(12), rel=0.06)


def test_chase_protocol_keeps_pose_and_moves_target() -> None:
    env = make_raw(protocol="chase", max_episode_steps=50)
    _, info0 = env.reset(seed=4)
    assert info0["v_x"] == 0.0 and info0["v_psi"] == 0.0
    for _ in range(3):
        done = False
        while not done:
            *_, truncated, info = env.step(0)
            done = truncated
        end_state = env.state.copy()
        end_target = env.target.copy()
        _, new = env.reset()
        np.testing.assert_array_equal(env.state, end_state)  # pose and velocities kept
        assert new["v_x"] == info["v_x"] != 0.0
        assert not np.array_equal(env.target, end_target)
        assert np.all(np.abs(env.target) <= ARENA_HALF_WIDTH)
    # a reset with a seed places the robot afresh, at rest
    _, fresh = env.reset(seed=4)
    assert fresh == info0


def test_reset_options_place_robot_and_target() -> None:
    for protocol in PROTOCOLS:
        env = make_raw(protocol=protocol)
        _, info = env.reset(seed=0, options={"robot_pose": (3.0, -4.0, 0.5), "target": (1.0, 2.0)})
        assert (info["x"], info["y"], info["psi"], info["v_x"], info["v_psi"]) == (3.0, -4.0, 0.5, 0.0, 0.0)
        assert (info["target_x"], info["target_y"]) == (1.0, 2.0)
        _, info = env.reset(options={"target": (5.0, 5.0)})
        assert (info["target_x"], info["target_y"]) == (5.0, 5.0)


# -------------------------------------------------------------------------------- continuous
def test_continuous_env_applies_both_thrusts_together() -> None:
    env = gym.make("URIS/TargetFollowingContinuous-v0")
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    raw = env.unwrapped
    env.reset(seed=0, options={"robot_pose": (0.0, 0.0, 0.0), "target": (10.0, 10.0)})
    env.step(np.array([1.0, -1.0], dtype=np.float32))
    expected = rk4_step(0.0, 0.0, 0.0, 0.0, 0.0, 1.0, -1.0, SAMPLE_TIME, *COEF)
    assert tuple(raw.state) == expected
    assert raw.state[3] > 0.0 and raw.state[4] < 0.0
    # out-of-range thrust is clipped to [-1, 1]
    a = make_raw(continuous=True)
    a.reset(seed=0, options={"robot_pose": (0.0, 0.0, 0.0)})
    a.step(np.array([5.0, -3.0]))
    assert tuple(a.state) == expected
    discrete = gym.make("URIS/TargetFollowing-v0")
    assert discrete.action_space == gym.spaces.Discrete(4)


def test_discrete_actions_mapping() -> None:
    assert DISCRETE_THRUSTS == ((1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0))
    env = make_raw()
    signs = []
    for a in range(4):
        env.reset(seed=0, options={"robot_pose": (0.0, 0.0, 0.0)})
        env.step(a)
        signs.append((np.sign(env.state[3]), np.sign(env.state[4])))
    assert signs == [(1, 0), (-1, 0), (0, 1), (0, -1)]


# --------------------------------------------------------------------------------- rendering
@pytest.fixture
def dummy_video(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")
    pytest.importorskip("pygame")


def test_rgb_array_render_changes_when_robot_moves(dummy_video: None) -> None:
    env = gym.make("URIS/TargetFollowing-v0", render_mode="rgb_array")
    env.reset(seed=0, options={"robot_pose": (0.0, 0.0, 0.0), "target": (10.0, 10.0)})
    first = env.render()
    assert isinstance(first, np.ndarray) and first.dtype == np.uint8
    assert first.ndim == 3 and first.shape[2] == 3
    assert np.array_equal(env.render(), first)  # same state, same image
    for _ in range(20):
        env.step(0)
    moved = env.render()
    assert moved.shape == first.shape
    assert (moved != first).any(axis=2).sum() > 50
    env.close()


def test_human_render_and_no_render_mode(dummy_video: None) -> None:
    env = make_raw(render_mode="human")
    env.reset(seed=0)
    assert env.step(0)[0].shape == (4,)
    assert env.render() is None
    env.close()
    quiet = make_raw()
    quiet.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert quiet.render() is None
