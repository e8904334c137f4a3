"""comparisons/suite_quick.yml: every task and algorithm of the study (issue 27), run end to end at tiny budgets --
compare, report, and the TensorBoard data read back from a real TensorBoard server."""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import pandas as pd
import pytest
import yaml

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
    """The suite run and reported with one seed: every cell once (its runs are mostly start-up: two seeds would
    double the test's minutes and test nothing more); the spec run is ``quick.parent / SPEC.name``."""
    root = tmp_path_factory.mktemp("suite_quick")
    spec = yaml.safe_load(SPEC.read_text())
    (root / SPEC.name).write_text(yaml.safe_dump(spec | {"seeds": 1}, sort_keys=False))
    out = root / "out"
    assert compare_main([str(root / SPEC.name), "--out", str(out), "--jobs", "2", "--no-progress"]) == 0
    from sb3_olpomdp.harness.report.sweep import report_main

    assert report_main([str(out)]) == 0
    return out


def test_every_run_finished_and_every_task_reported(quick: Path) -> None:
    suite = load_any_spec(quick.parent / SPEC.name)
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
    suite = load_any_spec(quick.parent / SPEC.name)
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
    assert machines_sentence(Counter({"not recorded": 3})) == machines_sentence(Counter()) == ""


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


def _claims():  # noqa: ANN202 - the study's tool, tools/suite_claims.py
    import importlib
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
    return importlib.import_module("suite_claims")


def test_claims_apply_the_readme_rules_to_every_cell_of_the_report(quick: Path) -> None:
    claims = _claims()
    assert claims.main([str(quick)]) == 0
    text = (quick / "claims.md").read_text()
    suite = load_any_spec(quick.parent / SPEC.name)
    olpomdp = [label for label, algo in suite.algos.items() if algo == "olpomdp"]
    assert olpomdp == ["olpomdp", "olpomdp_variant"]
    for x in (*olpomdp, "ars", "a2c", "ppo"):
        assert text.count(f"- **{x}**: C1 ") == 1, x
    for task in suite.tasks:
        ran = {a.label for a in task.spec.algos}
        rows = [line for line in text.splitlines() if line.startswith(f"| {task.name} ")]
        assert len(rows) == len(ran & set(olpomdp)) * len(ran & {"dqn", "qrdqn"}), task.name
    assert "Not measured yet" in text  # no cost.csv in the quick suite's folder


def test_c3_verdict_reads_seeds_first_then_median_steps() -> None:
    claims = _claims()

    def row(converged: int, steps: float | None) -> pd.Series:
        return pd.Series(
            {"n_seeds": 5, "n_converged": converged, "fraction_converged": converged / 5, "steps_median": steps}
        )

    assert claims.c3_verdict(row(0, None), row(0, None)) == "nothing (neither reaches it)"
    assert claims.c3_verdict(row(2, 1000.0), row(5, 9000.0)) == "slower"  # fewer seeds, though sooner
    assert claims.c3_verdict(row(5, 9000.0), row(5, 1000.0)) == "slower"
    assert claims.c3_verdict(row(5, 1000.0), row(5, 9000.0)) == "faster"
    assert claims.c3_verdict(row(1, 5000.0), row(0, None)) == "faster"
    assert claims.c3_verdict(row(3, 5000.0), row(3, 5000.0)) == "the same"


def test_c1_holds_only_when_every_interval_lies_above_one_half() -> None:
    claims = _claims()
    rows = []
    for group, (low_dqn, low_qr, p) in {
        "partially observable": (0.55, 0.6, 0.8),
        "fully observable": (0.2, 0.6, 0.5),
    }.items():
        rows += [
            {"group": group, "algo_x": "x", "algo_y": "dqn", "p_x_better": p, "ci_low": low_dqn, "ci_high": 0.9},
            {"group": group, "algo_x": "x", "algo_y": "qrdqn", "p_x_better": p, "ci_low": low_qr, "ci_high": 0.9},
        ]
    poi = pd.DataFrame(rows)
    assert (
        claims.c1(poi, ["x"], ["dqn", "qrdqn"])[-1] == "- **x**: C1 holds, and as a claim about partial observability."
    )
    poi.loc[(poi.group == "fully observable") & (poi.algo_y == "dqn"), ["ci_low", "p_x_better"]] = (0.7, 0.9)
    poi.loc[(poi.group == "fully observable") & (poi.algo_y == "qrdqn"), "p_x_better"] = 0.9
    assert claims.c1(poi, ["x"], ["dqn", "qrdqn"])[-1].endswith("as much on the fully observable tasks.")
    poi.loc[(poi.group == "partially observable") & (poi.algo_y == "qrdqn"), "ci_low"] = 0.45
    assert "does not hold" in claims.c1(poi, ["x"], ["dqn", "qrdqn"])[-1]


def test_c2_holds_only_when_cheaper_than_every_value_method_on_every_task() -> None:
    claims = _claims()
    cost = pd.DataFrame(
        [
            {"task": "a", "algo": "olpomdp", "learner us/step": 50.0},
            {"task": "a", "algo": "dqn", "learner us/step": 400.0},
            {"task": "b", "algo": "olpomdp", "learner us/step": 60.0},
            {"task": "b", "algo": "dqn", "learner us/step": 300.0},
            {"task": "b", "algo": "qrdqn", "learner us/step": 55.0},
        ]
    )
    assert claims.c2(cost, ["olpomdp"], ["dqn", "qrdqn"])[-1] == (
        "- **olpomdp**: C2 does not hold (not cheaper than qrdqn on b)."
    )
    cost.loc[4, "learner us/step"] = 600.0
    assert claims.c2(cost, ["olpomdp"], ["dqn", "qrdqn"])[-1] == "- **olpomdp**: C2 holds."
