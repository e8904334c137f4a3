"""The experiment spec: ``grid``, ``cells`` and ``multirun`` sections (no training here)."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from sb3_olpomdp.cli import main
from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.run.compare import make_tasks
from sb3_olpomdp.harness.run.multirun import cell_meta
from sb3_olpomdp.harness.run.reproduce import _to_train, reproduce_tasks
from sb3_olpomdp.harness.run.reproduce_args import VARIANT_DEFAULTS, build_parser, setting_meta
from sb3_olpomdp.harness.spec.comparison import load_spec, parse_spec

REPO = Path(__file__).resolve().parents[1]
MULTIRUN = {
    "name": "tiny",
    "env": "URIS/TargetFollowingFixed-v0",
    "algos": {"olpomdp": {"policy_kwargs": {"net_arch": [3]}}},
    "seeds": [2],
    "multirun": {"runs": 3, "episodes": 200, "bin": 50, "chunk": 50},
    "grid": {"learning_rate": [1.0e-3, 1.0e-4], "beta": [0.9, 0.99]},
}
SB3 = {
    "name": "grid",
    "env": "URIS/TargetFollowingFixed-v0",
    "algos": ["olpomdp"],
    "seeds": 1,
    "n_timesteps": 1000,
    "eval": {"freq": 500},
    "threshold": -150,
    "grid": {"learning_rate": [1.0e-3, 1.0e-4]},
}


def _with(base: dict, **changes) -> dict:
    raw = copy.deepcopy(base)
    for key, value in changes.items():
        if value is None:
            raw.pop(key, None)
        else:
            raw[key] = value
    return raw


def test_the_grid_is_the_cartesian_product_with_the_papers_names(tmp_path):
    spec = parse_spec(MULTIRUN)
    assert [a.label for a in spec.algos] == ["a0.001_b0.9", "a0.001_b0.99", "a0.0001_b0.9", "a0.0001_b0.99"]
    assert [(a.hyperparams["learning_rate"], a.hyperparams["beta"]) for a in spec.algos] == [
        (1e-3, 0.9),
        (1e-3, 0.99),
        (1e-4, 0.9),
        (1e-4, 0.99),
    ]
    tasks = make_tasks(spec, tmp_path)
    assert [Path(t.run_dir).relative_to(tmp_path.resolve()).as_posix() for t in tasks][0] == "a0.001_b0.9/seed-2"
    assert all(t.engine == "fused" and t.extra["multirun"]["runs"] == 3 for t in tasks)
    assert tasks[0].n_timesteps == 200 * 500


def test_cells_override_runs_and_grids_take_env_and_policy_kwargs(tmp_path):
    grid = {"env_kwargs.actions": ["single", "combined"], "policy_kwargs.net_arch": [[3], [4, 2]]}
    cells = {"actions-combined_net_arch-4x2": {"runs": 5, "learning_rate": 1.0e-2}}
    raw = _with(MULTIRUN, grid=grid, cells=cells)
    spec = parse_spec(raw)
    labels = [
        "actions-single_net_arch-3",
        "actions-single_net_arch-4x2",
        "actions-combined_net_arch-3",
        "actions-combined_net_arch-4x2",
    ]
    assert [a.label for a in spec.algos] == labels
    last = make_tasks(spec, tmp_path)[-1]
    assert last.env_kwargs == {"actions": "combined"} and last.extra["multirun"]["runs"] == 5
    assert last.hyperparams["policy_kwargs"] == {"net_arch": [4, 2]} and last.hyperparams["learning_rate"] == 1e-2
    assert cell_meta(last)["actions"] == "combined" and cell_meta(last)["net_arch"] == [4, 2]


def test_a_grid_over_a_comparison_labels_every_algo_and_cell(tmp_path):
    spec = parse_spec(_with(SB3, algos=["olpomdp", "ppo"]))
    labels = [t.label for t in make_tasks(spec, tmp_path)]
    assert labels == ["olpomdp_a0.001", "olpomdp_a0.0001", "ppo_a0.001", "ppo_a0.0001"]
    single = make_tasks(parse_spec(SB3), tmp_path)
    assert [(t.label, t.hyperparams["learning_rate"], t.engine) for t in single] == [
        ("a0.001", 1e-3, "sb3"),
        ("a0.0001", 1e-4, "sb3"),
    ]


@pytest.mark.parametrize(
    "base, changes, words",
    [
        (MULTIRUN, {"grid": {"learning_rate": []}}, "'grid.learning_rate' must be a non-empty list"),
        (MULTIRUN, {"grid": {"beta": 0.9}}, "'grid.beta' must be a non-empty list"),
        (MULTIRUN, {"grid": {"beta": [0.9, 0.9]}}, "'grid.beta' has duplicates"),
        (MULTIRUN, {"grid": []}, "'grid' must be a non-empty mapping"),
        (MULTIRUN, {"grid": {"lerning_rate": [1.0]}}, "lerning_rate"),
        (MULTIRUN, {"grid": {"env_kwargs.": [1]}}, "names no key after 'env_kwargs.'"),
        (MULTIRUN, {"grid": {"n_timesteps": [1]}}, "'grid.n_timesteps' cannot be varied"),
        (MULTIRUN, {"grid": {"env_kwargs.actions": ["both"]}}, "actions"),
        (MULTIRUN, {"grid": {"beta": [0.9]}, "cells": {"b0.5": {"runs": 2}}}, "not a cell of the grid; cells: b0.9"),
        (MULTIRUN, {"cells": {"a0.001_b0.9": {"beta": 0.5}}}, "sets an axis of the grid"),
        (MULTIRUN, {"cells": {"a0.001_b0.9": {"runs": 0}}}, "'cells.a0.001_b0.9.runs' must be a positive int"),
        (MULTIRUN, {"grid": None, "cells": {"x": {"runs": 2}}}, "'cells' needs a 'grid'"),
        (MULTIRUN, {"n_timesteps": 1000}, "'n_timesteps' is not used with 'multirun'"),
        (MULTIRUN, {"multirun": {"runs": 2}}, "missing key 'multirun.episodes'"),
        (MULTIRUN, {"multirun": {"runs": 2, "episodes": 75}}, "must be a multiple of multirun.bin (50)"),
        (MULTIRUN, {"multirun": {"runs": 2, "episodes": 100, "bins": 5}}, "unknown key 'multirun.bins'"),
        (MULTIRUN, {"engine": {"olpomdp": "sb3"}}, "runs on engine 'fused'"),
        (SB3, {"grid": {"runs": [2]}}, "'grid.runs' needs a 'multirun' section"),
        (MULTIRUN, {"grid": {"beta": [0.9, 1.5]}}, "(grid cell b1.5): beta=1.5 is not allowed"),
        (MULTIRUN, {"grid": {"step_rule": ["sgd", "nesterov"]}}, "step_rule"),
        (SB3, {"grid": {"learning_rate": [1.0e-3], "gamma": [0.9]}}, "gamma"),
    ],
)
def test_bad_grids_name_the_key(base, changes, words):
    with pytest.raises(UsageError, match=None) as err:
        parse_spec(_with(base, **changes))
    assert words in str(err.value), str(err.value)


def test_a_bad_grid_exits_2_with_one_line(tmp_path, capsys):
    path = tmp_path / "bad.yml"
    path.write_text(yaml.safe_dump(_with(MULTIRUN, grid={"beta": [0.9, 0.9]}), sort_keys=False))
    assert main(["compare", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "grid.beta" in err[0] and "duplicates" in err[0]
    assert not (tmp_path / "out").exists()


VARIANTS = [
    [],
    [
        "--baseline",
        "average",
        "--baseline-rate",
        "0.1",
        "--trace-reset",
        "--step-rule",
        "adam",
        "--step-rule-kwargs",
        '{"beta1": 0.8, "beta2": 0.999}',
        "--init",
        "default",
        "--obs-scale",
        "0.05",
        "0.25",
        "0.5",
        "0.5",
    ],
    [
        "--protocol",
        "random",
        "--eval-protocol",
        "fixed",
        "--eval-every",
        "50",
        "--actions",
        "combined",
        "--init",
        "uniform",
        "--init-scale",
        "2",
        "--coefficients",
        '{"gamma_x": 6.0}',
        "--net-arch",
        "4",
        "2",
    ],
]


@pytest.mark.parametrize("argv", VARIANTS)
def test_the_spec_of_the_flags_records_what_reproduce_always_recorded(tmp_path, argv):
    """The meta of every cell of the spec that ``reproduce`` builds is ``setting_meta`` of its arguments (so settings
    saved before the spec existed are recognised, and new ones read as they always did)."""
    args = build_parser().parse_args(
        ["--alpha", "1e-4", "1e-5", "--beta", "0.99", "--runs", "4", "--episodes", "100", "--out", str(tmp_path), *argv]
    )
    tasks = reproduce_tasks(args, tmp_path)
    assert [t.label for t in tasks] == ["a0.0001_b0.99", "a1e-05_b0.99"]
    for task, alpha in zip(tasks, (1e-4, 1e-5), strict=True):
        assert cell_meta(task) == setting_meta(args, alpha, 0.99)
    assert set(VARIANT_DEFAULTS) >= set(cell_meta(tasks[0])) - {
        "alpha",
        "beta",
        "runs",
        "episodes",
        "protocol",
        "seed",
        "bin",
        "net_arch",
    }


def test_the_paper_spec_describes_the_committed_settings():
    """comparisons/paper.yml's cells are the committed settings of comparisons/results/paper/ (same alpha, beta,
    runs, episodes, protocol, seed, bin, net: ``reproduce --spec`` finds them done)."""
    spec = load_spec(REPO / "comparisons" / "paper.yml")
    tasks = make_tasks(spec, REPO / "runs" / "unused")
    assert len(tasks) == 9
    for task in tasks:
        with np.load(REPO / "comparisons" / "results" / "paper" / "settings" / f"{task.label}.npz") as data:
            saved = json.loads(str(data["meta"]))
            assert data["binned"].shape == (saved["runs"], 2000)
        assert {k: v for k, v in saved.items() if k not in ("seconds", "env_steps", "command")} == cell_meta(task)
    assert {t.label: t.extra["multirun"]["runs"] for t in tasks}["a1e-05_b0.999"] == 100
    assert sorted(t.extra["multirun"]["runs"] for t in tasks) == [20] * 8 + [100]
    # so `reproduce --spec comparisons/paper.yml --out comparisons/results/paper` has nothing to train
    assert _to_train(REPO / "comparisons" / "results" / "paper", tasks, 1) == []
