"""``sb3-olpomdp reproduce`` and the harness entry point ``train_fused``."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from tbparse import SummaryReader

from sb3_olpomdp.cli import main
from sb3_olpomdp.fused.engine import FusedOLPOMDP
from sb3_olpomdp.harness.report.multirun import first_reach
from sb3_olpomdp.harness.run.fused import train_fused
from sb3_olpomdp.harness.run.reproduce_args import build_parser, partial_path, run_setting, setting_meta


def test_reproduce_writes_every_output_and_resumes(tmp_path, capsys):
    args = [
        "--alpha",
        "1e-4",
        "--beta",
        "0.99",
        "0.9",
        "--runs",
        "2",
        "--episodes",
        "100",
        "--out",
        str(tmp_path),
    ]
    assert main(["reproduce", *args, "--no-progress"]) == 0
    for name in ("curves.csv", "summary.csv", "summary.md", "fig_alpha_0.0001.png", "fig9_trajectory.png"):
        assert (tmp_path / name).stat().st_size > 0, name
    curves = pd.read_csv(tmp_path / "curves.csv")
    assert set(curves["beta"]) == {0.99, 0.9} and sorted(set(curves["episode"])) == [50, 100]
    with np.load(tmp_path / "settings" / "a0.0001_b0.99.npz") as data:
        assert data["binned"].shape == (2, 2) and data["theta"].shape == (2, 31)
        assert json.loads(str(data["meta"]))["runs"] == 2
    tb = SummaryReader(str(tmp_path / "tb" / "a0.0001_b0.99")).scalars
    assert set(tb["tag"]) == {"reproduce/mean_return", "reproduce/std_return"}
    assert sorted(tb["step"].unique()) == [50, 100]
    summary = (tmp_path / "summary.md").read_text()
    assert "| 0.0001 | 0.99 | 2 |" in summary
    capsys.readouterr()
    assert main(["reproduce", *args, "--no-progress", "--no-figures"]) == 0
    assert capsys.readouterr().out.count("skipped") == 2


def test_an_interrupted_setting_resumes_from_its_checkpoint_with_the_same_numbers(tmp_path):
    args = build_parser().parse_args(
        ["--runs", "3", "--episodes", "200", "--bin", "50", "--chunk", "50", "--out", str(tmp_path)]
    )
    (tmp_path / "settings").mkdir()
    whole_binned, whole_theta, _ = run_setting(args, 1e-3, 0.9)
    ckpt = partial_path(tmp_path, 1e-3, 0.9)
    # stopped after 2 of 4 chunks (a session ending), then started again
    assert run_setting(args, 1e-3, 0.9, checkpoint=ckpt, checkpoint_seconds=1e9, max_chunks=2) is None
    with np.load(ckpt) as data:
        assert int(data["done"]) == 100 and not data["binned"][:, 2:].any() and data["binned"][:, :2].all()
    binned, theta, _ = run_setting(args, 1e-3, 0.9, checkpoint=ckpt)
    np.testing.assert_array_equal(binned, whole_binned)
    np.testing.assert_array_equal(theta, whole_theta)
    # a checkpoint of other settings is not resumed
    other = build_parser().parse_args(["--runs", "3", "--episodes", "200", "--seed", "1", "--out", str(tmp_path)])
    binned_other, _, _ = run_setting(other, 1e-3, 0.9, checkpoint=partial_path(tmp_path, 1e-3, 0.9))
    assert not np.array_equal(binned_other, whole_binned)


@pytest.mark.parametrize(
    "args",
    [
        ["--beta", "1.0"],
        ["--alpha", "-1"],
        ["--episodes", "75"],
        ["--runs", "0"],
        ["--protocol", "spiral"],
        ["--nope"],
        ["--baseline", "mean"],
        ["--baseline-rate", "0.1"],
        ["--baseline", "average", "--baseline-rate", "2"],
        ["--step-rule", "nesterov"],
        ["--step-rule", "adam", "--step-rule-kwargs", '{"rho": 0.9}'],
        ["--step-rule", "adam", "--step-rule-kwargs", "beta1=0.9"],
        ["--step-rule", "rmsprop", "--step-rule-kwargs", '{"eps": 0}'],
        ["--init", "xavier"],
        ["--obs-scale", "1", "0", "1", "1"],
        ["--obs-scale", "1", "1"],
    ],
)
def test_reproduce_usage_errors_exit_2(args, capsys):
    assert main(["reproduce", *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "error" in err[0]


def test_first_reach():
    episodes = np.array([50, 100, 150])
    assert first_reach(episodes, np.array([-400.0, -140.0, -110.0]), -150) == 100
    assert np.isnan(first_reach(episodes, np.array([-400.0, -300.0, -200.0]), -150))


def test_train_fused_logs_the_harness_tags(tmp_path):
    hp = {"learning_rate": 1e-4, "beta": 0.99, "policy_kwargs": {"net_arch": [3]}}
    out = train_fused("URIS/TargetFollowingFixed-v0", {}, hp, 0, 2500, 1000, 2, False, str(tmp_path))
    assert set(out) == {"final_mean_reward", "elapsed_seconds", "startup_seconds", "last_eval_step"}
    assert out["elapsed_seconds"] > 0 and out["startup_seconds"] > 0 and out["last_eval_step"] == 2000
    scalars = SummaryReader(str(tmp_path)).scalars
    for tag in ("eval/mean_reward", "eval/std_reward", "eval/elapsed_seconds"):
        assert sorted(scalars[scalars["tag"] == tag]["step"]) == [1000, 2000], tag
    elapsed = scalars[scalars["tag"] == "eval/elapsed_seconds"]["value"].to_numpy()
    assert np.all(np.diff(elapsed) >= 0)
    last = scalars[(scalars["tag"] == "eval/mean_reward") & (scalars["step"] == 2000)]["value"].item()
    assert last == pytest.approx(out["final_mean_reward"])
    assert np.load(tmp_path / "fused_theta.npy").shape == (31,)


@pytest.mark.parametrize(
    "env_id, env_kwargs, hp, match",
    [
        ("CartPole-v1", {}, {}, "URIS"),
        ("URIS/TargetFollowing-v0", {"continuous": True}, {}, "Discrete"),
        ("URIS/TargetFollowing-v0", {}, {"n_steps": 5}, "n_steps"),
        ("URIS/TargetFollowing-v0", {"gamma_z": 1.0}, {}, "gamma_z"),
    ],
)
def test_train_fused_rejects_what_it_cannot_run(tmp_path, env_id, env_kwargs, hp, match):
    with pytest.raises((ValueError, TypeError), match=match):
        train_fused(env_id, env_kwargs, hp, 0, 10, 10, 1, False, str(tmp_path))


#: The meta keys of a setting of the paper's algorithm (the settings already saved have these, and only these).
PAPER_META = {"alpha", "beta", "runs", "episodes", "protocol", "seed", "bin", "net_arch"}
VARIANT_ARGS = [
    "--baseline",
    "average",
    "--trace-reset",
    "--step-rule",
    "adam",
    "--step-rule-kwargs",
    '{"beta1": 0.8, "eps": 1e-8}',
    "--init",
    "default",
    "--obs-scale",
    "0.05",
    "0.25",
    "0.5",
    "0.5",
]


def test_meta_gets_variant_keys_only_when_they_differ_from_the_paper():
    assert set(setting_meta(build_parser().parse_args([]), 1e-5, 0.999)) == PAPER_META
    explicit = ["--baseline", "none", "--step-rule", "sgd", "--init", "ortho", "--step-rule-kwargs", "{}"]
    assert set(setting_meta(build_parser().parse_args(explicit), 1e-5, 0.999)) == PAPER_META
    same_as_default = ["--step-rule", "adam", "--step-rule-kwargs", '{"beta2": 0.999}']
    assert setting_meta(build_parser().parse_args(same_as_default), 1e-5, 0.999) == {
        "alpha": 1e-5,
        "beta": 0.999,
        "runs": 100,
        "episodes": 100_000,
        "protocol": "fixed",
        "seed": 0,
        "bin": 50,
        "net_arch": [3],
        "step_rule": "adam",
    }
    meta = setting_meta(build_parser().parse_args([*VARIANT_ARGS, "--baseline-rate", "0.1"]), 1e-5, 0.999)
    assert {k: v for k, v in meta.items() if k not in PAPER_META} == {
        "baseline": "average",
        "baseline_rate": 0.1,
        "trace_reset": True,
        "step_rule": "adam",
        "step_rule_kwargs": {"beta1": 0.8},
        "init": "default",
        "obs_scale": [0.05, 0.25, 0.5, 0.5],
    }


def test_reproduce_a_variant_records_it_and_keeps_variants_apart(tmp_path, capsys):
    args = ["--alpha", "1e-4", "--beta", "0.99", "--runs", "2", "--episodes", "100", "--out", str(tmp_path)]
    assert main(["reproduce", *args, *VARIANT_ARGS, "--no-progress", "--no-figures"]) == 0
    with np.load(tmp_path / "settings" / "a0.0001_b0.99.npz") as data:
        meta = json.loads(str(data["meta"]))
        theta = data["theta"]
    assert meta["step_rule"] == "adam" and meta["init"] == "default" and meta["trace_reset"] is True
    engine = FusedOLPOMDP(
        n_runs=2,
        learning_rate=1e-4,
        beta=0.99,
        baseline="average",
        trace_reset=True,
        step_rule="adam",
        step_rule_kwargs={"beta1": 0.8},
        init="default",
        obs_scale=[0.05, 0.25, 0.5, 0.5],
    )
    engine.learn_episodes(100)
    np.testing.assert_array_equal(theta, engine.theta)
    capsys.readouterr()
    assert main(["reproduce", *args, *VARIANT_ARGS, "--no-progress", "--no-figures"]) == 0
    assert "skipped" in capsys.readouterr().out
    # the paper's algorithm (or another variant) into the same directory would mix the two: refused
    assert main(["reproduce", *args, "--no-progress", "--no-figures"]) == 2
    assert "another variant" in capsys.readouterr().err


def test_an_interrupted_variant_setting_resumes_with_the_same_numbers(tmp_path):
    argv = [
        "--runs",
        "3",
        "--episodes",
        "200",
        "--chunk",
        "50",
        "--out",
        str(tmp_path),
        "--baseline",
        "average",
        "--baseline-rate",
        "0.05",
        "--step-rule",
        "rmsprop",
        "--trace-reset",
    ]
    args = build_parser().parse_args(argv)
    (tmp_path / "settings").mkdir()
    whole_binned, whole_theta, _ = run_setting(args, 1e-3, 0.9)
    ckpt = partial_path(tmp_path, 1e-3, 0.9)
    assert run_setting(args, 1e-3, 0.9, checkpoint=ckpt, checkpoint_seconds=1e9, max_chunks=2) is None
    with np.load(ckpt) as data:
        assert {"engine_baseline_value", "engine_rmsprop_v"} <= set(data.files)
    binned, theta, _ = run_setting(args, 1e-3, 0.9, checkpoint=ckpt)
    np.testing.assert_array_equal(binned, whole_binned)
    np.testing.assert_array_equal(theta, whole_theta)


def test_train_fused_runs_the_variants(tmp_path):
    hp = {
        "learning_rate": 1e-4,
        "beta": 0.99,
        "policy_kwargs": {"net_arch": [3], "ortho_init": False, "obs_scale": [0.05, 0.3, 0.3, 0.3]},
        "baseline": "average",
        "baseline_rate": 0.1,
        "trace_reset": True,
        "step_rule": "rmsprop",
        "step_rule_kwargs": {"rho": 0.9},
    }
    train_fused("URIS/TargetFollowingFixed-v0", {}, hp, 5, 1200, 1000, 1, False, str(tmp_path))
    engine = FusedOLPOMDP(
        n_runs=1,
        learning_rate=1e-4,
        beta=0.99,
        net_arch=[3],
        protocol="fixed",
        seed=5,
        init="default",
        baseline="average",
        baseline_rate=0.1,
        trace_reset=True,
        step_rule="rmsprop",
        step_rule_kwargs={"rho": 0.9},
        obs_scale=[0.05, 0.3, 0.3, 0.3],
    )
    engine.learn_steps(1200)
    np.testing.assert_array_equal(np.load(tmp_path / "fused_theta.npy"), engine.theta[0])
    record = json.loads((tmp_path / "fused_run.json").read_text())
    assert record["init"] == "default" and record["step_rule"] == "rmsprop" and record["baseline"] == "average"
    assert record["step_rule_kwargs"] == {"rho": 0.9, "eps": 1e-8} and record["trace_reset"] is True


@pytest.mark.parametrize(
    "hp, match",
    [
        ({"step_rule": "nesterov"}, r"step_rule='nesterov' is not allowed: choose one of \['sgd', 'adam', 'rmsprop'\]"),
        ({"baseline": "median"}, "baseline='median'"),
        ({"step_rule": "adam", "step_rule_kwargs": {"momentum": 0.9}}, "step_rule_kwargs"),
        ({"policy_kwargs": {"ortho_init": "no"}}, "ortho_init"),
        ({"policy_kwargs": {"obs_scale": [1.0, 2.0]}}, "obs_scale"),
    ],
)
def test_train_fused_rejects_bad_variants(tmp_path, hp, match):
    with pytest.raises(ValueError, match=match):
        train_fused("URIS/TargetFollowingFixed-v0", {}, hp, 0, 10, 10, 1, False, str(tmp_path))
