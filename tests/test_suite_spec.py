"""Suite specs: tasks shared by one set of algorithms, cells that cannot run named before anything starts, the
normalising scores measured once and kept, hyperparameters from zoo files per (algo, env id) with their source,
the OUT/<task>/<algo>/seed-<k>/ layout, --resume, and compare --plan's arithmetic."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.run.compare import compare_main
from sb3_olpomdp.harness.run.plan import makespan, n_evaluations
from sb3_olpomdp.harness.run.runner import RunTask
from sb3_olpomdp.harness.run.scores import RANDOM_FILE, REFERENCE_FILE, task_scores
from sb3_olpomdp.harness.spec.comparison import ComparisonSpec
from sb3_olpomdp.harness.spec.suite import SuiteSpec, cannot_run, load_any_spec, parse_suite
from sb3_olpomdp.harness.zoo.hyperparams import find_section

SUITE = {
    "name": "two",
    "algos": {"ppo": {"n_envs": 1, "n_steps": 128, "batch_size": 64, "n_epochs": 1}, "dqn": {"learning_starts": 0}},
    "seeds": 2,
    "eval": {"freq": 128, "n_episodes": 1, "deterministic": False},
    "tasks": {
        "cartpole": {
            "env": "CartPole-v1",
            "n_timesteps": 256,
            "threshold": 30,
            "reference": "reward_threshold",
            "random": {"episodes": 5, "seed": 3},
        },
        "pendulum": {
            "env": "Pendulum-v1",
            "n_timesteps": {"default": 256},
            "threshold": -1000,
            "reference": {"score": -150, "note": "a good policy"},
            "random": {"episodes": 2},
        },
    },
}


def _suite(**changes: object) -> dict:
    raw = json.loads(json.dumps(SUITE))
    raw.update(changes)
    return raw


def test_cells_an_algorithm_cannot_run_are_named_with_the_reason() -> None:
    suite = parse_suite(_suite())
    by_name = {t.name: t for t in suite.tasks}
    assert [a.label for a in by_name["cartpole"].spec.algos] == ["ppo", "dqn"]
    assert [a.label for a in by_name["pendulum"].spec.algos] == ["ppo"]
    why = by_name["pendulum"].not_applicable["dqn"]
    assert "Discrete" in why and "Box" in why
    assert by_name["cartpole"].not_applicable == {}
    stored = suite.to_dict()["tasks"]["pendulum"]
    assert stored["not_applicable"] == {"dqn": why} and stored["algos"] == ["ppo"]


@pytest.mark.parametrize(
    ("algo", "env_id", "runs"),
    [
        ("dqn", "Pendulum-v1", False),
        ("qrdqn", "Pendulum-v1", False),
        ("ppo", "Pendulum-v1", True),
        ("ars", "CartPole-v1", True),
        ("olpomdp", "Pendulum-v1", True),
        ("ppo_lstm", "CartPole-v1", True),
    ],
)
def test_applicability_is_the_algorithms_own_action_space_check(algo: str, env_id: str, runs: bool) -> None:
    env = gym.make(env_id)
    try:
        assert (cannot_run(algo, env) is None) is runs
    finally:
        env.close()


def test_hyperparameters_per_algo_and_env_id_with_their_source(tmp_path: Path) -> None:
    suite = parse_suite(_suite())
    sources = suite.to_dict()["tasks"]["cartpole"]["hyperparams_source"]
    assert sources["ppo"].startswith("rl-zoo3 ") and sources["ppo"].split("/")[1].startswith("ppo.yml [CartPole-v1]")
    assert "spec overrides: batch_size, n_envs, n_epochs, n_steps" in sources["ppo"]
    cartpole = next(t for t in suite.tasks if t.name == "cartpole").spec
    ppo = next(a for a in cartpole.algos if a.label == "ppo")
    assert ppo.hyperparams["gae_lambda"] == 0.8  # rl-zoo3's tuned CartPole value, under the spec's overrides
    # an entry labelled apart from its algorithm may have its own file, tried first
    (tmp_path / "olpomdp_variant.yml").write_text(yaml.safe_dump({"CartPole-v1": {"learning_rate": 0.5}}))
    (tmp_path / "olpomdp.yml").write_text(yaml.safe_dump({"CartPole-v1": {"learning_rate": 0.1}}))
    section, source = find_section(tmp_path, "olpomdp", "CartPole-v1", label="olpomdp_variant")
    assert section == {"learning_rate": 0.5} and source == f"{tmp_path.name}/olpomdp_variant.yml [CartPole-v1]"
    section, source = find_section(tmp_path, "olpomdp", "CartPole-v1", label="olpomdp")
    assert section == {"learning_rate": 0.1} and source == f"{tmp_path.name}/olpomdp.yml [CartPole-v1]"


def test_a_single_env_spec_is_still_a_comparison_spec(tmp_path: Path) -> None:
    from test_harness_compare import TINY

    path = tmp_path / "one.yml"
    path.write_text(yaml.safe_dump(TINY))
    assert isinstance(load_any_spec(path), ComparisonSpec)
    path.write_text(yaml.safe_dump(_suite()))
    assert isinstance(load_any_spec(path), SuiteSpec)


def test_random_and_reference_scores_measured_as_stated_and_reused(tmp_path: Path) -> None:
    task = next(t for t in parse_suite(_suite()).tasks if t.name == "cartpole")
    scores = task_scores(task, tmp_path)
    env = gym.make("CartPole-v1")  # independently: 5 episodes of uniform actions, first reset and actions seeded 3
    env.action_space.seed(3)
    returns = []
    for i in range(5):
        env.reset(seed=3 if i == 0 else None)
        total, done = 0.0, False
        while not done:
            _, r, terminated, truncated, _ = env.step(env.action_space.sample())
            total, done = total + r, terminated or truncated
        returns.append(total)
    assert scores["random"]["returns"] == returns and scores["random"]["score"] == np.mean(returns)
    assert scores["reference"]["score"] == gym.spec("CartPole-v1").reward_threshold == 475.0
    # written files are read back, not measured again, while the settings are the same
    from sb3_olpomdp.harness.run.scores import write_scores

    scores["random"]["score"] = -12345.0
    write_scores(tmp_path, scores)
    assert task_scores(task, tmp_path)["random"]["score"] == -12345.0
    fewer = {**SUITE["tasks"]["cartpole"], "random": {"episodes": 4, "seed": 3}}
    other = parse_suite(_suite(tasks={"cartpole": fewer})).tasks[0]
    assert task_scores(other, tmp_path)["random"]["score"] == np.mean(returns[:4])


def test_a_reference_controller_is_scored_by_the_harness(tmp_path: Path) -> None:
    import uris_auv
    from uris_auv.controllers import PursuitController

    raw = _suite(
        algos=["ppo"],
        tasks={
            "uris": {
                "env": "URIS/TargetFollowing-v0",
                "n_timesteps": 256,
                "threshold": -130,
                "random": {"episodes": 2},
                "reference": {"controller": "uris_auv.controllers.PursuitController", "episodes": 3, "seed": 7},
            }
        },
    )
    task = parse_suite(raw).tasks[0]
    scores = task_scores(task, tmp_path)
    expected = uris_auv.evaluate("URIS/TargetFollowing-v0", PursuitController(), n_episodes=3, seed=7)
    assert scores["reference"]["returns"] == expected.tolist()
    assert scores["reference"]["score"] > scores["random"]["score"]


@pytest.mark.parametrize(
    ("reference", "words"),
    [
        ({"controller": "os.system"}, ["tasks.cartpole.reference.controller", "os.system", "allowed names"]),
        ({"optimum": "builtins.exec"}, ["tasks.cartpole.reference.optimum", "builtins.exec"]),
        ("best", ["tasks.cartpole.reference", "reward_threshold"]),
    ],
)
def test_references_only_from_the_allow_lists(reference: object, words: list[str]) -> None:
    raw = _suite()
    raw["tasks"]["cartpole"]["reference"] = reference
    with pytest.raises(UsageError) as err:
        parse_suite(raw)
    assert all(w in str(err.value) for w in words), str(err.value)


def test_a_reference_not_above_random_is_refused(tmp_path: Path) -> None:
    raw = _suite()
    raw["tasks"]["cartpole"]["reference"] = 5  # a random CartPole policy lasts about 20 steps
    task = next(t for t in parse_suite(raw).tasks if t.name == "cartpole")
    with pytest.raises(UsageError, match="must be above the random policy"):
        task_scores(task, tmp_path)


def test_makespan_and_evaluation_count() -> None:
    assert makespan([3.0, 1.0, 1.0, 1.0], 2) == 3.0
    assert makespan([1.0, 1.0, 1.0], 2) == 2.0
    assert makespan([2.0, 2.0], 1) == 4.0
    task = RunTask("a", "ppo", 0, "CartPole-v1", {}, {}, 1000, 300, 1, True, "x")
    assert n_evaluations(task) == 5  # 0, 300, 600, 900 and the end (1000)
    assert n_evaluations(RunTask("a", "ppo", 0, "CartPole-v1", {}, {}, 900, 300, 1, True, "x")) == 4


@pytest.fixture(scope="module")
def suite_out(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("suite")
    (root / "two.yml").write_text(yaml.safe_dump(SUITE, sort_keys=False))
    out = root / "out"
    assert compare_main([str(root / "two.yml"), "--out", str(out), "--jobs", "2", "--no-progress"]) == 0
    return out


def test_suite_layout_and_stored_specs(suite_out: Path) -> None:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    for task, labels in (("cartpole", ["ppo", "dqn"]), ("pendulum", ["ppo"])):
        stored = yaml.safe_load((suite_out / task / "spec.yml").read_text())
        assert [a["label"] for a in stored["algos"]] == labels and stored["task"] == task
        for label, seed in ((label, seed) for label in labels for seed in (0, 1)):
            run = suite_out / task / label / f"seed-{seed}"
            result = json.loads((run / "result.json").read_text())
            assert result["status"] == "ok" and result["env"] == stored["env"]
            task_json = json.loads((run / "task.json").read_text())
            events = [EventAccumulator(str(p.parent)) for p in run.rglob("events.out.tfevents.*")]
            steps = sorted({e.step for acc in events for e in (acc.Reload() and acc.Scalars("eval/mean_reward"))})
            assert len(steps) == n_evaluations(RunTask(**task_json))  # --plan counts the evaluations a run makes
        assert (suite_out / task / RANDOM_FILE).is_file() and (suite_out / task / REFERENCE_FILE).is_file()
    assert not (suite_out / "dqn").exists() and not (suite_out / "pendulum" / "dqn").exists()
    assert set(yaml.safe_load((suite_out / "spec.yml").read_text())["tasks"]) == {"cartpole", "pendulum"}


def test_resume_runs_nothing_more_and_refuses_a_dropped_task(suite_out: Path, tmp_path: Path) -> None:
    results = sorted(suite_out.rglob("result.json"))
    before = [p.stat().st_mtime_ns for p in results]
    spec = tmp_path / "two.yml"
    spec.write_text(yaml.safe_dump(SUITE, sort_keys=False))
    assert compare_main([str(spec), "--out", str(suite_out), "--resume", "--no-progress"]) == 0
    assert [p.stat().st_mtime_ns for p in results] == before
    spec.write_text(yaml.safe_dump(_suite(tasks={"cartpole": SUITE["tasks"]["cartpole"]})))
    with pytest.raises(UsageError, match=r"tasks\.pendulum \(dropped\)"):
        compare_main([str(spec), "--out", str(suite_out), "--resume", "--no-progress"])


# ------------------------------------------------------------------------------------------ cross-task report
def _final_returns(run: Path) -> float:
    """The run's last evaluation, read with TensorBoard's own EventAccumulator."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    (events,) = {p.parent for p in run.rglob("events.out.tfevents.*")}
    acc = EventAccumulator(str(events))
    acc.Reload()
    return float(max(acc.Scalars("eval/mean_reward"), key=lambda e: e.step).value)


@pytest.fixture(scope="module")
def suite_report(suite_out: Path) -> Path:
    from sb3_olpomdp.harness.report.sweep import write_report

    return write_report(suite_out)


def _normalised(suite_out: Path) -> dict[str, dict[str, np.ndarray]]:
    """algo -> task -> normalised final scores by seed, from the event files and the stored scores."""
    out: dict[str, dict[str, np.ndarray]] = {}
    for task in ("cartpole", "pendulum"):
        random = np.mean(json.loads((suite_out / task / RANDOM_FILE).read_text())["returns"])
        reference = json.loads((suite_out / task / REFERENCE_FILE).read_text())["score"]
        for algo_dir in sorted(p for p in (suite_out / task).iterdir() if p.is_dir() and p.name != "report"):
            finals = [_final_returns(algo_dir / f"seed-{s}") for s in (0, 1)]
            out.setdefault(algo_dir.name, {})[task] = (np.array(finals) - random) / (reference - random)
    return out


def test_cross_task_numbers_are_rliables_on_the_event_files(suite_out: Path, suite_report: Path) -> None:
    import pandas as pd

    from sb3_olpomdp.harness.report import rliable_compat
    from sb3_olpomdp.harness.report.curves import BOOT_SEED, N_BOOT

    rliable_compat.patch()
    from rliable import library, metrics

    normalised = _normalised(suite_out)
    scores = pd.read_csv(suite_report / "scores.csv")
    for algo, by_task in normalised.items():
        for task, values in by_task.items():
            got = scores[(scores["algo"] == algo) & (scores["task"] == task)].sort_values("seed")["normalized"]
            np.testing.assert_allclose(got, values, rtol=1e-6)  # event files hold float32
    arrays = {
        a: np.stack([by_task[t] for t in ("cartpole", "pendulum") if t in by_task], axis=1)
        for a, by_task in ((a, normalised[a]) for a in ("ppo", "dqn"))
    }

    def four(s: np.ndarray) -> np.ndarray:
        return np.array(
            [
                metrics.aggregate_median(s),
                metrics.aggregate_iqm(s),
                metrics.aggregate_mean(s),
                metrics.aggregate_optimality_gap(s),
            ]
        )

    np.random.seed(BOOT_SEED)
    point, ci = library.get_interval_estimates(arrays, four, reps=N_BOOT)
    agg = pd.read_csv(suite_report / "aggregates.csv").set_index(["group", "algo"])
    for algo in arrays:
        row = agg.loc[("all tasks", algo)]
        assert row["n_tasks"] == arrays[algo].shape[1] and row["n_runs"] == arrays[algo].size
        for i, metric in enumerate(("median", "iqm", "mean", "optimality_gap")):
            assert row[metric] == pytest.approx(point[algo][i], abs=1e-6)
            assert (row[f"{metric}_ci_low"], row[f"{metric}_ci_high"]) == pytest.approx(tuple(ci[algo][:, i]), abs=1e-6)
    poi = pd.read_csv(suite_report / "probability_of_improvement.csv").set_index(["algo_x", "algo_y"])
    assert poi.loc[("ppo", "dqn"), "n_tasks"] == 1  # only CartPole has both
    x, y = normalised["ppo"]["cartpole"][:, None], normalised["dqn"]["cartpole"][:, None]
    assert poi.loc[("ppo", "dqn"), "p_x_better"] == metrics.probability_of_improvement(x, y)
    for name in ("aggregates.png", "performance_profiles.png", "sample_efficiency.png", "tasks.md", "summary.md"):
        assert (suite_report / name).stat().st_size > 0
    tasks_md = (suite_report / "tasks.md").read_text()
    assert "rl-zoo3 " in tasks_md and "not applicable: dqn" in tasks_md and "### pendulum: `Pendulum-v1`" in tasks_md


def test_suite_tensorboard_resolves_every_chart_and_carries_the_aggregates(suite_out: Path, suite_report: Path) -> None:
    import pandas as pd
    from test_report_comparison import TensorBoard, unresolved_charts

    board = TensorBoard(suite_out)
    try:
        runs = {
            "report/tb/suite/ppo",
            "report/tb/suite/dqn",
            "report/tb/suite_tables",
            "cartpole/report/tb/threshold",
            "pendulum/report/tb/threshold",
        }
        assert runs <= set(board.wait_for_runs(runs))
        board.wait_for_tags(runs - {"report/tb/suite_tables"}, timeout=180)
        assert unresolved_charts(board) == []
        agg = pd.read_csv(suite_report / "aggregates.csv").set_index(["group", "algo"])
        for algo in ("ppo", "dqn"):
            (point,) = board.get("/data/plugin/scalars/scalars", run=f"report/tb/suite/{algo}", tag="suite/final/iqm")
            assert point[2] == pytest.approx(agg.loc[("all tasks", algo), "iqm"], rel=1e-6)
        layout = board.get("/data/plugin/custom_scalars/layout")
        titles = [c["title"] for c in layout["category"]]
        assert "suite: two" in titles and titles.count("runs") == 1
        assert any(t.startswith("comparison: two.cartpole") for t in titles)
    finally:
        board.close()


def test_plan_calibrates_every_cell_and_counts_its_steps() -> None:
    from sb3_olpomdp.harness.run.plan import plan, render

    suite = parse_suite(_suite())
    result = plan(suite, jobs=2, seconds=0.2, progress=False)
    cells = result["cells"]
    assert list(zip(cells["task"], cells["algo"])) == [("cartpole", "ppo"), ("cartpole", "dqn"), ("pendulum", "ppo")]
    assert list(cells["env_steps"]) == [512, 512, 512] and result["env_steps"] == 1536 and result["runs"] == 6
    # every cell was calibrated (a measured rate, not a default), and a run's estimate includes the start-up
    measured = cells["steps_per_second"].notna() & cells["steps_per_second"].gt(0)
    assert measured.all() and cells["seconds_per_run"].gt(result["startup_seconds"]).all()
    # six runs on two workers: at least half their sum, at most their sum
    assert result["run_seconds"] / 2 <= result["seconds"] <= result["run_seconds"]
    text = render(result)
    rows = [[c.strip() for c in line.split("|")[1:3]] for line in text.splitlines() if line.startswith("| ")]
    assert [["cartpole", "ppo"], ["cartpole", "dqn"], ["pendulum", "ppo"]] == rows[1:]
    assert "6 runs, 1.54k env steps" in text and "--jobs 2" in text
