"""rl-zoo3's ``-optimize`` works for olpomdp: a tiny Optuna study runs and reports its best trial."""

import subprocess
import sys

import optuna

from sb3_olpomdp.harness.zoo.hyperparams_opt import convert_olpomdp_params, sample_olpomdp_params


def test_sampler_gives_valid_olpomdp_arguments():
    from sb3_olpomdp import OLPOMDP

    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0))
    for _ in range(20):
        trial = study.ask()
        params = sample_olpomdp_params(trial, n_actions=2, n_envs=1, additional_args={})
        assert 0.0 <= params["beta"] < 1.0 and params["learning_rate"] > 0
        OLPOMDP("MlpPolicy", "CartPole-v1", **params)  # every sampled combination is accepted
        study.tell(trial, 0.0)
    assert convert_olpomdp_params(dict(trial.params)) == params


def test_tiny_study_through_the_cli(tmp_path):
    cmd = [
        sys.executable,
        "-m",
        "sb3_olpomdp.cli",
        "train",
        "--algo",
        "olpomdp",
        "--env",
        "CartPole-v1",
        "-optimize",
        "--n-trials",
        "2",
        "--n-timesteps",
        "2000",
        "--n-jobs",
        "1",
        "--sampler",
        "random",
        "--pruner",
        "none",
        "--n-evaluations",
        "1",
        "--eval-episodes",
        "2",
        "-f",
        str(tmp_path),
        "--seed",
        "0",
        "--no-optim-plots",
    ]
    proc = subprocess.run(cmd, check=False, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    out = proc.stdout + proc.stderr
    assert "Number of finished trials:  2" in out
    assert "learning_rate" in out and "one_minus_beta" in out
    assert list(tmp_path.rglob("report_CartPole-v1_2-trials-2000-*.csv"))
