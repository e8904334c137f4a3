"""``sb3-olpomdp train`` is rl-zoo3's train with olpomdp added; zoo_configs are the defaults."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.zoo.commands import default_conf_file, register_olpomdp, train_main, zoo_configs_dir


def test_olpomdp_added_and_zoo_algos_kept() -> None:
    from sb3_olpomdp import OLPOMDP

    algos = register_olpomdp()
    assert algos["olpomdp"] is OLPOMDP
    assert {"dqn", "ppo", "a2c", "qrdqn", "trpo", "ars", "sac", "td3"} <= set(algos)
    import rl_zoo3.train

    assert rl_zoo3.train.ALGOS is algos  # the dict train() sees


def test_zoo_configs_sections() -> None:
    with open(zoo_configs_dir() / "olpomdp.yml") as f:
        olp = yaml.safe_load(f)
    for env_id in ("URIS/TargetFollowing-v0", "URIS/TargetFollowingFixed-v0", "CartPole-v1", "Acrobot-v1"):
        assert olp[env_id]["policy"] == "MlpPolicy" and "n_timesteps" in olp[env_id]
    paper = olp["URIS/TargetFollowing-v0"]
    assert paper["learning_rate"] == 1e-5 and paper["beta"] == 0.999
    assert eval(paper["policy_kwargs"]) == {"net_arch": [3]}
    for algo in ("dqn", "ppo"):
        assert default_conf_file(algo, "URIS/TargetFollowing-v0") == str(zoo_configs_dir() / f"{algo}.yml")
    assert default_conf_file("ppo", "CartPole-v1") is None  # rl-zoo3's own file then


@pytest.mark.parametrize("algo", ["olpomdp", "dqn"])
def test_train_writes_model_and_tensorboard(algo: str, tmp_path: Path) -> None:
    argv = [
        "--algo",
        algo,
        "--env",
        "URIS/TargetFollowingFixed-v0",
        "-n",
        "600",
        "--seed",
        "0",
        "-f",
        str(tmp_path / "logs"),
        "-tb",
        str(tmp_path / "tb"),
        "--eval-freq",
        "-1",
        "--verbose",
        "0",
        "--log-interval",
        "1",
    ]
    assert train_main(argv) == 0
    run = tmp_path / "logs" / algo / "URIS-TargetFollowingFixed-v0_1"
    assert (run / "URIS-TargetFollowingFixed-v0.zip").is_file()
    saved = (run / "URIS-TargetFollowingFixed-v0" / "config.yml").read_text()  # rl-zoo3 dumps an OrderedDict
    assert list((tmp_path / "tb").rglob("events.out.tfevents.*"))
    if algo == "olpomdp":  # the paper's settings came from zoo_configs/olpomdp.yml
        assert "- beta\n    - 0.999" in saved and "1.0e-05" in saved and "net_arch=[3]" in saved
        # enjoy --gif renders the trained agent (rgb_array) into an animated GIF
        from PIL import Image

        from sb3_olpomdp.harness.zoo.commands import enjoy_main

        gif = tmp_path / "agent.gif"
        argv = ["--algo", algo, "--env", "URIS/TargetFollowingFixed-v0", "-f", str(tmp_path / "logs"), "-n", "20"]
        assert enjoy_main([*argv, "--gif", str(gif)]) == 0
        with Image.open(gif) as im:
            assert im.n_frames > 1 and im.size[0] > 100


def test_train_unknown_algo_is_one_line_exit_2() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "sb3_olpomdp.cli", "train", "--algo", "olpomdpp", "--env", "URIS/TargetFollowing-v0"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2 and "olpomdpp" in proc.stderr and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_train_unknown_env_raises_usage_error() -> None:
    with pytest.raises(UsageError, match="unknown env"):
        train_main(["--algo", "olpomdp", "--env", "URIS/Nope-v0"])


@pytest.mark.parametrize(
    "env_id, policy", [("DropIn/IdentityImage-v0", "CnnPolicy"), ("DropIn/BitFlipping-v0", "MultiInputPolicy")]
)
def test_train_olpomdp_on_image_and_dict_envs(env_id: str, policy: str, tmp_path: Path) -> None:
    """rl-zoo3's train with the zoo_configs sections: CnnPolicy on images (rl-zoo3 transposes them, as SB3
    does), MultiInputPolicy on a Dict goal env; the saved zip loads back as that policy."""
    from sb3_olpomdp import OLPOMDP

    argv = [
        "--algo",
        "olpomdp",
        "--env",
        env_id,
        "-n",
        "64",
        "--seed",
        "0",
        "-f",
        str(tmp_path / "logs"),
        "--eval-freq",
        "-1",
        "--verbose",
        "0",
    ]
    assert train_main(argv) == 0
    name = env_id.replace("/", "-")
    run = tmp_path / "logs" / "olpomdp" / f"{name}_1"
    assert f"- {policy}" in (run / name / "config.yml").read_text()
    model = OLPOMDP.load(run / f"{name}.zip")
    assert type(model.policy).__name__ == policy and model.num_timesteps == 64
