"""Degraded sensing of the URIS envs (``uris_auv.sensing``): hidden rates, sensor noise, target drop-outs.

The sensed observations are reproduced draw by draw from an independent generator seeded alike, so the
documented order of the draws is what is tested; the vector env is checked vehicle by vehicle against scalar
envs, and the fused engine and its specs must refuse what they do not simulate.
"""

from __future__ import annotations

import math
import re
import subprocess
import sys
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, SyncVectorEnv
from uris_auv import ENV_IDS, PursuitController, URISTargetFollowingEnv, URISTargetFollowingVectorEnv, evaluate
from uris_auv.dynamics import observe, wrap_angle
from uris_auv.protocols import sample_start
from uris_auv.sensing import SENSING_DEFAULTS, Sensing, sensing_kwargs

from sb3_olpomdp.errors import UsageError

DEGRADED = {"observe_rates": False, "distance_noise": 0.3, "angle_noise": 0.2, "dropout": 0.25}
NOISY = {"distance_noise": 0.3, "angle_noise": 0.2, "dropout": 0.25}  # rates shown (held in drop-outs too)


def rollout(env: gym.Env, seed: int, steps: int, action_seed: int = 0) -> tuple[list[np.ndarray], list[dict]]:
    """Observations and infos of ``steps`` steps of random actions from ``reset(seed=seed)`` (no autoreset)."""
    obs, info = env.reset(seed=seed)
    env.action_space.seed(action_seed)
    observations, infos = [obs], [info]
    for _ in range(steps):
        obs, _, _, _, info = env.step(env.action_space.sample())
        observations.append(obs)
        infos.append(info)
    return observations, infos


def true_inputs(info: dict) -> tuple[float, float, float, float]:
    return observe(*(info[k] for k in ("x", "y", "psi", "v_x", "v_psi", "target_x", "target_y")))


# --------------------------------------------------------------------------------------------- off
def test_defaults_are_the_papers_observation_bit_for_bit() -> None:
    plain, explicit = URISTargetFollowingEnv(), URISTargetFollowingEnv(**SENSING_DEFAULTS)
    assert not explicit.sensing.degraded and explicit.observation_space == plain.observation_space
    a, _ = rollout(plain, 3, 300)
    b, infos = rollout(explicit, 3, 300)
    for u, v, info in zip(a, b, infos):
        assert u.tobytes() == v.tobytes() == np.array(true_inputs(info), dtype=np.float32).tobytes()
    # no draw: the generator is where the start left it
    state = explicit.np_random.bit_generator.state
    explicit.step(0)
    assert explicit.np_random.bit_generator.state == state


# ---------------------------------------------------------------------------------------- each option
def test_hidden_rates_give_d_and_e_only() -> None:
    hidden = URISTargetFollowingEnv(observe_rates=False)
    assert hidden.observation_space.shape == (2,)
    assert hidden.observation_space.low.tolist() == [0.0, np.float32(-math.pi)]
    a, _ = rollout(URISTargetFollowingEnv(), 5, 200)
    b, _ = rollout(hidden, 5, 200)
    for u, v in zip(a, b):
        assert v.shape == (2,) and v.tobytes() == u[:2].tobytes()


@pytest.mark.parametrize("kwargs", [NOISY, DEGRADED, {"distance_noise": 0.5}, {"angle_noise": 4.0}, {"dropout": 0.5}])
def test_observations_follow_the_documented_draws(kwargs: dict) -> None:
    """Reproduce every observation from an independent generator seeded alike: start, then per reset z_d, z_e,
    per step u (drop-out), z_d, z_e, each only if its option is on."""
    seed, steps = 17, 400
    env = URISTargetFollowingEnv(protocol="random", **kwargs)
    observations, infos = rollout(env, seed, steps)
    sensing = Sensing(**kwargs)
    rng, _ = seeding.np_random(seed)
    sample_start("random", rng)
    last, held = None, 0
    for t, (obs, info) in enumerate(zip(observations, infos)):
        d, e, d_dot, e_dot = true_inputs(info)
        seen = t == 0 or sensing.dropout == 0 or rng.random() >= sensing.dropout
        if sensing.distance_noise:
            d = max(d + sensing.distance_noise * rng.standard_normal(), 0.0)
        if sensing.angle_noise:
            e = wrap_angle(e + sensing.angle_noise * rng.standard_normal())
        expected = np.array((d, e, d_dot, e_dot)[: sensing.obs_dim], dtype=np.float32) if seen else last
        held += not seen
        assert obs.tobytes() == expected.tobytes(), t
        assert env.observation_space.contains(obs)
        last = expected
    if sensing.dropout:
        # the fraction of drop-outs is q, within 5 standard errors
        assert abs(held / steps - sensing.dropout) < 5 * math.sqrt(sensing.dropout * (1 - sensing.dropout) / steps)


def test_noise_has_the_given_standard_deviations() -> None:
    sigma_d, sigma_e, n = 0.4, 0.3, 4000
    env = URISTargetFollowingEnv(protocol="fixed", distance_noise=sigma_d, angle_noise=sigma_e)
    observations, infos = rollout(env, 1, n)
    true = np.array([true_inputs(info) for info in infos])
    obs = np.array(observations, dtype=np.float64)
    far = true[:, 0] > 5 * sigma_d  # no clipping at d = 0 there
    dd = obs[far, 0] - true[far, 0]
    de = np.array([wrap_angle(a - b) for a, b in zip(obs[:, 1], true[:, 1])])
    for residual, sigma in ((dd, sigma_d), (de, sigma_e)):
        m = len(residual)
        assert abs(residual.mean()) < 5 * sigma / math.sqrt(m)
        assert abs(residual.std() - sigma) < 5 * sigma / math.sqrt(2 * m)  # the sample std's standard error
    np.testing.assert_array_equal(obs[:, 2:], np.array(true[:, 2:], dtype=np.float32))  # rates exact


def test_dropout_holds_the_whole_last_observation_and_resets_see() -> None:
    env = gym.make("URIS/TargetFollowing-v0", dropout=0.9, max_episode_steps=50)
    obs, _ = env.reset(seed=2)
    previous, held = obs, 0
    for _ in range(3):
        done = False
        while not done:
            obs, _, _, done, info = env.step(0)
            if obs.tobytes() == previous.tobytes():
                held += 1
            else:  # a sighting: the exact inputs (no noise here)
                assert obs.tobytes() == np.array(true_inputs(info), dtype=np.float32).tobytes()
            previous = obs
        obs, info = env.reset()  # always a sighting, even at q = 0.9
        assert obs.tobytes() == np.array(true_inputs(info), dtype=np.float32).tobytes()
        previous = obs
    assert held > 100  # ~135 of 150 steps


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_every_id_takes_the_kwargs_and_passes_the_checkers(env_id: str) -> None:
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    for kwargs in (DEGRADED, NOISY):
        env = gym.make(env_id, **kwargs)
        assert env.unwrapped.sensing == Sensing(**kwargs)
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=".*infinity.*")  # d_dot, e_dot are unbounded
            check_env(env.unwrapped)
            sb3_check_env(env.unwrapped, warn=True)
        a, _ = rollout(env, 4, 120)
        b, _ = rollout(env, 4, 120)
        c, _ = rollout(env, 5, 120)
        assert all(u.tobytes() == v.tobytes() for u, v in zip(a, b))  # same seed, same episode
        assert any(u.tobytes() != v.tobytes() for u, v in zip(a, c))
        vec = gym.make_vec(env_id, 2, vectorization_mode="vector_entry_point", **kwargs)
        assert vec.single_observation_space == env.observation_space
    env = gym.make("URIS/TargetFollowing-v0", protocol="chase", **DEGRADED)  # the protocol= route
    assert env.unwrapped.protocol == "chase" and env.observation_space.shape == (2,)


BAD = [
    ("observe_rates", "yes", "True or False"),
    ("observe_rates", 1, "True or False"),
    ("observe_rates", None, "True or False"),
    ("distance_noise", -0.1, "finite standard deviation >= 0"),
    ("distance_noise", math.nan, "finite standard deviation >= 0"),
    ("distance_noise", math.inf, "finite standard deviation >= 0"),
    ("distance_noise", "0.1", "finite standard deviation >= 0"),
    ("angle_noise", -1, "finite standard deviation >= 0"),
    ("angle_noise", True, "finite standard deviation >= 0"),
    ("dropout", 1.0, r"probability in \[0, 1\)"),
    ("dropout", -0.1, r"probability in \[0, 1\)"),
    ("dropout", math.nan, r"probability in \[0, 1\)"),
    ("dropout", False, r"probability in \[0, 1\)"),
]


@pytest.mark.parametrize(("name", "value", "allowed"), BAD)
def test_bad_values_are_refused_naming_kwarg_value_and_what_is_allowed(name: str, value, allowed: str) -> None:
    pattern = f"{name} must be .*{allowed}.*got {re.escape(repr(value))}"
    for make in (
        lambda: URISTargetFollowingEnv(**{name: value}),
        lambda: URISTargetFollowingVectorEnv(2, **{name: value}),
        lambda: gym.make("URIS/TargetFollowingChase-v0", **{name: value}),
    ):
        with pytest.raises(ValueError, match=pattern):
            make()


# ------------------------------------------------------------------------------------- the vector env
@pytest.mark.parametrize("kernels", ["scalar", "array"])
@pytest.mark.parametrize("mode", list(AutoresetMode))
@pytest.mark.parametrize("kwargs", [NOISY, DEGRADED])
def test_vector_env_lanes_are_scalar_envs(kwargs: dict, mode: AutoresetMode, kernels: str) -> None:
    """Vehicle i is the scalar env seeded s + i, through every autoreset mode and a partial reset: exactly with
    the scalar kernels, to float32 rounding with the array kernels (NumPy's cos/atan2 vs libm's)."""
    n, horizon = 3, 20
    sync = SyncVectorEnv(
        [lambda: URISTargetFollowingEnv(protocol="chase", max_episode_steps=horizon, **kwargs) for _ in range(n)],
        autoreset_mode=mode,
    )
    vector = URISTargetFollowingVectorEnv(
        n, protocol="chase", max_episode_steps=horizon, autoreset_mode=mode, kernels=kernels, **kwargs
    )
    assert vector.observation_space == sync.observation_space

    def same(a, b, where):
        if kernels == "scalar":
            np.testing.assert_array_equal(a, b, err_msg=where)
        else:  # float32 observations of values equal to ~1e-15: one float32 ulp at most
            np.testing.assert_allclose(a, b, rtol=2e-7, atol=1e-6, err_msg=where)

    same(vector.reset(seed=5)[0], sync.reset(seed=5)[0], "reset")
    rng = np.random.default_rng(5)
    for t in range(70):
        if t == 7:  # a partial reset: the others keep their last observation, as SyncVectorEnv's sub-envs do
            mask = np.array([False, True, False])
            same(vector.reset(options={"reset_mask": mask.copy()})[0], sync.reset(options={"reset_mask": mask})[0], t)
        actions = rng.integers(0, 4, n)
        out_vector, out_sync = vector.step(actions), sync.step(actions)
        same(out_vector[0], out_sync[0], f"step {t}")
        np.testing.assert_array_equal(out_vector[1], out_sync[1])
        np.testing.assert_array_equal(out_vector[3], out_sync[3])
        if "final_obs" in out_sync[4]:
            for i in np.flatnonzero(out_sync[4]["_final_obs"]):
                same(out_vector[4]["final_obs"][i], out_sync[4]["final_obs"][i], f"final obs {t}")
        if mode is AutoresetMode.DISABLED and out_sync[3].any():
            mask = out_sync[3].copy()
            same(vector.reset(options={"reset_mask": mask.copy()})[0], sync.reset(options={"reset_mask": mask})[0], t)


def test_vector_env_defaults_draw_nothing() -> None:
    vector = URISTargetFollowingVectorEnv(2, kernels="scalar", **SENSING_DEFAULTS)
    vector.reset(seed=0)
    states = [rng.bit_generator.state for rng in vector.np_random]
    vector.step(np.zeros(2, dtype=np.int64))
    assert [rng.bit_generator.state for rng in vector.np_random] == states


# ------------------------------------------------------------------------------ who reads the observation
def test_pursuit_controller_needs_the_rates_and_copes_with_noise() -> None:
    with pytest.raises(ValueError, match="needs the rates.*observe_rates=False"):
        evaluate("URIS/TargetFollowingFixed-v0", PursuitController(), 1, 0, observe_rates=False)
    with pytest.raises(ValueError, match="needs the rates"):
        PursuitController()(np.zeros(2, dtype=np.float32))
    returns = evaluate("URIS/TargetFollowingFixed-v0", PursuitController(), 10, 0, **NOISY)
    assert returns.mean() > -200  # still reaches the target (about -120; never reaching it scores -500)


def test_fused_engine_refuses_degraded_sensing() -> None:
    from sb3_olpomdp.harness.run.fused import engine_config

    for kwargs in ({"dropout": 0.1}, {"observe_rates": True}):  # even at its default: the engine has no sensor
        with pytest.raises(ValueError, match=f"engine 'fused' takes no sensing env_kwargs .*{re.escape(str(kwargs))}"):
            engine_config("URIS/TargetFollowing-v0", {"gamma_x": 2.5, **kwargs}, {})
    assert engine_config("URIS/TargetFollowing-v0", {"gamma_x": 2.5}, {}).task.coefficients.gamma_x == 2.5
    assert sensing_kwargs({"dropout": 0.0, "observe_rates": False, "gamma_x": 1.0}) == {
        "observe_rates": False,
        "dropout": 0.0,
    }


def _spec(**changes) -> dict:
    return {
        "name": "t",
        "env": "URIS/TargetFollowing-v0",
        "algos": ["olpomdp"],
        "engine": {"olpomdp": "fused"},
        "seeds": 1,
        "n_timesteps": 2000,
        "eval": {"freq": 1000, "n_episodes": 1},
        "threshold": -400,
        **changes,
    }


def test_fused_specs_refuse_degraded_sensing(tmp_path: Path) -> None:
    from sb3_olpomdp.harness.spec.checks import fused_available
    from sb3_olpomdp.harness.spec.comparison import parse_spec

    if not fused_available():
        pytest.skip("this install has no fused engine")
    assert parse_spec(_spec(env_kwargs={"gamma_x": 2.5})).algos[0].engine == "fused"
    with pytest.raises(UsageError, match="engine 'fused' takes no sensing env_kwargs.*angle_noise"):
        parse_spec(_spec(env_kwargs={"angle_noise": 0.1}))
    grid = {"grid": {"env_kwargs.observe_rates": [True, False]}}
    with pytest.raises(UsageError, match="engine 'fused' takes no sensing env_kwargs.*observe_rates"):
        parse_spec(_spec(**grid))
    multirun = {
        "name": "m",
        "env": "URIS/TargetFollowingFixed-v0",
        "algos": ["olpomdp"],
        "seeds": [2],
        "multirun": {"runs": 2, "episodes": 100, "bin": 50},
        "env_kwargs": {"dropout": 0.0},
    }
    with pytest.raises(UsageError, match="engine 'fused' takes no sensing env_kwargs.*dropout"):
        parse_spec(multirun)
    assert parse_spec(_spec(engine={"olpomdp": "sb3"}, env_kwargs={"angle_noise": 0.1})).algos[0].engine == "sb3"
    path = tmp_path / "spec.yml"
    path.write_text(yaml.safe_dump(_spec(env_kwargs={"observe_rates": False})))
    proc = subprocess.run(
        [sys.executable, "-m", "sb3_olpomdp.cli", "compare", str(path), "--out", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "takes no sensing env_kwargs" in proc.stderr and "Traceback" not in proc.stderr
