"""comparisons/suite_quick.yml: every task and algorithm of the study (issue 27), run end to end at tiny budgets --
compare, report, and the TensorBoard data read back from a real TensorBoard server."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest

from sb3_olpomdp.harness.report.run_data import machines_sentence, run_machines
from sb3_olpomdp.harness.run.compare import compare_main
from sb3_olpomdp.harness.run.machine import cpu_name
from sb3_olpomdp.harness.spec.suite import load_any_spec
from sb3_olpomdp.harness.zoo.commands import comparisons_dir

SPEC = comparisons_dir() / "suite_quick.yml"
ALGOS = ("olpomdp", "olpomdp_variant", "ars", "a2c", "ppo", "dqn", "qrdqn", "ppo_lstm")
PARTIALLY_OBSERVABLE = ("corridor", "gridworld", "uris_no_rates", "uris_noise", "uris_dropout")


def test_suite_quick_has_every_task_and_algorithm_of_the_study() -> None:
    suite = load_any_spec(SPEC)
    tasks = {t.name: t for t in suite.tasks}
    envs = {(t.spec.env, tuple(sorted(t.spec.env_kwargs.items()))) for t in suite.tasks}
    assert {
        ("URIS/TargetFollowing-v0", ()),
        ("CartPole-v1", ()),
        ("Acrobot-v1", ()),
        ("MountainCar-v0", ()),
        ("Pendulum-v1", ()),
        ("Aliased/ShortCorridor-v0", ()),
        ("Aliased/Gridworld-v0", ()),
        ("URIS/TargetFollowing-v0", (("observe_rates", False),)),
    } <= envs
    assert tasks["uris_noise"].spec.env_kwargs.get("distance_noise", 0) > 0
    assert tasks["uris_dropout"].spec.env_kwargs.get("dropout", 0) > 0
    assert tuple(suite.algos) == ALGOS and suite.algos["olpomdp_variant"] == "olpomdp"
    assert len(suite.seeds) == 2
    for name, task in tasks.items():
        ran = {a.label for a in task.spec.algos}
        expected = set(ALGOS) - (set() if name in PARTIALLY_OBSERVABLE else {"ppo_lstm"})
        assert ran | set(task.not_applicable) == expected, name
        assert task.group == ("partially observable" if name in PARTIALLY_OBSERVABLE else "fully observable")
    assert set(tasks["pendulum"].not_applicable) == {"dqn", "qrdqn"}


@pytest.fixture(scope="module")
def quick(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("suite_quick") / "out"
    assert compare_main([str(SPEC), "--out", str(out), "--jobs", "2", "--no-progress"]) == 0
    from sb3_olpomdp.harness.report.sweep import report_main

    assert report_main([str(out)]) == 0
    return out


def test_every_run_finished_and_every_task_reported(quick: Path) -> None:
    suite = load_any_spec(SPEC)
    for task in suite.tasks:
        for entry in task.spec.algos:
            for seed in suite.seeds:
                result = json.loads((quick / task.name / entry.label / f"seed-{seed}" / "result.json").read_text())
                assert result["status"] == "ok", (task.name, entry.label, seed, result.get("error"))
        assert (quick / task.name / "report" / "convergence.csv").is_file()
    scores = pd.read_csv(quick / "report" / "scores.csv")
    assert len(scores) == sum(len(t.spec.algos) for t in suite.tasks) * len(suite.seeds)
    agg = pd.read_csv(quick / "report" / "aggregates.csv")
    assert set(agg["group"]) == {"all tasks", "fully observable", "partially observable"}
    lstm = agg[(agg["algo"] == "ppo_lstm") & (agg["group"] == "all tasks")].iloc[0]
    assert lstm["n_tasks"] == len(PARTIALLY_OBSERVABLE)
    tasks_md = (quick / "report" / "tasks.md").read_text()
    assert tasks_md.count("### ") == len(suite.tasks) and "not applicable: qrdqn" in tasks_md


def test_the_reports_name_the_machine_the_runs_ran_on(quick: Path) -> None:
    """Wall-clock seconds compare only within one machine: every report names the CPU of its runs."""
    suite = load_any_spec(SPEC)
    n_runs = sum(len(t.spec.algos) for t in suite.tasks) * len(suite.seeds)
    assert f"The runs ran on {cpu_name()}: {n_runs} runs." in (quick / "report" / "report.md").read_text()
    uris_runs = len(next(t for t in suite.tasks if t.name == "uris").spec.algos) * len(suite.seeds)
    assert f"The runs ran on {cpu_name()}: {uris_runs} runs." in (quick / "uris" / "report" / "report.md").read_text()


def test_runs_on_two_machines_are_counted_apart(tmp_path: Path) -> None:
    spec = {"algos": [{"label": "a"}, {"label": "b"}], "seeds": [0, 1]}
    for label, seed, cpu in (("a", 0, "CPU X"), ("a", 1, "CPU X"), ("b", 0, "CPU Y"), ("b", 1, None)):
        (tmp_path / label / f"seed-{seed}").mkdir(parents=True)
        result = {"status": "ok"} | ({"cpu": cpu} if cpu else {})
        (tmp_path / label / f"seed-{seed}" / "result.json").write_text(json.dumps(result))
    counts = run_machines(tmp_path, spec)
    assert counts == {"CPU X": 2, "CPU Y": 1, "not recorded": 1}
    assert machines_sentence(counts) == (
        "The runs ran on CPU X: 2 runs; CPU Y: 1 run; not recorded: 1 run. "
        "Wall-clock seconds compare only between runs on the same machine."
    )


def test_tensorboard_shows_the_suite(quick: Path) -> None:
    from test_report_comparison import TensorBoard, unresolved_charts

    board = TensorBoard(quick)
    try:
        runs = {f"report/tb/suite/{a}" for a in ALGOS} | {"report/tb/suite_tables", "uris/report/tb/threshold"}
        assert runs <= set(board.wait_for_runs(runs, timeout=120))
        board.wait_for_tags(runs - {"report/tb/suite_tables"}, timeout=180)
        assert unresolved_charts(board) == []
        agg = pd.read_csv(quick / "report" / "aggregates.csv").set_index(["group", "algo"])
        for algo in ALGOS:
            (point,) = board.get("/data/plugin/scalars/scalars", run=f"report/tb/suite/{algo}", tag="suite/final/iqm")
            assert point[2] == pytest.approx(agg.loc[("all tasks", algo), "iqm"], rel=1e-5, abs=1e-6)
    finally:
        board.close()
