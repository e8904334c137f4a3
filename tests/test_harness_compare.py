"""A tiny real sweep: event files, report numbers recomputed independently, failure isolation, --resume."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.report.sweep import write_report
from sb3_olpomdp.harness.run.compare import compare_main

TINY = {
    "name": "tiny",
    "env": "CartPole-v1",
    "algos": {
        "olpomdp": {"learning_rate": 1.0e-2},
        "ppo": {"n_envs": 1, "n_steps": 256, "batch_size": 64, "n_epochs": 2},
    },
    "seeds": 2,
    "n_timesteps": 2048,
    "eval": {"freq": 512, "n_episodes": 2, "deterministic": False},
    "threshold": 30,
}


def _read_events(run_dir: Path) -> pd.DataFrame:
    """Independent reader: TensorBoard's own EventAccumulator (the report has its own record reader)."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    rows: dict[int, dict[str, float]] = {}
    event_dirs = {p.parent for p in run_dir.rglob("events.out.tfevents.*")}
    assert event_dirs, f"no event files under {run_dir}"
    for d in event_dirs:
        acc = EventAccumulator(str(d))
        acc.Reload()
        for tag in ("eval/mean_reward", "eval/elapsed_seconds"):
            if tag in acc.Tags()["scalars"]:
                for ev in acc.Scalars(tag):
                    rows.setdefault(ev.step, {})[tag] = ev.value
    return pd.DataFrame([{"step": s, **v} for s, v in sorted(rows.items())])


@pytest.fixture(scope="module")
def sweep(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("tiny")
    spec = root / "tiny.yml"
    spec.write_text(yaml.safe_dump(TINY))
    out = root / "out"
    assert compare_main([str(spec), "--out", str(out), "--jobs", "2", "--no-progress"]) == 0
    return out


def test_every_run_logged_and_recorded(sweep: Path) -> None:
    for algo in ("olpomdp", "ppo"):
        for seed in (0, 1):
            run = sweep / algo / f"seed-{seed}"
            result = json.loads((run / "result.json").read_text())
            assert result["status"] == "ok" and result["error"] is None
            assert result["wall_seconds"] > 0
            events = _read_events(run)
            steps = events["step"].tolist()
            assert steps[0] == 0 and steps[-1] == 2048
            assert all(b - a >= 512 for a, b in zip(steps[:-2], steps[1:-1]))
            assert events["eval/elapsed_seconds"].is_monotonic_increasing
            assert not list(run.glob(".*.tmp"))


def test_report_numbers_recomputed_from_event_files(sweep: Path) -> None:
    # Put the threshold in the middle of what was measured so that some seeds converge and some may not.
    runs = [sweep / a / f"seed-{s}" for a in ("olpomdp", "ppo") for s in (0, 1)]
    values = np.concatenate([_read_events(run)["eval/mean_reward"] for run in runs])
    threshold = float(np.median(values))
    spec = yaml.safe_load((sweep / "spec.yml").read_text())
    spec["threshold"] = threshold
    (sweep / "spec.yml").write_text(yaml.safe_dump(spec))

    report = write_report(sweep)
    for name in (
        "eval.csv",
        "convergence.csv",
        "convergence.md",
        "rliable.csv",
        "probability_of_improvement.csv",
        "learning_curves_steps.png",
        "learning_curves_seconds.png",
        "report.md",
    ):
        assert (report / name).is_file() and (report / name).stat().st_size > 0, name
    conv = pd.read_csv(report / "convergence.csv").set_index("algo")
    tidy = pd.read_csv(report / "eval.csv")
    assert set(tidy.columns) >= {"algo", "seed", "step", "elapsed_seconds", "mean_reward"}

    for algo in ("olpomdp", "ppo"):
        steps, secs, finals = [], [], []
        for seed in (0, 1):
            ev = _read_events(sweep / algo / f"seed-{seed}")
            hit = ev[ev["eval/mean_reward"] >= threshold]
            if len(hit):
                steps.append(hit["step"].iloc[0])
                secs.append(hit["eval/elapsed_seconds"].iloc[0])
            finals.append(ev["eval/mean_reward"].iloc[-1])
        row = conv.loc[algo]
        assert row["n_seeds"] == 2
        assert row["n_converged"] == len(steps)
        assert row["fraction_converged"] == pytest.approx(len(steps) / 2)
        if steps:
            assert row["steps_median"] == pytest.approx(np.median(steps))
            assert row["steps_q25"] == pytest.approx(np.percentile(steps, 25))
            assert row["steps_q75"] == pytest.approx(np.percentile(steps, 75))
            assert row["seconds_median"] == pytest.approx(np.median(secs), rel=1e-5)
        else:
            assert np.isnan(row["steps_median"]) and np.isnan(row["seconds_median"])
        agg = pd.read_csv(report / "rliable.csv").set_index("algo")
        assert agg.loc[algo, "mean"] == pytest.approx(np.mean(finals), rel=1e-5)
        assert agg.loc[algo, "iqm_ci_low"] <= agg.loc[algo, "iqm"] <= agg.loc[algo, "iqm_ci_high"]
    assert conv["n_converged"].sum() >= 1  # the median threshold is reached by someone


def test_existing_out_without_resume_is_a_usage_error(sweep: Path, tmp_path: Path) -> None:
    spec = tmp_path / "tiny.yml"
    spec.write_text(yaml.safe_dump(TINY))
    with pytest.raises(UsageError, match="--resume"):
        compare_main([str(spec), "--out", str(sweep), "--no-progress"])


def test_failed_run_isolated_and_resume_redoes_only_missing_or_failed(tmp_path: Path) -> None:
    spec_raw = {
        **TINY,
        "algos": {"olpomdp": {}, "broken": {"algo": "olpomdp", "learning_rate": -1.0}},
        "n_timesteps": 1000,
        "eval": {"freq": 500, "n_episodes": 1},
    }
    spec = tmp_path / "s.yml"
    spec.write_text(yaml.safe_dump(spec_raw))
    out = tmp_path / "out"
    assert compare_main([str(spec), "--out", str(out), "--jobs", "2", "--no-progress"]) == 1
    for seed in (0, 1):
        bad = json.loads((out / "broken" / f"seed-{seed}" / "result.json").read_text())
        assert bad["status"] == "failed" and "learning_rate" in bad["error"]
        assert json.loads((out / "olpomdp" / f"seed-{seed}" / "result.json").read_text())["status"] == "ok"

    keep = out / "olpomdp" / "seed-0"
    keep_files = {p: (p.stat().st_mtime_ns, p.read_bytes()) for p in keep.rglob("*") if p.is_file()}
    # A run killed mid-way leaves its event files but no result.json (written last, atomically).
    killed = out / "olpomdp" / "seed-1"
    (killed / "result.json").unlink()
    old_events = sorted(p.name for p in killed.rglob("events.out.tfevents.*"))

    spec_raw["algos"]["broken"]["learning_rate"] = 1.0e-3  # fix the failing entry
    spec.write_text(yaml.safe_dump(spec_raw))
    assert compare_main([str(spec), "--out", str(out), "--jobs", "2", "--resume", "--no-progress"]) == 0

    assert {p: (p.stat().st_mtime_ns, p.read_bytes()) for p in keep.rglob("*") if p.is_file()} == keep_files
    assert json.loads((killed / "result.json").read_text())["status"] == "ok"
    new_events = sorted(p.name for p in killed.rglob("events.out.tfevents.*"))
    assert len(new_events) == 1 and new_events != old_events  # the partial attempt was cleared, not mixed in
    for seed in (0, 1):
        assert json.loads((out / "broken" / f"seed-{seed}" / "result.json").read_text())["status"] == "ok"
    # nothing left to do: a second resume touches nothing
    before = {p: p.stat().st_mtime_ns for p in out.rglob("result.json")}
    assert compare_main([str(spec), "--out", str(out), "--resume", "--no-progress"]) == 0
    assert {p: p.stat().st_mtime_ns for p in out.rglob("result.json")} == before


def test_fused_engine_run_logs_the_same_tags(tmp_path: Path) -> None:
    from sb3_olpomdp.harness.spec.comparison import fused_available

    if not fused_available():
        pytest.skip("sb3_olpomdp.harness.run.fused.train_fused not available in this checkout")
    spec = {
        **TINY,
        "env": "URIS/TargetFollowing-v0",
        "algos": ["olpomdp"],
        "n_timesteps": 2000,
        "eval": {"freq": 1000, "n_episodes": 1},
        "engine": {"olpomdp": "fused"},
    }
    path = tmp_path / "s.yml"
    path.write_text(yaml.safe_dump(spec))
    assert compare_main([str(path), "--out", str(tmp_path / "out"), "--no-progress"]) == 0
    ev = _read_events(tmp_path / "out" / "olpomdp" / "seed-0")
    assert ev["step"].iloc[-1] == 2000 and ev["eval/elapsed_seconds"].is_monotonic_increasing


def test_normalize_trains_on_normalized_obs_and_evaluates_with_synced_statistics(tmp_path: Path) -> None:
    """rl-zoo3's ``normalize`` (e.g. PPO's Acrobot-v1 section): VecNormalize on the training env, its
    statistics saved with the model and copied to the evaluation env, whose rewards stay raw."""
    import pickle

    from sb3_olpomdp.harness.run.runner import RunTask, run_task

    task = RunTask(
        label="ppo",
        algo="ppo",
        seed=0,
        env="CartPole-v1",
        env_kwargs={},
        hyperparams={
            "n_envs": 2,
            "n_steps": 64,
            "batch_size": 64,
            "n_epochs": 1,
            "gamma": 0.9,
            "normalize": "{'norm_obs': True, 'norm_reward': True}",
        },
        n_timesteps=512,
        eval_freq=256,
        n_eval_episodes=2,
        deterministic=True,
        run_dir=str(tmp_path / "run"),
    )
    result = run_task(task)
    assert result["status"] == "ok", result.get("error")
    with open(tmp_path / "run" / "vecnormalize.pkl", "rb") as f:
        stats = pickle.load(f)
    assert stats.obs_rms.count > 512 and stats.gamma == 0.9  # gamma from the section, as in rl-zoo3
    assert result["final_mean_reward"] >= 8  # raw CartPole returns (normalised rewards would be ~1)


@pytest.mark.parametrize("engine", ["sb3", "fused"])
def test_eval_env_kwargs_configure_the_evaluation_env_only(tmp_path: Path, engine: str) -> None:
    """``eval_env_kwargs`` override ``env_kwargs`` for the evaluation env: 50-step evaluation episodes
    (returns >= -50) while training keeps 500-step episodes (returns near -500 for an untrained policy)."""
    spec = {
        **TINY,
        "env": "URIS/TargetFollowing-v0",
        "eval_env_kwargs": {"max_episode_steps": 50, "protocol": "fixed"},
        "algos": {"olpomdp": {"policy_kwargs": "dict(net_arch=[3])"}},
        "seeds": 1,
        "n_timesteps": 2000,
        "eval": {"freq": 1000, "n_episodes": 3},
        "engine": {"olpomdp": engine},
    }
    path = tmp_path / "s.yml"
    path.write_text(yaml.safe_dump(spec))
    out = tmp_path / "out"
    assert compare_main([str(path), "--out", str(out), "--no-progress"]) == 0
    run_dir = out / "olpomdp" / "seed-0"
    ev = _read_events(run_dir)
    assert list(ev["step"])[-2:] == [1000, 2000]
    assert ev["eval/mean_reward"].between(-50, 0).all()
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    train_returns = []
    for d in {p.parent for p in run_dir.rglob("events.out.tfevents.*")}:
        acc = EventAccumulator(str(d))
        acc.Reload()
        if "rollout/ep_rew_mean" in acc.Tags()["scalars"]:
            train_returns += [e.value for e in acc.Scalars("rollout/ep_rew_mean")]
    assert train_returns and min(train_returns) < -50
    stored = yaml.safe_load((out / "spec.yml").read_text())
    assert stored["eval_env_kwargs"] == {"max_episode_steps": 50, "protocol": "fixed"}
    if engine == "fused":
        assert json.loads((run_dir / "fused_run.json").read_text())["eval_protocol"] == "fixed"
    assert "evaluated with" in (write_report(out) / "report.md").read_text()
