"""A spec is data: hyperparameter strings are parsed, never executed; every user error is one line, status 2."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
import yaml
from cli_helpers import TINY, run_cli

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.spec.expressions import parse_expression
from sb3_olpomdp.harness.zoo.guard import ZOO_EXPRESSION_KEYS

EVIL = "__import__('os').system('echo X > {marker}')"


def _one_line_error(proc: subprocess.CompletedProcess, *words: str) -> str:
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    assert "Traceback" not in proc.stderr, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    for word in words:
        assert word in lines[0], lines[0]
    return lines[0]


def _one_line_usage_error(argv: list[str], *words: str) -> None:
    """The console entry in-process (``sb3_olpomdp.cli.main``): status 2 and one line on stderr."""
    import contextlib
    import io

    from sb3_olpomdp.cli import main

    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        code = main(argv)
    assert code == 2, err.getvalue()
    lines = err.getvalue().strip().splitlines()
    assert len(lines) == 1, err.getvalue()
    for word in words:
        assert word in lines[0], lines[0]


def _zoo_strings() -> list[tuple[str, str]]:
    """Every string value rl-zoo3 would eval in our zoo_configs/ and in rl-zoo3's own hyperparams/."""
    from sb3_olpomdp.harness.zoo.commands import zoo_configs_dir
    from sb3_olpomdp.harness.zoo.hyperparams import rl_zoo3_hyperparams_dir

    found = []
    for folder in (zoo_configs_dir(), rl_zoo3_hyperparams_dir()):
        for path in sorted(Path(folder).glob("*.yml")):
            for section in (yaml.safe_load(path.read_text()) or {}).values():
                for key in ZOO_EXPRESSION_KEYS:
                    if isinstance(section, dict) and isinstance(section.get(key), str):
                        found.append((key, section[key]))
    return found


def test_shipped_and_rl_zoo3_strings_parse_to_what_eval_gives() -> None:
    import torch as th
    from stable_baselines3 import HerReplayBuffer
    from stable_baselines3.common.sb2_compat.rmsprop_tf_like import RMSpropTFLike
    from torch import nn

    names = {"th": th, "nn": nn, "HerReplayBuffer": HerReplayBuffer, "RMSpropTFLike": RMSpropTFLike}
    strings = _zoo_strings()
    assert len(strings) > 50  # rl-zoo3's own files are in there
    assert any("nn.ReLU" in s for _, s in strings) and any("RMSpropTFLike" in s for _, s in strings)
    for key, text in strings:
        assert parse_expression(key, text) == eval(text, names), text  # the reference is rl-zoo3's own eval


@pytest.mark.parametrize(
    "text",
    [
        "__import__('os').system('true')",
        "nn.Module.__subclasses__()",
        "nn.__class__",
        "os.system",
        "(lambda: 1)()",
        "[x for x in range(3)]",
        "dict(**{'a': 1})",
        "getattr(nn, 'ReLU')",
        "nn.functional.relu",
        "open('/etc/passwd').read()",
    ],
)
def test_code_is_rejected_naming_the_key(text: str) -> None:
    with pytest.raises(UsageError, match="'policy_kwargs'"):
        parse_expression("policy_kwargs", text)


def test_allowed_names_and_literals() -> None:
    import torch as th

    value = parse_expression(
        "policy_kwargs",
        "dict(net_arch=dict(pi=[8], vf=[8]), activation_fn=th.nn.ReLU, "
        "optimizer_class=th.optim.Adam, obs_scale=[1/20, -0.5])",
    )
    assert value == {
        "net_arch": {"pi": [8], "vf": [8]},
        "activation_fn": th.nn.ReLU,
        "optimizer_class": th.optim.Adam,
        "obs_scale": [0.05, -0.5],
    }


def test_compare_does_not_run_spec_strings(tmp_path: Path) -> None:
    marker = tmp_path / "PWNED"
    spec = {**TINY, "algos": {"olpomdp": {"policy_kwargs": EVIL.format(marker=marker)}}}
    (tmp_path / "s.yml").write_text(yaml.safe_dump(spec))
    proc = run_cli("compare", str(tmp_path / "s.yml"), "--out", str(tmp_path / "out"), "--no-progress")
    _one_line_error(proc, "policy_kwargs")
    assert not marker.exists() and not (tmp_path / "out").exists()


def test_train_does_not_run_config_or_command_line_strings(tmp_path: Path) -> None:
    marker = tmp_path / "PWNED"
    conf = tmp_path / "conf.yml"
    conf.write_text(
        yaml.safe_dump(
            {"CartPole-v1": {"policy": "MlpPolicy", "n_timesteps": 64, "policy_kwargs": EVIL.format(marker=marker)}}
        )
    )
    logs = str(tmp_path / "logs")
    _one_line_error(
        run_cli("train", "--algo", "ppo", "--env", "CartPole-v1", "--conf-file", str(conf), "-f", logs), "policy_kwargs"
    )
    evil_arg = "policy_kwargs:" + EVIL.format(marker=marker)
    _one_line_error(
        run_cli(
            "train", "--algo", "olpomdp", "--env", "CartPole-v1", "-n", "64", "--hyperparams", evil_arg, "-f", logs
        ),
        "policy_kwargs",
    )
    assert not marker.exists()


# ------------------------------------------------------------------------- one line, status 2 (item 6)
def test_enjoy_without_a_trained_model(tmp_path: Path) -> None:
    proc = run_cli(
        "enjoy", "--algo", "olpomdp", "--env", "URIS/TargetFollowing-v0", "-f", str(tmp_path / "logs"), "--no-render"
    )
    _one_line_error(proc, "no trained model")


def test_train_with_a_value_the_algorithm_refuses(tmp_path: Path) -> None:
    proc = run_cli(
        "train",
        "--algo",
        "olpomdp",
        "--env",
        "CartPole-v1",
        "-n",
        "64",
        "--hyperparams",
        "learning_rate:-1",
        "-f",
        str(tmp_path / "logs"),
    )
    _one_line_error(proc, "learning_rate=-1")


SPEC_FILES = {
    "a folder": (lambda p: p.mkdir(), "is not a file"),
    "binary": (lambda p: p.write_bytes(b"\xff\xfe\x00\x81garbage"), "cannot be read as text"),
    "invalid YAML": (lambda p: p.write_text("name: [unclosed\n"), "not valid YAML"),
    "a YAML list": (lambda p: p.write_text("- olpomdp\n- dqn\n"), "YAML mapping"),
    "empty": (lambda p: p.write_text(""), "YAML mapping"),
}


@pytest.mark.parametrize("kind", list(SPEC_FILES))
def test_compare_spec_that_is_not_a_readable_mapping(tmp_path: Path, kind: str) -> None:
    make, words = SPEC_FILES[kind]
    path = tmp_path / "spec.yml"
    make(path)
    _one_line_usage_error(["compare", str(path), "--out", str(tmp_path / "out")], words)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("change", "words"),
    [
        ({"algos": {"olpomdp": {"learning_rat": 1.0e-3}}}, ["learning_rat", "algos.olpomdp", "learning_rate"]),
        ({"algos": {"ppo": {"n_step": 64}}}, ["n_step", "algos.ppo"]),
        ({"threshold": float("nan")}, ["threshold", "finite"]),
        ({"algos": {"olpomdp": {"learning_rate": float("inf")}}}, ["algos.olpomdp.learning_rate", "finite"]),
    ],
)
def test_compare_checks_names_and_numbers_before_any_run(tmp_path: Path, change: dict, words: list[str]) -> None:
    path = tmp_path / "spec.yml"
    path.write_text(yaml.safe_dump({**TINY, **change}))
    _one_line_usage_error(["compare", str(path), "--out", str(tmp_path / "out")], *words)
    assert not (tmp_path / "out").exists()  # nothing ran


def test_fused_hyperparameter_names_checked_before_any_run(tmp_path: Path) -> None:
    spec = {
        **TINY,
        "env": "URIS/TargetFollowing-v0",
        "algos": {"olpomdp": {"ent_coef": 0.1}},
        "engine": {"olpomdp": "fused"},
    }
    with pytest.raises(UsageError, match="ent_coef"):
        from sb3_olpomdp.harness.spec.comparison import parse_spec

        parse_spec(spec)


def test_output_folder_that_cannot_be_written(tmp_path: Path) -> None:
    (tmp_path / "s.yml").write_text(yaml.safe_dump(TINY))
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    _one_line_error(
        run_cli("compare", str(tmp_path / "s.yml"), "--out", str(blocker / "out"), "--no-progress"), "cannot be written"
    )
