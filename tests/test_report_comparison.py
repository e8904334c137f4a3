"""The report as a comparison: its TensorBoard data served by a real TensorBoard server, its figures and tables
for readers, and ``report --compare`` across several sweeps. One small real sweep (CartPole, budgets 16x apart)."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import time
import urllib.parse
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest
import yaml
from test_harness_compare import TINY

from sb3_olpomdp.cli import main as cli_main
from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.report.curves import curve_vs_steps
from sb3_olpomdp.harness.report.figures import use_log_axis
from sb3_olpomdp.harness.report.sweep import report_main, write_report
from sb3_olpomdp.harness.report.tables import human_count, human_fraction, human_return, human_seconds
from sb3_olpomdp.harness.run.compare import compare_main

SMALL = {**TINY, "name": "small", "n_timesteps": {"olpomdp": 16384, "ppo": 1024}}
SMALL["eval"] = {**TINY["eval"], "freq": 1024}
ALGOS = ("olpomdp", "ppo")


@pytest.fixture(scope="module")
def sweep(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real sweep, reported twice: the second time with the threshold at the median of all evaluations, so
    that some runs converge and some may not (and a rerun must replace, not add to, the TensorBoard data)."""
    root = tmp_path_factory.mktemp("small")
    spec = root / "small.yml"
    spec.write_text(yaml.safe_dump(SMALL))
    out = root / "out"
    assert compare_main([str(spec), "--out", str(out), "--jobs", "2", "--no-progress"]) == 0
    write_report(out)
    stored = yaml.safe_load((out / "spec.yml").read_text())
    stored["threshold"] = float(pd.read_csv(out / "report" / "eval.csv")["mean_reward"].median())
    (out / "spec.yml").write_text(yaml.safe_dump(stored))
    write_report(out)
    return out


# ------------------------------------------------------------------------------------- TensorBoard server
class TensorBoard:
    """A real ``tensorboard`` process on 127.0.0.1 and a free port, queried over HTTP."""

    def __init__(self, logdir: Path) -> None:
        cmd = [
            sys.executable,
            "-m",
            "tensorboard.main",
            "--logdir",
            str(logdir),
            "--host",
            "127.0.0.1",
            "--port",
            "0",
            "--load_fast",
            "false",
            "--reload_interval",
            "0",
        ]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.url = self._wait_for_url()

    def _wait_for_url(self, timeout: float = 60.0) -> str:
        assert self.proc.stdout is not None
        deadline = time.monotonic() + timeout
        lines = []
        while time.monotonic() < deadline:
            line = self.proc.stdout.readline()
            if not line and self.proc.poll() is not None:
                break
            lines.append(line)
            found = re.search(r"(http://127\.0\.0\.1:\d+)/", line)
            if found:
                return found.group(1)
        raise AssertionError(f"tensorboard did not start: {''.join(lines)[-2000:]}")

    def get(self, path: str, **params: str) -> Any:
        query = f"?{urllib.parse.urlencode(params)}" if params else ""
        with urllib.request.urlopen(f"{self.url}{path}{query}", timeout=30) as r:
            return json.loads(r.read())

    def post(self, path: str, body: dict[str, Any]) -> Any:
        req = urllib.request.Request(
            f"{self.url}{path}", data=json.dumps(body).encode(), headers={"Content-Type": "application/json"}
        )
        with urllib.request.urlopen(req, timeout=30) as r:
            return json.loads(r.read())

    def wait_for_runs(self, runs: set[str], timeout: float = 60.0) -> list[str]:
        deadline = time.monotonic() + timeout
        while True:
            listed = self.get("/data/runs")
            if runs <= set(listed) or time.monotonic() > deadline:
                return listed
            time.sleep(0.5)

    def wait_for_tags(self, runs: set[str], timeout: float = 120.0) -> dict[str, Any]:
        """The scalars' tags once every run of ``runs`` has some (TensorBoard lists a run before it has read it)."""
        deadline = time.monotonic() + timeout
        while True:
            tags = self.get("/data/plugin/scalars/tags")
            if all(tags.get(run) for run in runs) or time.monotonic() > deadline:
                return tags
            time.sleep(0.5)

    def close(self) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


@pytest.fixture(scope="module")
def board(sweep: Path) -> Iterator[TensorBoard]:
    tb = TensorBoard(sweep)
    try:
        yield tb
    finally:
        tb.close()


def _sessions() -> set[str]:
    return {f"report/tb/hparams/{a}/seed-{s}" for a in ALGOS for s in (0, 1)}


def test_tensorboard_lists_the_report_runs_beside_the_sweep_runs(sweep: Path, board: TensorBoard) -> None:
    expected = {f"report/tb/mean/{a}" for a in ALGOS} | {"report/tb/threshold", "report/tb/hparams"} | _sessions()
    runs = board.wait_for_runs(expected)
    assert expected <= set(runs)
    for algo in ALGOS:
        for seed in (0, 1):
            assert any(r.startswith(f"{algo}/seed-{seed}") for r in runs), (algo, seed, runs)
    tags = board.get("/data/plugin/scalars/tags")
    tags_of_a_family = ("mean_return", "ci95_low", "ci95_high")
    families = {f"{f}/{t}" for f in ("vs_env_steps", "vs_wallclock_ms") for t in tags_of_a_family}
    for algo in ALGOS:
        assert set(tags[f"report/tb/mean/{algo}"]) == families
    assert set(tags["report/tb/threshold"]) == {"vs_env_steps/threshold", "vs_wallclock_ms/threshold"}


def _scalars(board: TensorBoard, run: str, tag: str) -> pd.DataFrame:
    data = board.get("/data/plugin/scalars/scalars", run=run, tag=tag)
    return pd.DataFrame(data, columns=["wall_time", "step", "value"])


def test_mean_curves_are_the_mean_over_seeds_of_the_evaluations(sweep: Path, board: TensorBoard) -> None:
    board.wait_for_runs({f"report/tb/mean/{a}" for a in ALGOS} | {"report/tb/threshold"})
    tidy = pd.read_csv(sweep / "report" / "eval.csv")
    threshold = float(yaml.safe_load((sweep / "spec.yml").read_text())["threshold"])
    for algo in ALGOS:
        expected = tidy[tidy["algo"] == algo].groupby("step")["mean_reward"].mean()
        mean = _scalars(board, f"report/tb/mean/{algo}", "vs_env_steps/mean_return")
        # one point per evaluation step, even though the report was written twice
        assert mean["step"].tolist() == expected.index.tolist()
        np.testing.assert_allclose(mean["value"], expected.to_numpy(), rtol=1e-6)
        low = _scalars(board, f"report/tb/mean/{algo}", "vs_env_steps/ci95_low")["value"].to_numpy()
        high = _scalars(board, f"report/tb/mean/{algo}", "vs_env_steps/ci95_high")["value"].to_numpy()
        assert np.all(low <= mean["value"].to_numpy() + 1e-4) and np.all(mean["value"].to_numpy() <= high + 1e-4)
        ms = _scalars(board, f"report/tb/mean/{algo}", "vs_wallclock_ms/mean_return")
        elapsed = 1000 * tidy[tidy["algo"] == algo]["elapsed_seconds"]
        assert ms["step"].iloc[0] >= elapsed.min() - 1 and abs(ms["step"].iloc[-1] - elapsed.max()) <= 1
        # TensorBoard's "Relative" axis reads the same wall-clock time
        relative = ms["wall_time"] - ms["wall_time"].iloc[0]
        np.testing.assert_allclose(relative, (ms["step"] - ms["step"].iloc[0]) / 1000, atol=2e-3)
    line = _scalars(board, "report/tb/threshold", "vs_env_steps/threshold")
    assert len(line) >= 2 and np.allclose(line["value"], threshold)
    assert line["step"].max() == tidy["step"].max()


def test_hparams_sessions_carry_hyperparameters_and_the_convergence_numbers(sweep: Path, board: TensorBoard) -> None:
    board.wait_for_runs(_sessions() | {"report/tb/hparams"})
    experiment = board.post("/data/plugin/hparams/experiment", {"experimentName": ""})
    names = {h["name"] for h in experiment["hparamInfos"]}
    assert {"algo", "seed", "learning_rate", "n_timesteps", "engine"} <= names
    metrics = {m["name"]["tag"] for m in experiment["metricInfos"]}
    assert metrics == {"final_return", "steps_to_threshold", "seconds_to_threshold", "converged"}

    request = {
        "startIndex": 0,
        "sliceSize": 100,
        "allowedStatuses": ["STATUS_SUCCESS", "STATUS_UNKNOWN"],
        "colParams": [],
    }
    groups = board.post("/data/plugin/hparams/session_groups", request)["sessionGroups"]
    per_seed = pd.read_csv(sweep / "report" / "convergence_per_seed.csv").set_index(["algo", "seed"])
    assert len(groups) == len(per_seed) == 4
    steps_of: dict[str, list[float]] = {a: [] for a in ALGOS}
    for g in groups:
        algo, seed = g["hparams"]["algo"], int(g["hparams"]["seed"])
        assert g["name"] == f"{algo}/seed-{seed}"
        assert g["hparams"]["n_timesteps"] == SMALL["n_timesteps"][algo]
        if algo == "olpomdp":
            assert g["hparams"]["learning_rate"] == pytest.approx(1.0e-2)
        values = {m["name"]["tag"]: m["value"] for m in g["metricValues"]}
        row = per_seed.loc[(algo, seed)]
        assert values["final_return"] == pytest.approx(row["final_mean_reward"], rel=1e-6)
        assert values["converged"] == float(row["converged"])
        if row["converged"]:
            assert values["steps_to_threshold"] == row["steps_to_threshold"]
            assert values["seconds_to_threshold"] == pytest.approx(row["seconds_to_threshold"], rel=1e-6)
            steps_of[algo].append(values["steps_to_threshold"])
        else:
            assert "steps_to_threshold" not in values and "seconds_to_threshold" not in values
    conv = pd.read_csv(sweep / "report" / "convergence.csv").set_index("algo")
    for algo in ALGOS:
        assert conv.loc[algo, "n_converged"] == len(steps_of[algo])
        if steps_of[algo]:
            assert conv.loc[algo, "steps_median"] == pytest.approx(np.median(steps_of[algo]))


def test_custom_scalars_layout_puts_every_mean_curve_on_one_chart(board: TensorBoard) -> None:
    board.wait_for_runs({"report/tb/threshold"})
    layout = board.get("/data/plugin/custom_scalars/layout")
    charts = [c for cat in layout["category"] for c in cat["chart"]]
    multiline = [c["multiline"]["tag"] for c in charts if "multiline" in c]
    assert ["^vs_env_steps/(mean_return|threshold)$"] in multiline
    assert ["^vs_wallclock_ms/(mean_return|threshold)$"] in multiline
    margins = [c["margin"]["series"][0] for c in charts if "margin" in c]
    expected = {"value": "vs_env_steps/mean_return", "lower": "vs_env_steps/ci95_low"}
    expected["upper"] = "vs_env_steps/ci95_high"
    assert expected in margins


def unresolved_charts(board: TensorBoard) -> list[str]:
    """Every problem TensorBoard's custom-scalars dashboard would show, by its own rules: a multiline chart
    whose tag regexes match no tag of any run, a margin chart with no run holding all three of a series' tags,
    and "Missing Tags" -- a run holding some of a series' tags but not all (the margin card's check), or
    steps that differ between them."""
    layout = board.get("/data/plugin/custom_scalars/layout")
    tags = board.get("/data/plugin/scalars/tags")
    problems = [] if layout.get("category") else ["no custom-scalars layout"]
    for category in layout["category"]:
        for chart in category["chart"]:
            title = f"{category['title']} / {chart['title']}"
            if "multiline" in chart:
                for regex in chart["multiline"]["tag"]:
                    if not any(re.search(regex, tag) for run_tags in tags.values() for tag in run_tags):
                        problems.append(f"{title}: no tag matches {regex!r}")
                continue
            for series in chart["margin"]["series"]:
                wanted = [series["value"], series["lower"], series["upper"]]
                complete = [run for run, run_tags in tags.items() if all(t in run_tags for t in wanted)]
                if not complete:
                    problems.append(f"{title}: no run has all of {wanted}")
                for run, run_tags in tags.items():
                    held = [t for t in wanted if t in run_tags]
                    if held and len(held) < 3:
                        problems.append(f"{title}: Missing Tags in run {run!r}: {sorted(set(wanted) - set(held))}")
                for run in complete:
                    steps = [[p[1] for p in board.get("/data/plugin/scalars/scalars", run=run, tag=t)] for t in wanted]
                    if not steps[0] == steps[1] == steps[2]:
                        problems.append(f"{title}: steps differ between {wanted} in run {run!r}")
    return problems


def test_every_custom_scalars_chart_resolves_its_tags(board: TensorBoard) -> None:
    runs = {"report/tb/threshold"} | {f"report/tb/mean/{a}" for a in ALGOS}
    board.wait_for_runs(runs)
    board.wait_for_tags(runs)
    assert unresolved_charts(board) == []


# ------------------------------------------------------------------------------------- figures and tables
@pytest.mark.parametrize(
    "fmt, value, text",
    [
        (human_count, 1_730_000, "1.73M"),
        (human_count, 160_000, "160k"),
        (human_count, 950, "950"),
        (human_count, float("nan"), "—"),
        (human_seconds, 13.24, "13.2 s"),
        (human_seconds, 1234.4, "1,234 s"),
        (human_fraction, 0.9, "90%"),
        (human_return, -1204.2, "-1,204"),
        (human_return, -96.42, "-96.4"),
    ],
)
def test_human_numbers(fmt: Any, value: float, text: str) -> None:
    assert fmt(value) == text


def test_log_x_axis_only_when_budgets_differ_by_more_than_10x(sweep: Path) -> None:
    tidy = pd.read_csv(sweep / "report" / "eval.csv")
    assert use_log_axis(curve_vs_steps(tidy))  # 16,384 vs 1,024 steps
    assert not use_log_axis(curve_vs_steps(tidy[tidy["algo"] == "ppo"]))
    short = tidy[(tidy["algo"] == "ppo") | (tidy["step"] <= 8192)]  # 8,192 vs 1,024: 8x
    assert not use_log_axis(curve_vs_steps(short))


def test_console_prints_the_short_table_ranked_by_median_time_to_threshold(
    sweep: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert report_main([str(sweep)]) == 0
    printed = capsys.readouterr().out
    assert "seeds converged" in printed and "wall-clock to" in printed
    assert "steps_median_ci_low" not in printed and "median_ci" not in printed
    conv = pd.read_csv(sweep / "report" / "convergence.csv")
    conv["neg"] = -conv["fraction_converged"]
    order = conv.sort_values(["seconds_median", "neg", "steps_median", "algo"], na_position="last")["algo"].tolist()
    rows = [line.split("|")[2].strip() for line in printed.splitlines() if re.match(r"\|\s*\d+\s*\|", line)]
    assert rows == order
    for name in ("summary.md", "convergence.md", "report.md"):
        assert not re.search(r"\de[+-]\d", (sweep / "report" / name).read_text()), name  # no 1.73e+06


# ------------------------------------------------------------------------------------- report --compare
def test_compare_reports_several_sweeps_side_by_side(sweep: Path, tmp_path: Path) -> None:
    again = tmp_path / "again"
    shutil.copytree(sweep, again, ignore=shutil.ignore_patterns("report"))  # stands for a second session
    both = tmp_path / "both"
    assert cli_main(["report", "--compare", str(sweep), str(again), "--out", str(both)]) == 0
    merged = pd.read_csv(both / "report" / "convergence.csv").set_index("algo")
    single = pd.read_csv(sweep / "report" / "convergence.csv").set_index("algo")
    assert sorted(merged.index) == sorted(f"{d}/{a}" for d in ("again", sweep.name) for a in ALGOS)
    for d in ("again", sweep.name):
        for algo in ALGOS:
            for col in ("n_seeds", "n_converged", "steps_median", "seconds_median"):
                assert merged.loc[f"{d}/{algo}", col] == pytest.approx(single.loc[algo, col], nan_ok=True), col
    assert (both / "report" / "tb" / "mean" / "again" / "olpomdp").is_dir()
    assert str(again) in (both / "report" / "report.md").read_text()


def _copy_with_spec(sweep: Path, copy: Path, **changes: Any) -> Path:
    """A copy of ``sweep`` (its report left out) whose stored spec has ``changes``."""
    shutil.copytree(sweep, copy, ignore=shutil.ignore_patterns("report"))
    spec = yaml.safe_load((copy / "spec.yml").read_text())
    (copy / "spec.yml").write_text(yaml.safe_dump(spec | changes))
    return copy


def test_compare_refuses_sweeps_with_different_thresholds(
    sweep: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    threshold = yaml.safe_load((sweep / "spec.yml").read_text())["threshold"]
    other = _copy_with_spec(sweep, tmp_path / "other", threshold=threshold + 1)
    assert cli_main(["report", "--compare", str(sweep), str(other), "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "threshold" in err and str(other) in err
    assert cli_main(["report", "--compare", str(sweep), "--out", str(tmp_path / "x")]) == 2
    assert "at least two" in capsys.readouterr().err
    assert cli_main(["report", "--compare", str(sweep), str(other)]) == 2
    assert "--out" in capsys.readouterr().err


def test_compare_refuses_to_mix_multirun_sweeps_with_runs_of_single_learners(
    sweep: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # the same env and threshold, but cells of R runs
    cells = _copy_with_spec(sweep, tmp_path / "cells", multirun={"runs": 2, "episodes": 100, "bin": 50})
    assert cli_main(["report", "--compare", str(cells), str(sweep), "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "multirun" in err and str(sweep) in err
    assert not (tmp_path / "x").exists()


def test_compare_names_folders_by_their_shortest_distinct_suffix(tmp_path: Path) -> None:
    from sb3_olpomdp.harness.report.compare import folder_tags

    a, b, c = tmp_path / "x" / "runs", tmp_path / "y" / "runs", tmp_path / "y" / "other"
    assert folder_tags([a, c]) == ["runs", "other"]
    assert folder_tags([a, b]) == ["x/runs", "y/runs"]
    with pytest.raises(UsageError, match="same folder twice"):
        folder_tags([a, a])
