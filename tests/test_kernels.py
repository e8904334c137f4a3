"""The compiled step (``sb3_olpomdp.kernels``): the same learner as the NumPy closed form, every update visible
through the torch policy as it happens, line 8's finite test, and numba's on-disk cache of the kernels, also
where neither the package's directory nor ``HOME`` can take it.

The Table 1 and autograd checks of both implementations are in ``test_olpomdp_update.py``.
"""

from __future__ import annotations

import os
import stat
import subprocess
import sys
import tempfile

import numpy as np
import pytest
import torch as th
import uris_auv  # noqa: F401  (registers the URIS ids)
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.envs import IdentityEnvMultiBinary, IdentityEnvMultiDiscrete

from sb3_olpomdp import OLPOMDP
from sb3_olpomdp.score_function import KERNELS_ENV, ClosedFormScore, CompiledScore

numba = pytest.importorskip("numba")

from sb3_olpomdp import kernels, numba_cache  # noqa: E402


def test_sgd_step_is_line_8_and_moves_nothing_when_the_step_is_not_finite():
    rng = np.random.default_rng(0)
    theta = rng.normal(0, 1, 50).astype(np.float32)
    traces = rng.normal(0, 1, (3, 50)).astype(np.float32)
    signal = np.array([1.0, -0.5, 2.0], np.float32)
    delta = np.empty_like(theta)
    expected = theta.astype(np.float64) + 1e-2 * (signal.astype(np.float64) @ traces)  # eq. (7) over envs
    assert kernels.sgd_step(theta, traces, signal, 1e-2, delta)
    np.testing.assert_allclose(theta, expected, rtol=0, atol=1e-6)
    huge = np.full(50, 3e38, np.float32)  # theta + delta overflows although delta is finite
    cases = [(theta, [np.nan, 0, 0]), (theta, [0, np.inf, 0]), (huge, [1e38, 0, 0])]
    for params, bad in cases:
        before = params.copy()
        assert not kernels.sgd_step(params, np.abs(traces), np.array(bad, np.float32), 1.0, delta)
        np.testing.assert_array_equal(params, before)


@numba.njit(error_model="numpy")
def _tanh_of(x: np.ndarray) -> np.ndarray:
    out = np.empty_like(x)
    for i in range(x.shape[0]):
        out[i] = kernels._tanh(x[i])
    return out


def test_tanh_is_the_correctly_rounded_float32_tanh():
    """The hidden units' tanh (eq. 12) without a library call: float64 tanh rounded to float32, on uniform
    arguments across the whole range, normal ones, tiny ones down to subnormals, and the special values."""
    rng = np.random.default_rng(0)
    x = np.concatenate(
        [rng.uniform(-12, 12, 1_000_000), rng.normal(0, 1, 1_000_000), 10.0 ** rng.uniform(-45, 1.1, 1_000_000)]
    ).astype(np.float32)
    x = np.concatenate([x, -x[-100_000:], np.array([0.0, -0.0, 9.0, 9.1, 10.0, np.inf, -np.inf], np.float32)])
    expected = np.tanh(x.astype(np.float64)).astype(np.float32)
    got = _tanh_of(x)
    np.testing.assert_array_equal(got, expected)
    assert np.array_equal(np.signbit(got), np.signbit(expected))  # odd: -0.0 stays -0.0
    assert np.isnan(_tanh_of(np.array([np.nan], np.float32))[0])


class Snapshots(BaseCallback):
    """The parameters as ``policy.state_dict()`` shows them after every env step, the actions and rewards."""

    def __init__(self) -> None:
        super().__init__()
        self.params: list[np.ndarray] = []
        self.actions: list[np.ndarray] = []
        self.rewards: list[np.ndarray] = []

    def _on_step(self) -> bool:
        state = self.model.policy.state_dict()
        names = [name for name, _ in self.model.policy.named_parameters()]
        self.params.append(th.cat([state[name].reshape(-1) for name in names]).numpy().copy())
        self.actions.append(np.array(self.locals["actions"]))
        self.rewards.append(np.array(self.locals["rewards"]))
        return True


#: (env, step size, env steps): the Gaussian's positive feedback grows rounding differences with alpha * steps,
#: so it takes the update tests' smaller settings
ENVS = {
    "Discrete": ("CartPole-v1", 1e-2, 200),
    "Box": ("URIS/TargetFollowingContinuous-v0", 1e-3, 100),
    "MultiDiscrete": (lambda: IdentityEnvMultiDiscrete(3), 1e-2, 200),
    "MultiBinary": (lambda: IdentityEnvMultiBinary(3), 1e-2, 200),
}


@pytest.mark.parametrize("env_id, alpha, steps", ENVS.values(), ids=ENVS.keys())
def test_compiled_and_numpy_closed_forms_are_the_same_learner_step_by_step(env_id, alpha, steps, monkeypatch):
    """Same seed: the same actions at every step (Gaussian ones to float32 rounding), and after every step the same
    parameters, read by a callback through ``policy.state_dict()``: the compiled update moves the torch parameters
    themselves."""
    runs = {}
    for implementation in ("numba", "numpy"):
        monkeypatch.setenv(KERNELS_ENV, implementation)
        model = OLPOMDP(
            "MlpPolicy",
            make_vec_env(env_id, n_envs=2, seed=5),
            learning_rate=alpha,
            beta=0.9,
            seed=5,
            policy_kwargs=dict(net_arch=[16, 8]),
        )
        snapshots = Snapshots()
        model.learn(steps, callback=snapshots)
        assert type(model._score) is (CompiledScore if implementation == "numba" else ClosedFormScore)
        runs[implementation] = snapshots, model
    (compiled, model), (numpy_path, _) = runs["numba"], runs["numpy"]
    assert len(compiled.params) == steps // 2
    # every update shows at the step it is made: theta moves exactly at the steps with a reward (eq. 7)
    moved = np.abs(np.diff(compiled.params, axis=0)).max(axis=1) > 0
    rewarded = np.abs(np.array(compiled.rewards[1:])).max(axis=1) > 0
    assert rewarded.any() and np.array_equal(moved, rewarded)
    np.testing.assert_array_equal(compiled.params[-1], model.policy.parameters_to_vector())
    for step, (a, b) in enumerate(zip(compiled.actions, numpy_path.actions)):  # Gaussian ones: o's rounding
        tol = dict(rtol=1e-6, atol=1e-6) if a.dtype.kind == "f" else dict(rtol=0, atol=0)
        np.testing.assert_allclose(a, b, **tol, err_msg=f"step {step}")
    for step, (a, b) in enumerate(zip(compiled.params, numpy_path.params)):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-6, err_msg=f"step {step}")


def test_a_kernels_setting_other_than_numba_or_numpy_is_a_value_error_naming_it(monkeypatch):
    monkeypatch.setenv(KERNELS_ENV, "fast")
    model = OLPOMDP("MlpPolicy", "CartPole-v1", seed=0)
    with pytest.raises(ValueError, match=r"SB3_OLPOMDP_KERNELS='fast' is not allowed: use 'numba' .* or 'numpy'"):
        model.learn(8)


def test_same_seed_same_parameters_with_eight_envs():
    """Determinism of the compiled path at SB3's default [64, 64] with 8 envs: bit for bit under one seed."""
    params = []
    for seed in (3, 3, 4):
        model = OLPOMDP("MlpPolicy", make_vec_env("CartPole-v1", n_envs=8, seed=seed), seed=seed)
        model.learn(800)
        assert type(model._score) is CompiledScore
        params.append(model.policy.parameters_to_vector())
    np.testing.assert_array_equal(params[0], params[1])
    assert not np.array_equal(params[0], params[2])


def test_the_temp_dir_cache_is_declined_when_others_can_write_to_it(tmp_path, monkeypatch):
    """numba loads code from its cache: a root that others can write to is not used."""
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    root = numba_cache.cache_root()
    assert root.startswith(str(tmp_path))
    assert numba_cache.TempDirCacheLocator.from_function(kernels.sgd_step.py_func, kernels.__file__) is not None
    assert stat.S_IMODE(os.stat(root).st_mode) & 0o077 == 0
    os.chmod(root, 0o777)
    assert numba_cache.TempDirCacheLocator.from_function(kernels.sgd_step.py_func, kernels.__file__) is None


LEARN = """
from sb3_olpomdp import OLPOMDP, kernels
OLPOMDP("MlpPolicy", "CartPole-v1", seed=0).learn(16)
stats = kernels.softmax_score.stats
print(stats.cache_path, sum(stats.cache_hits.values()), sum(stats.cache_misses.values()))
"""


@pytest.mark.skipif(not hasattr(numba.config, "CACHE_LOCATOR_CLASSES"), reason="numba < 0.61: no locator setting")
def test_kernels_are_cached_under_the_temp_dir_when_nothing_else_is_writable(tmp_path):
    """Two fresh interpreters with ``HOME`` empty and numba's other locators off (as when the package's
    ``__pycache__`` and ``~/.cache`` cannot be written: as root, permissions cannot make them so): the first
    compiles the kernels into the temp dir, the second loads them from there."""
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "XDG_CACHE_HOME")}
    env.update(HOME="", TMPDIR=str(tmp_path))
    env["NUMBA_CACHE_LOCATOR_CLASSES"] = "sb3_olpomdp.numba_cache.TempDirCacheLocator"
    outputs = []
    for _ in range(2):
        out = subprocess.run([sys.executable, "-c", LEARN], env=env, capture_output=True, text=True, check=True)
        path, hits, misses = out.stdout.split()
        outputs.append((path, int(hits), int(misses)))
    (path, hits, misses), (path_again, hits_again, misses_again) = outputs
    assert path.startswith(str(tmp_path)) and path_again == path
    assert misses > 0 and hits == 0  # compiled
    assert hits_again > 0 and misses_again == 0  # loaded
    assert any(name.endswith(".nbi") for name in os.listdir(path))
