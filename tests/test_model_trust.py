"""A model zip runs no code on ``OLPOMDP.load`` unless the caller trusts it, and what it holds is checked as
``OLPOMDP(...)`` checks its arguments.

SB3's ``save`` pickles every value that is not JSON (``:serialized:`` entries) and its ``load`` unpickles them.
OLPOMDP's ``save`` writes its own values as tagged JSON (``sb3_olpomdp.model_file``); its ``load`` refuses
pickled entries before unpickling anything unless ``trust_pickled=True`` or ``custom_objects`` replaces them.
The zips here are real: saved by OLPOMDP and PPO, then edited as an attacker would edit them.
"""

from __future__ import annotations

import base64
import json
import pathlib
import pickle
import tracemalloc
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch as th
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.envs import BitFlippingEnv, IdentityEnvMultiDiscrete
from stable_baselines3.common.utils import LinearSchedule

from sb3_olpomdp import OLPOMDP


def theta_of(model: OLPOMDP) -> np.ndarray:
    return th.cat([p.detach().reshape(-1) for p in model.policy.parameters()]).numpy().copy()


def raw_data(path: Path) -> dict[str, Any]:
    with zipfile.ZipFile(path) as archive:
        return json.loads(archive.read("data"))


def rewrite(src: Path, dst: Path, **entries: Any) -> Path:
    """A copy of the zip ``src`` whose ``data`` has ``entries`` (raw JSON values) in place of its own."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for name in zin.namelist():
            content = zin.read(name)
            if name == "data":
                content = json.dumps({**json.loads(content), **entries}).encode()
            zout.writestr(name, content)
    return dst


class _Touch:
    """A pickle that creates ``path`` when it is unpickled: what a hostile zip would do, harmlessly."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def __reduce__(self):  # noqa: ANN204
        return pathlib.Path.touch, (self.path,)


def pickled_payload(path: Path, **described: Any) -> dict[str, Any]:
    """A ``:serialized:`` entry as SB3 writes it (base64 cloudpickle), whose unpickling creates ``path``."""
    return {
        ":type:": "<class 'function'>",
        ":serialized:": base64.b64encode(pickle.dumps(_Touch(path))).decode(),
        **described,
    }


def serialized(data: dict[str, Any]) -> list[str]:
    return [k for k, v in data.items() if isinstance(v, dict) and ":serialized:" in v]


MODELS = {
    "paper": lambda: OLPOMDP("MlpPolicy", "CartPole-v1", learning_rate=1e-3, policy_kwargs=dict(net_arch=[3]), seed=0),
    "adam_olgarb": lambda: OLPOMDP(
        "MlpPolicy",
        make_vec_env("CartPole-v1", n_envs=2, seed=0),
        step_rule="adam",
        baseline="average",
        step_rule_kwargs=dict(eps=1e-6),
        seed=0,
    ),
    "torch_optimizer": lambda: OLPOMDP(
        "MlpPolicy",
        "Pendulum-v1",
        learning_rate=LinearSchedule(1e-3, 1e-5, 0.5),
        seed=0,
        policy_kwargs=dict(
            net_arch=dict(pi=[8]),
            activation_fn=th.nn.ReLU,
            optimizer_class=th.optim.AdamW,
            optimizer_kwargs=dict(betas=(0.9, 0.99), weight_decay=1e-4),
        ),
    ),
    "dict_obs": lambda: OLPOMDP("MultiInputPolicy", BitFlippingEnv(n_bits=4), step_rule="rmsprop", seed=0),
    "multi_discrete": lambda: OLPOMDP("MlpPolicy", IdentityEnvMultiDiscrete(dim=3), seed=0),
}


@pytest.mark.parametrize("name", list(MODELS))
def test_our_save_pickles_nothing_and_loads_without_a_flag(name, tmp_path):
    model = MODELS[name]().learn(300)
    model.save(tmp_path / "m.zip")
    assert serialized(raw_data(tmp_path / "m.zip")) == []
    loaded = OLPOMDP.load(tmp_path / "m.zip")
    np.testing.assert_array_equal(theta_of(loaded), theta_of(model))
    np.testing.assert_array_equal(loaded.traces, model.traces)
    assert loaded._rng.bit_generator.state == model._rng.bit_generator.state
    assert loaded.observation_space == model.observation_space and loaded.action_space == model.action_space
    assert type(loaded.policy) is type(model.policy) and loaded.policy_kwargs == model.policy_kwargs
    assert list(loaded.ep_info_buffer) == list(model.ep_info_buffer)
    for progress in (1.0, 0.7, 0.1):
        assert loaded.lr_schedule(progress) == model.lr_schedule(progress)
    if model._step_rule is not None:
        assert type(loaded._step_rule) is type(model._step_rule)
        for key in ("m", "v", "t"):
            if hasattr(model._step_rule, key):
                np.testing.assert_array_equal(getattr(loaded._step_rule, key), getattr(model._step_rule, key))
    else:
        assert type(loaded.policy.optimizer) is type(model.policy.optimizer)
    obs = model.observation_space.sample()
    assert np.array_equal(loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0])


def test_a_schedule_function_is_pickled_and_needs_trust_or_custom_objects(tmp_path):
    OLPOMDP("MlpPolicy", "CartPole-v1", learning_rate=lambda p: 1e-3 * p, seed=0).save(tmp_path / "m.zip")
    assert serialized(raw_data(tmp_path / "m.zip")) == ["learning_rate"]
    with pytest.raises(
        ValueError,
        match=r"m\.zip'\): the zip holds pickled entries \['learning_rate'\].*nothing was "
        r"unpickled.*trust_pickled=True.*custom_objects=\{'learning_rate': \.\.\.\}",
    ) as err:
        OLPOMDP.load(tmp_path / "m.zip")
    assert "\n" not in str(err.value)
    assert OLPOMDP.load(tmp_path / "m.zip", trust_pickled=True).lr_schedule(0.5) == pytest.approx(5e-4)
    assert OLPOMDP.load(tmp_path / "m.zip", custom_objects={"learning_rate": 2e-3}).lr_schedule(0.5) == 2e-3


def test_a_pickle_that_would_run_code_is_refused_before_it_is_unpickled(tmp_path):
    OLPOMDP("MlpPolicy", "CartPole-v1", seed=0).save(tmp_path / "clean.zip")
    marker = tmp_path / "pwned"
    hostile = rewrite(tmp_path / "clean.zip", tmp_path / "hostile.zip", learning_rate=pickled_payload(marker))
    with pytest.raises(ValueError, match=r"pickled entries \['learning_rate'\]"):
        OLPOMDP.load(hostile)
    with pytest.raises(ValueError, match="pickled entries"):
        OLPOMDP.load(hostile, custom_objects={"beta": 0.5})  # replacing another entry is no trust in this one
    assert not marker.exists()
    assert OLPOMDP.load(hostile, custom_objects={"learning_rate": 1e-3}).learning_rate == 1e-3
    assert not marker.exists()
    with pytest.raises(ValueError):  # trusted, it runs (and the learning_rate it gives is None: refused next)
        OLPOMDP.load(hostile, trust_pickled=True)
    assert marker.exists()  # the payload is live: the refusals above are what kept it from running


def test_a_zip_saved_by_ppo_is_refused_as_another_algorithms_before_unpickling(tmp_path):
    PPO("MlpPolicy", "CartPole-v1", n_steps=64, batch_size=64, seed=0).save(tmp_path / "ppo.zip")
    described = {k: v for k, v in raw_data(tmp_path / "ppo.zip")["policy_class"].items() if not k.startswith(":")}
    marker = tmp_path / "pwned"
    hostile = rewrite(tmp_path / "ppo.zip", tmp_path / "hostile.zip", policy_class=pickled_payload(marker, **described))
    for path in (tmp_path / "ppo.zip", hostile):
        with pytest.raises(ValueError, match=r"saved by another algorithm .*ActorCriticPolicy.*PPO\.load") as err:
            OLPOMDP.load(path)
        assert "\n" not in str(err.value)
    assert not marker.exists()


def _refusal_and_peak(path, match: str) -> tuple[str, int]:
    """``OLPOMDP.load(path)``'s ValueError (matching ``match``) and the peak of memory it allocated meanwhile."""
    tracemalloc.start()
    try:
        with pytest.raises(ValueError, match=match) as err:
            OLPOMDP.load(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return str(err.value), peak


@pytest.mark.parametrize(
    "entry, value, match",
    [
        (
            "policy_kwargs",
            {"activation_fn": {":olpomdp:": "class", "name": "posix.system"}},
            r"'policy_kwargs' does not decode: class 'posix\.system' is not one a saved model may name",
        ),
        (
            "traces",
            {":olpomdp:": "ndarray", "dtype": "<f4", "shape": [10**9, 10**6], "data": ""},
            r"'traces' does not decode: array of shape \[1000000000, 1000000\] .* holds 0 bytes",
        ),
        ("traces", {":olpomdp:": "ndarray", "dtype": "|O", "shape": [1], "data": ""}, r"dtype object is not allowed"),
        ("_rng", {":olpomdp:": "generator", "state": {"bit_generator": "os.system"}}, r"bit generator 'os\.system'"),
        (
            "_step_rule",
            {":olpomdp:": "step_rule", "name": "adam", "kwargs": {}, "arrays": {}, "t": 0},
            r"step rule 'adam' keeps \['m', 'v'\]",
        ),
        (
            "learning_rate",
            {":olpomdp:": "FloatSchedule", "value_schedule": {":olpomdp:": "class", "name": "x"}},
            r"FloatSchedule of .* must wrap",
        ),
    ],
)
def test_a_tagged_entry_that_is_not_what_it_claims_is_refused_naming_it(entry, value, match, tmp_path):
    OLPOMDP("MlpPolicy", "CartPole-v1", step_rule="adam", seed=0).save(tmp_path / "clean.zip")
    edited = rewrite(tmp_path / "clean.zip", tmp_path / "edited.zip", **{entry: value})
    message, peak = _refusal_and_peak(edited, match)
    assert "\n" not in message and "edited.zip" in message
    assert peak < 64 * 2**20  # nothing big was allocated on the file's word


@pytest.mark.parametrize(
    "entries, match",
    [
        (dict(beta=1e300), r"beta=1e\+300 is not allowed: the trace discount must be a number in \[0, 1\)"),
        (dict(step_rule="../../etc/passwd"), r"step_rule='\.\./\.\./etc/passwd' is not allowed: choose one of"),
        (dict(step_rule_kwargs={"beta1": 7}), r"step_rule_kwargs=\{'beta1': 7\} is not allowed .*beta1 must be"),
        (dict(learning_rate=-1.0), r"learning_rate=-1\.0 is not allowed"),
        (dict(baseline="os.system"), r"baseline='os\.system' is not allowed"),
        (dict(closed_form="yes"), r"closed_form='yes' is not allowed"),
        (dict(policy_kwargs={"net_arch": [-3]}), r"net_arch=\[-3\] is not allowed"),
        (dict(n_envs=0), r"n_envs=0 is not allowed: it must be a whole number >= 1"),
        (dict(n_envs="8"), r"n_envs='8' is not allowed"),
        (
            dict(n_envs=10**15),
            r"n_envs=1000000000000000 is not allowed with 37 parameters: the traces would need "
            r".* GiB, more than this machine's",
        ),
    ],
)
def test_load_checks_the_hyperparameters_it_reads_as_init_checks_its_arguments(entries, match, tmp_path):
    OLPOMDP("MlpPolicy", "CartPole-v1", step_rule="adam", policy_kwargs=dict(net_arch=[5]), seed=0).save(
        tmp_path / "clean.zip"
    )
    edited = rewrite(tmp_path / "clean.zip", tmp_path / "edited.zip", **entries)
    message, peak = _refusal_and_peak(edited, match)
    assert "\n" not in message and message.startswith(f"OLPOMDP.load({str(edited)!r}): ")
    assert peak < 64 * 2**20  # refused before the traces (113 TiB for the absurd n_envs) were asked for


def test_load_checks_the_attributes_it_is_asked_to_change(tmp_path):
    OLPOMDP("MlpPolicy", "CartPole-v1", seed=0).save(tmp_path / "m.zip")
    with pytest.raises(ValueError, match=r"beta=2\.0 is not allowed"):
        OLPOMDP.load(tmp_path / "m.zip", beta=2.0)
    assert OLPOMDP.load(tmp_path / "m.zip", beta=0.5).beta == 0.5


def test_a_saved_space_olpomdp_does_not_support_is_refused(tmp_path):
    OLPOMDP("MlpPolicy", "Pendulum-v1", seed=0).save(tmp_path / "m.zip")
    box = raw_data(tmp_path / "m.zip")["action_space"]
    unbounded = {**box, "high": {**box["high"], "data": base64.b64encode(np.float32([np.inf]).tobytes()).decode()}}
    edited = rewrite(tmp_path / "m.zip", tmp_path / "edited.zip", action_space=unbounded)
    with pytest.raises(ValueError, match=r"does not support the action space .* finite bounds"):
        OLPOMDP.load(edited)


def test_rl_zoo3_enjoys_custom_objects_load_for_prediction(tmp_path):
    """rl-zoo3's ``enjoy`` loads with ``custom_objects={"learning_rate": 0.0, "lr_schedule": ..., "clip_range":
    ...}``: a zero step size (prediction only) is taken, unlike in ``__init__``; nothing else is loosened."""
    model = OLPOMDP("MlpPolicy", "CartPole-v1", seed=0).learn(100)
    model.save(tmp_path / "m.zip")
    custom_objects = {"learning_rate": 0.0, "lr_schedule": lambda _: 0.0, "clip_range": lambda _: 0.0}
    loaded = OLPOMDP.load(tmp_path / "m.zip", env=make_vec_env("CartPole-v1", seed=1), custom_objects=custom_objects)
    assert loaded.learning_rate == 0.0
    np.testing.assert_array_equal(theta_of(loaded.learn(50)), theta_of(model))  # alpha 0: nothing moves
    with pytest.raises(ValueError, match=r"learning_rate=-1\.0 is not allowed"):
        OLPOMDP.load(tmp_path / "m.zip", custom_objects={"learning_rate": -1.0})
