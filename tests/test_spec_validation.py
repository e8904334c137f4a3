"""Spec validation through the real console entry: status 2, one line naming the problem, no traceback."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.spec.comparison import parse_spec

GOOD = {
    "name": "t",
    "env": "URIS/TargetFollowing-v0",
    "algos": ["olpomdp", "dqn"],
    "seeds": 2,
    "n_timesteps": 2000,
    "eval": {"freq": 1000, "n_episodes": 1, "deterministic": True},
    "threshold": -400,
}


def _with(**changes: object) -> dict:
    spec = {k: v for k, v in GOOD.items()}
    for key, value in changes.items():
        if value is None:
            spec.pop(key)
        else:
            spec[key] = value
    return spec


CASES = {
    "unknown key": (_with(treshold=-3), ["treshold", "unknown key"]),
    "missing key": (_with(eval=None), ["missing key", "eval"]),
    "wrong type": (_with(seeds="three"), ["seeds", "must be int or list", "str"]),
    "unknown algo": (_with(algos=["olpomdp", "dqnn"]), ["unknown algo", "dqnn"]),
    "unknown env": (_with(env="URIS/NoSuchEnv-v0"), ["unknown env", "URIS/NoSuchEnv-v0"]),
    "bad eval env kwargs": (_with(eval_env_kwargs={"protocol": "corners"}), ["eval_env_kwargs", "corners"]),
    "bad env kwargs": (_with(env_kwargs={"gama_x": 2.0}), ["env_kwargs", "gama_x"]),
}


@pytest.mark.parametrize("case", list(CASES))
def test_cli_rejects_bad_spec_with_one_line(case: str, tmp_path: Path) -> None:
    spec, must_contain = CASES[case]
    path = tmp_path / "spec.yml"
    path.write_text(yaml.safe_dump(spec))
    proc = subprocess.run(
        [sys.executable, "-m", "sb3_olpomdp.cli", "compare", str(path), "--out", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    for word in must_contain:
        assert word in lines[0]
    assert not (tmp_path / "out").exists()


def test_cli_missing_spec_file_and_bad_option(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "sb3_olpomdp.cli", "compare", str(tmp_path / "nope.yml"), "--backend", "slurm"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1 and "--backend" in proc.stderr and "Traceback" not in proc.stderr


def test_parse_good_spec_resolves_defaults() -> None:
    spec = parse_spec(_with(algos={"olpomdp": {}, "fast": {"algo": "olpomdp", "learning_rate": 1e-3}}))
    assert [a.label for a in spec.algos] == ["olpomdp", "fast"]
    assert spec.seeds == (0, 1)
    fast = spec.algos[1]
    assert fast.algo == "olpomdp" and fast.hyperparams["learning_rate"] == 1e-3
    assert spec.algos[0].hyperparams["learning_rate"] == 1e-5  # the paper's alpha, from zoo_configs/olpomdp.yml
    assert spec.eval.n_episodes == 1 and spec.eval.deterministic is True


@pytest.mark.parametrize(
    ("changes", "word"),
    [
        ({"eval": {"freq": 10, "every": 3}}, "every"),
        ({"eval": {"freq": 0}}, "eval.freq"),
        ({"n_timesteps": {"olpomdp": 100}}, "dqn"),
        ({"n_timesteps": {"olpomdp": 100, "dqn": 100, "ppo": 5}}, "ppo"),
        ({"engine": {"olpomdp": "gpu"}}, "engine.olpomdp"),
        ({"engine": {"dqn": "fused"}}, "fused"),
        ({"seeds": [1, 1]}, "duplicates"),
        ({"threshold": "high"}, "threshold"),
        ({"hyperparams": "/no/such/folder"}, "hyperparams"),
        ({"algos": {"x": {"algo": "olpomdp", "normalize": 3}}}, "normalize"),
        ({"algos": {"x": {"algo": "olpomdp", "normalize": "{'norm_obs': True, 'center': 1}"}}}, "normalize"),
        ({"algos": {"x": {"algo": "olpomdp", "frame_stack": 4}}}, "frame_stack"),
    ],
)
def test_parse_rejects(changes: dict, word: str) -> None:
    with pytest.raises(UsageError, match=word):
        parse_spec(_with(**changes))


def test_shipped_specs_validate() -> None:
    from sb3_olpomdp.harness.spec.comparison import load_spec, read_spec
    from sb3_olpomdp.harness.spec.suite import is_suite
    from sb3_olpomdp.harness.spec.tuning import load_tuning
    from sb3_olpomdp.harness.zoo.commands import comparisons_dir

    names = sorted(p.name for p in comparisons_dir().glob("*.yml"))
    assert {"quick.yml", "dps_vs_value.yml", "suite.yml", "suite_tuning.yml"} <= set(names)
    for name in names:
        raw = read_spec(comparisons_dir() / name)
        if "trials" in raw:  # a tuning spec (and the suite it names)
            assert load_tuning(comparisons_dir() / name).cells
            continue
        if is_suite(raw):
            continue  # suites: tests/test_suite_quick.py, and the study's through its tuning spec
        spec = load_spec(comparisons_dir() / name)
        assert len(spec.seeds) * min(a.runs for a in spec.algos) >= 3  # independent runs (a multi-run cell has R)
    full = load_spec(comparisons_dir() / "dps_vs_value.yml")
    assert len(full.seeds) >= 5
    assert {"olpomdp", "dqn", "ppo"} <= {a.label for a in full.algos}


def test_fused_engine_needs_train_fused() -> None:
    from sb3_olpomdp.harness.spec.comparison import fused_available

    raw = _with(algos=["olpomdp"], engine={"olpomdp": "fused"})
    if fused_available():
        assert parse_spec(raw).algos[0].engine == "fused"
    else:
        with pytest.raises(UsageError, match="train_fused"):
            parse_spec(raw)


def test_report_of_missing_folder_is_one_line_exit_2(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "sb3_olpomdp.cli", "report", str(tmp_path / "nothing")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and "nothing" in proc.stderr
