"""``sb3-olpomdp reproduce`` and the harness entry point ``train_fused``."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from tbparse import SummaryReader

from sb3_olpomdp.cli import main
from sb3_olpomdp.fused.comparison import train_fused
from sb3_olpomdp.fused.reproduce import build_parser, first_reach, partial_path, run_setting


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
    assert set(out) == {"final_mean_reward", "elapsed_seconds"} and out["elapsed_seconds"] > 0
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
