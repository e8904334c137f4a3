"""``sb3-olpomdp tune``: which cells of a suite are tuned (not rl-zoo3's published ones, not the fixed ones; tasks
sharing an env id share one), the budget every one gets, each evaluated as the suite evaluates it, and a tuning
killed by SIGTERM resumed to exactly its budget."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.run.tune import load_study
from sb3_olpomdp.harness.spec.suite import parse_suite
from sb3_olpomdp.harness.spec.tuning import load_tuning

ROOT = Path(__file__).resolve().parents[1]


def _write(tmp_path: Path, suite: dict, tuning: dict) -> Path:
    (tmp_path / "suite.yml").write_text(yaml.safe_dump(suite, sort_keys=False))
    (tmp_path / "tuning.yml").write_text(yaml.safe_dump({"name": "t", "suite": "suite.yml", **tuning}))
    return tmp_path / "tuning.yml"


def _suite(steps: int = 1024, hyperparams: Path = ROOT / "zoo_configs", **algos: dict) -> dict:
    return {
        "name": "s",
        "algos": algos or {"olpomdp_variant": {"algo": "olpomdp"}, "dqn": {}},
        "seeds": 1,
        "hyperparams": str(hyperparams),
        "eval": {"freq": 512, "n_episodes": 2, "deterministic": {"default": False, "dqn": True}},
        "tasks": {
            "corridor": {
                "env": "Aliased/ShortCorridor-v0",
                "n_timesteps": steps,
                "threshold": -15,
                "random": {"exact": "aliased_tasks.short_corridor_best_deterministic"},
                "reference": {"optimum": "aliased_tasks.short_corridor_optimum"},
            },
        },
    }


def _uris_task(**env_kwargs: object) -> dict:
    return {"env": "URIS/TargetFollowing-v0", "env_kwargs": env_kwargs, "n_timesteps": 4096, "threshold": -130,
            "reference": -84}  # fmt: skip


def test_the_cells_to_tune_and_the_ones_not_tuned(tmp_path) -> None:
    suite = _suite(ppo={}, dqn={}, olpomdp_paper={"algo": "olpomdp"})
    suite["tasks"] = {
        "cartpole": {"env": "CartPole-v1", "n_timesteps": 4096, "threshold": 475, "reference": "reward_threshold"},
        "uris": _uris_task(),
        "uris_no_rates": {**_uris_task(observe_rates=False), "n_timesteps": 8192},
    }
    fixed = {"olpomdp_paper": {"URIS/TargetFollowing-v0": "the paper's settings"}}
    tuning = load_tuning(_write(tmp_path, suite, {"trials": 3, "fixed": fixed}))
    cells = {(c.label, c.env): c for c in tuning.cells}
    assert set(cells) == {("ppo", "URIS/TargetFollowing-v0"), ("dqn", "URIS/TargetFollowing-v0"),
                          ("olpomdp_paper", "CartPole-v1")}  # fmt: skip
    ppo = cells[("ppo", "URIS/TargetFollowing-v0")]
    # tuned on the first task with the env id, with its budget and kwargs; the other task shares the section
    assert (ppo.task, ppo.n_timesteps, ppo.env_kwargs, ppo.shared_with) == ("uris", 4096, {}, ("uris_no_rates",))
    assert ppo.conf_file == ROOT / "zoo_configs" / "ppo.yml" and not ppo.deterministic_eval
    assert cells[("dqn", "URIS/TargetFollowing-v0")].deterministic_eval
    assert cells[("olpomdp_paper", "CartPole-v1")].conf_file.name == "olpomdp_paper.yml"  # the label's own file
    why = {(label, env): reason for label, env, reason in tuning.not_tuned}
    assert (
        why[("ppo", "CartPole-v1")].startswith("published: rl-zoo3 ")
        and "ppo.yml [CartPole-v1]" in why[("ppo", "CartPole-v1")]
    )
    assert why[("olpomdp_paper", "URIS/TargetFollowing-v0")] == "fixed: the paper's settings"


@pytest.mark.parametrize(
    ("tuning", "suite_algos", "message"),
    [
        ({"trials": 0}, None, "'trials' must be an int >= 1, got 0"),
        ({"trials": 2, "sampler": "grid"}, None, "'sampler' must be one of tpe, random, got 'grid'"),
        ({"trials": 2, "fixed": {"ppo": {"CartPole-v1": "x"}}}, None, "'fixed.ppo' names no algo of the suite"),
        ({"trials": 2, "fixed": {"dqn": {"CartPole-v1": "x"}}}, None, "'fixed.dqn.CartPole-v1' names no env id"),
        ({"trials": 2, "budget": 3}, None, "unknown key 'budget' in tuning spec"),
        ({"trials": 2}, {"dqn": {"learning_rate": 0.1}}, "algos.dqn: a tuned cell takes its hyperparameters"),
    ],
)
def test_bad_tuning_specs_are_named(tmp_path, tuning: dict, suite_algos: dict | None, message: str) -> None:
    suite = _suite(**suite_algos) if suite_algos else _suite()
    with pytest.raises(UsageError, match=message.replace("(", r"\(")):
        load_tuning(_write(tmp_path, suite, tuning))


def _tune_cmd(spec: Path, out: Path) -> list[str]:
    return [sys.executable, "-m", "sb3_olpomdp.cli", "tune", str(spec), "--out", str(out), "--jobs", "2"]


def _tune(spec: Path, out: Path, **kwargs: object) -> subprocess.Popen:
    return subprocess.Popen(_tune_cmd(spec, out), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kwargs)


def test_each_cell_is_evaluated_as_the_suite_evaluates_it_and_exported_as_rl_zoo3_reads_it(tmp_path) -> None:
    zoo = tmp_path / "zoo"
    shutil.copytree(ROOT / "zoo_configs", zoo)
    tuning = {"trials": 2, "n_startup_trials": 1, "n_evaluations": 2, "pruner": "none"}
    spec = _write(tmp_path, _suite(hyperparams=zoo), tuning)
    proc = _tune(spec, tmp_path / "out")
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err[-3000:]
    best = {
        label: yaml.safe_load((tmp_path / "out" / label / "Aliased_ShortCorridor-v0" / "best.yml").read_text())
        for label in ("olpomdp_variant", "dqn")
    }
    # every deterministic memoryless policy stays in the corridor for its 500 steps: DQN's greedy policy scores
    # exactly -500, and OLPOMDP's sampled one leaves the corridor (in two episodes it would need p=1 to stay)
    assert best["dqn"]["best"]["value"] == -500.0 and best["dqn"]["budget"]["greedy evaluation"] is True
    assert best["olpomdp_variant"]["best"]["value"] > -500.0
    assert set(best["olpomdp_variant"]["best"]["params"]) == {"learning_rate", "one_minus_beta", "net_arch"}
    assert best["olpomdp_variant"]["budget"]["env steps per trial"] == 1024
    summary = (tmp_path / "out" / "summary.md").read_text()
    assert summary.count("| done ") == 2
    study_path = tmp_path / "out" / "dqn" / "Aliased_ShortCorridor-v0" / "study.log"
    assert len(load_study(study_path, "dqn:Aliased/ShortCorridor-v0").trials) == 2
    again = _tune(spec, tmp_path / "out")  # a finished tuning runs nothing more
    again.communicate(timeout=300)
    assert again.returncode == 0
    assert len(load_study(study_path, "dqn:Aliased/ShortCorridor-v0").trials) == 2

    gridworld_before = yaml.safe_load((zoo / "dqn.yml").read_text())["Aliased/Gridworld-v0"]
    export = [*_tune_cmd(spec, tmp_path / "out"), "--export"]
    done = subprocess.run(export, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    once = {name: (zoo / name).read_text() for name in ("dqn.yml", "olpomdp_variant.yml")}
    assert subprocess.run(export, capture_output=True, timeout=300).returncode == 0
    assert {name: (zoo / name).read_text() for name in once} == once  # exporting again changes nothing
    cells = {c.label: c for c in parse_suite(yaml.safe_load((tmp_path / "suite.yml").read_text())).tasks[0].spec.algos}
    params = best["olpomdp_variant"]["best"]["params"]
    variant = cells["olpomdp_variant"].hyperparams
    assert variant["learning_rate"] == params["learning_rate"] and variant["beta"] == 1 - params["one_minus_beta"]
    assert variant["step_rule"] == "adam" and variant["trace_reset"] is True  # the section's variant is kept
    assert cells["dqn"].hyperparams["learning_rate"] == best["dqn"]["best"]["params"]["learning_rate"]
    assert cells["dqn"].hyperparams_source == "zoo/dqn.yml [Aliased/ShortCorridor-v0] (tuned: t)"  # the report's
    assert "# Tuned with sb3-olpomdp tune (t): 2 trials of 1024 env steps on task corridor" in once["dqn.yml"]
    # Aliased/Gridworld-v0 aliased the section that was replaced: it keeps what it had
    assert yaml.safe_load((zoo / "dqn.yml").read_text())["Aliased/Gridworld-v0"] == gridworld_before


def test_a_tuning_killed_by_sigterm_resumes_to_its_budget(tmp_path) -> None:
    suite = _suite(steps=6000, ppo={})
    suite["eval"]["deterministic"] = False
    spec = _write(tmp_path, suite, {"trials": 3, "n_startup_trials": 3, "n_evaluations": 2})
    out = tmp_path / "out"
    study_path = out / "ppo" / "Aliased_ShortCorridor-v0" / "study.log"
    proc = _tune(spec, out, start_new_session=True)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline:  # kill it while a trial is running, after one has finished
        study = load_study(study_path, "ppo:Aliased/ShortCorridor-v0") if study_path.is_file() else None
        states = [t.state.name for t in study.trials] if study is not None else []
        if "COMPLETE" in states and states[-1] == "RUNNING":
            break
        time.sleep(0.2)
    else:
        pytest.fail("no trial finished in time")
    os.kill(proc.pid, signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signal.SIGTERM
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "interrupted by SIGTERM" in lines[0] and "continue with: sb3-olpomdp tune" in lines[0]
    ps = subprocess.run(["pgrep", "-f", f"{out}.*study-name ppo:Aliased"], capture_output=True)
    assert ps.stdout == b""  # the trial's process was ended with it
    again = _tune(spec, out)
    _, err = again.communicate(timeout=600)
    assert again.returncode == 0, err[-3000:]
    states = [t.state.name for t in load_study(study_path, "ppo:Aliased/ShortCorridor-v0").trials]
    assert states.count("COMPLETE") + states.count("PRUNED") == 3  # exactly the budget, the lost trial not counted
    assert states.count("FAIL") == 1 and "RUNNING" not in states


def test_compare_on_a_tuning_spec_says_to_run_tune(tmp_path, capsys) -> None:
    from sb3_olpomdp.cli import main

    spec = _write(tmp_path, _suite(), {"trials": 2})
    assert main(["compare", str(spec), "--out", str(tmp_path / "out")]) == 2
    assert "is a tuning spec (it names a suite and trials): run it with sb3-olpomdp tune" in capsys.readouterr().err


def test_the_cpu_cap_prunes_a_trial_still_learning() -> None:
    import optuna
    from stable_baselines3 import PPO

    from sb3_olpomdp.harness.zoo.trial_limit import TrialCPULimit

    steps: list[int] = []

    def objective(trial: optuna.Trial) -> float:
        model = PPO("MlpPolicy", "CartPole-v1", n_steps=64, batch_size=64, n_epochs=1, seed=0, device="cpu")
        try:
            model.learn(1_000_000, callback=TrialCPULimit(seconds=0.5))
        finally:
            steps.append(model.num_timesteps)
        return 0.0

    study = optuna.create_study()
    study.optimize(objective, n_trials=1)
    assert study.trials[0].state == optuna.trial.TrialState.PRUNED
    assert 0 < steps[0] < 1_000_000  # stopped by the cap, part-way
    with pytest.raises(ValueError, match="seconds > 0"):
        TrialCPULimit(seconds=0)


def test_a_failed_trial_s_time_is_not_counted(tmp_path) -> None:
    """A trial a killed process left running is closed as failed when tune runs again: its duration spans the
    time nothing ran, so only the completed and pruned trials' seconds are counted."""
    import optuna
    from optuna.trial import TrialState

    from sb3_olpomdp.harness.run.tune import close_stale_trials, counted_seconds

    study = optuna.create_study(direction="maximize")
    done = study.ask()
    study.tell(done, 1.0)
    pruned = study.ask()
    study.tell(pruned, state=TrialState.PRUNED)
    study.ask()  # left running by a killed process
    time.sleep(0.5)
    assert close_stale_trials(study) == 1
    durations = {t.state: t.duration.total_seconds() for t in study.trials}
    assert durations[TrialState.FAIL] >= 0.5
    assert counted_seconds(study) == pytest.approx(durations[TrialState.COMPLETE] + durations[TrialState.PRUNED])
    assert counted_seconds(None) == 0.0
