"""``eval.deterministic`` per algo entry (greedy for value methods, sampled for stochastic policies), what a run is
given and what the stored spec and the report say; and the best deterministic memoryless policy as a task's lower
anchor."""

from __future__ import annotations

import itertools
import json

import gymnasium as gym
import numpy as np
import pytest
import yaml

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.report.stored_spec import eval_mode_phrase, load_stored_spec
from sb3_olpomdp.harness.run.compare import make_tasks
from sb3_olpomdp.harness.spec.comparison import parse_spec
from sb3_olpomdp.harness.spec.references import parse_random
from sb3_olpomdp.harness.spec.suite import parse_suite

SPEC = {
    "name": "modes",
    "env": "CartPole-v1",
    "algos": ["ppo", "dqn"],
    "seeds": 1,
    "n_timesteps": 256,
    "eval": {"freq": 128, "n_episodes": 1, "deterministic": {"default": False, "dqn": True}},
    "threshold": 100,
}


def _spec(mode: object) -> dict:
    raw = json.loads(json.dumps(SPEC))
    raw["eval"]["deterministic"] = mode
    return raw


def test_each_run_gets_its_entrys_mode(tmp_path) -> None:
    spec = parse_spec(_spec({"default": False, "dqn": True}))
    modes = {t.label: t.deterministic for t in make_tasks(spec, tmp_path)}
    assert modes == {"ppo": False, "dqn": True}
    spec = parse_spec(_spec({"dqn": False}))  # the default default is greedy, as a bool spec's
    assert {t.label: t.deterministic for t in make_tasks(spec, tmp_path)} == {"ppo": True, "dqn": False}
    assert {t.label: t.deterministic for t in make_tasks(parse_spec(_spec(False)), tmp_path)} == {
        "ppo": False,
        "dqn": False,
    }


def test_the_stored_spec_keeps_the_mapping_as_written(tmp_path) -> None:
    stored = parse_spec(_spec({"default": False, "dqn": True})).to_dict()
    assert stored["eval"] == {"freq": 128, "n_episodes": 1, "deterministic": {"default": False, "dqn": True}}
    assert parse_spec(_spec(True)).to_dict()["eval"]["deterministic"] is True
    (tmp_path / "spec.yml").write_text(yaml.safe_dump(stored))
    assert load_stored_spec(tmp_path / "spec.yml")["eval"]["deterministic"] == {"default": False, "dqn": True}
    stored["eval"]["deterministic"] = {"default": False, "dqn": "yes"}
    (tmp_path / "spec.yml").write_text(yaml.safe_dump(stored))
    with pytest.raises(UsageError, match="eval.deterministic"):
        load_stored_spec(tmp_path / "spec.yml")


@pytest.mark.parametrize(
    ("mode", "message"),
    [
        ({"default": False, "dqm": True}, "'eval.deterministic.dqm' names no algo entry; allowed: default, ppo, dqn"),
        ({"dqn": "yes"}, "'eval.deterministic.dqn' must be true or false, got 'yes'"),
        ("greedy", "must be true, false or a mapping {default: BOOL, <algo entry>: BOOL, ...}, got 'greedy'"),
    ],
)
def test_bad_modes_are_named(mode: object, message: str) -> None:
    with pytest.raises(UsageError, match=message.replace("{", r"\{").replace("}", r"\}").replace("(", r"\(")):
        parse_spec(_spec(mode))


def test_a_suite_mapping_may_name_algos_a_task_does_not_run() -> None:
    raw = {
        "name": "s",
        "algos": ["ppo", "dqn"],
        "seeds": 1,
        "eval": {"freq": 128, "n_episodes": 1, "deterministic": {"default": False, "dqn": True}},
        "tasks": {
            "pendulum": {"env": "Pendulum-v1", "n_timesteps": 256, "threshold": -1000, "reference": -150},
            "cartpole": {"env": "CartPole-v1", "n_timesteps": 256, "threshold": 100, "reference": 500},
        },
    }
    suite = parse_suite(raw)
    pendulum, cartpole = suite.tasks  # dqn cannot act on Pendulum's Box actions
    assert pendulum.spec.eval.to_dict()["deterministic"] is False  # only ppo runs there: one mode, as a bool
    assert cartpole.spec.eval.deterministic_for("dqn") and not cartpole.spec.eval.deterministic_for("ppo")
    raw["eval"]["deterministic"]["qrdqn"] = True
    with pytest.raises(UsageError, match=r"tasks.pendulum.eval: .*'eval.deterministic.qrdqn' names no algo entry"):
        parse_suite(raw)


def test_the_report_says_which_entries_act_greedily() -> None:
    assert eval_mode_phrase(True) == "greedy actions"
    assert eval_mode_phrase(False) == "sampled actions"
    assert eval_mode_phrase({"default": False, "dqn": True, "qrdqn": True}) == (
        "greedy for dqn, qrdqn; sampled for the others"
    )
    assert eval_mode_phrase({"default": True, "ppo": False}) == "sampled for ppo; greedy for the others"
    assert eval_mode_phrase({"default": True, "ppo": True}) == "greedy actions"


def _observations(env_id: str, n_obs: int) -> list[tuple[float, ...]]:
    """The task's distinct observations, found by a random walk, in a fixed (sorted) order."""
    env, seen = gym.make(env_id), set()
    env.action_space.seed(0)
    obs, _ = env.reset(seed=0)
    for _ in range(20_000):
        seen.add(tuple(obs.tolist()))
        obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            obs, _ = env.reset()
    env.close()
    assert len(seen) == n_obs
    return sorted(seen)


def _returns(env_id: str, policy: dict[tuple[float, ...], int], episodes: int, first_seed: int) -> np.ndarray:
    """The returns of the deterministic memoryless policy ``observation -> action``, one episode per seed."""
    env = gym.make(env_id)
    out = np.zeros(episodes)
    for i in range(episodes):
        obs, _ = env.reset(seed=first_seed + i)
        done = False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(policy[tuple(obs.tolist())])
            out[i] += float(reward)
            done = terminated or truncated
    env.close()
    return out


def _rollout_return(env_id: str, policy: dict[tuple[float, ...], int], episodes: int, first_seed: int) -> float:
    return float(np.mean(_returns(env_id, policy, episodes, first_seed)))


@pytest.mark.parametrize(
    ("name", "env_id"),
    [
        ("aliased_tasks.short_corridor_best_deterministic", "Aliased/ShortCorridor-v0"),
        ("aliased_tasks.gridworld_best_deterministic", "Aliased/Gridworld-v0"),
    ],
)
def test_the_best_deterministic_anchor_is_the_best_of_all_deterministic_policies(name: str, env_id: str) -> None:
    anchor = parse_random("tasks.t.random", {"exact": name})
    assert anchor.kind == "deterministic_exact"
    assert anchor.describe() == "best deterministic memoryless policy (exact expected return)"
    from aliased_tasks.optimum import TASKS

    n_obs, n_act = TASKS[name.split(".")[1].removesuffix("_best_deterministic")]
    keys = _observations(env_id, n_obs)
    policies = [dict(zip(keys, actions)) for actions in itertools.product(range(n_act), repeat=n_obs)]
    screened = sorted(policies, key=lambda p: _rollout_return(env_id, p, 20, first_seed=0))[-3:]
    # the best of many noisy means is biased upwards, so the candidates are scored again on fresh episodes:
    # none may beat the anchor, and the best must match it (within 4 standard errors; returns are bounded)
    episodes = 20 if env_id == "Aliased/ShortCorridor-v0" else 5000  # the corridor's are all -500 exactly
    rescored = [_returns(env_id, p, episodes, first_seed=10_000) for p in screened]
    best = max(rescored, key=np.mean)
    for returns in rescored:
        assert np.mean(returns) <= anchor.value + 4 * np.std(returns) / np.sqrt(len(returns)) + 1e-9
    assert abs(np.mean(best) - anchor.value) <= 4 * np.std(best) / np.sqrt(len(best)) + 1e-9
    if env_id == "Aliased/ShortCorridor-v0":
        assert anchor.value == -500.0 and all(np.all(r == -500.0) for r in rescored)  # none leaves the corridor
