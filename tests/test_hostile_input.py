"""Hostile input, tried as a hostile user would, against the real CLI (``python -m sb3_olpomdp.cli`` in a real
process) and the real API: nothing from a file runs code, nothing is written or deleted outside ``--out``,
nothing hangs or tracebacks. Each refusal is exit status 2 and exactly one line on standard error, before
anything is written; no file the payload would create exists afterwards."""

from __future__ import annotations

import json
import os
import pickle
import shutil
import signal
import socket
import subprocess
import sys
import textwrap
import time
from collections.abc import Callable
from pathlib import Path

import pandas as pd
import pytest
import yaml
from cli_helpers import TINY, run_cli

from sb3_olpomdp.errors import UsageError

URIS = "URIS/TargetFollowing-v0"


def _refused(proc: subprocess.CompletedProcess, *words: str) -> str:
    """Exit 2, one line on stderr naming ``words``, no traceback."""
    assert proc.returncode == 2, (proc.returncode, proc.stdout[-2000:], proc.stderr[-2000:])
    assert "Traceback" not in proc.stderr, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    for word in words:
        assert word in lines[0], lines[0]
    return lines[0]


def _tree(root: Path) -> set[Path]:
    return {p.relative_to(root) for p in root.rglob("*")}


def _new_paths(root: Path, before: set[Path]) -> set[Path]:
    return _tree(root) - before


def _spec_file(tmp_path: Path, text: str | None = None, **change: object) -> Path:
    path = tmp_path / "spec.yml"
    path.write_text(text if text is not None else yaml.safe_dump({**TINY, **change}, sort_keys=False))
    return path


def _compare_refused(tmp_path: Path, spec: Path, *words: str, extra: tuple[str, ...] = ()) -> str:
    """``compare SPEC --out OUT`` refused, and nothing at all created (not even OUT)."""
    before = _tree(tmp_path)
    line = _refused(
        run_cli("compare", str(spec), "--out", str(tmp_path / "out"), "--no-progress", *extra, cwd=tmp_path), *words
    )
    assert _new_paths(tmp_path, before) == set()
    return line


# ------------------------------------------------------------------- 1. no file runs code (train)
def _train_args(logs: Path) -> list[str]:
    """``sb3-olpomdp train`` of OLPOMDP on URIS for 200 steps, logging to ``logs``."""
    return ["train", "--algo", "olpomdp", "--env", URIS, "-n", "200", "-f", str(logs)]


def _payload(tmp_path: Path) -> tuple[Path, dict]:
    marker = tmp_path / "PWNED"
    return marker, {"subprocess.run": {"args": f"touch {marker}", "shell": True}}


@pytest.mark.parametrize("key", ["callback", "env_wrapper", "vec_env_wrapper"])
@pytest.mark.parametrize("where", ["--hyperparams", "--conf-file"])
def test_train_names_no_code_to_run(tmp_path: Path, key: str, where: str) -> None:
    marker, entry = _payload(tmp_path)
    args = _train_args(tmp_path / "logs")
    if where == "--hyperparams":
        args += ["--hyperparams", f"{key}:[{entry!r}]"]
    else:
        conf = tmp_path / "conf.yml"
        conf.write_text(yaml.safe_dump({URIS: {"n_timesteps": 200, "policy": "MlpPolicy", key: [entry]}}))
        args += ["--conf-file", str(conf)]
    _refused(run_cli(*args, cwd=tmp_path), key, "'subprocess.run' is not allowed", "--trust-module subprocess")
    assert not marker.exists()
    assert not (tmp_path / "logs").exists()  # refused before rl-zoo3 made its log folder


def test_train_dotted_policy_and_allowed_module_functions_are_refused(tmp_path: Path) -> None:
    """A function of an allowed package (SB3's ``load_from_pkl`` unpickles a file) is not a wrapper class."""
    base = ["train", "--algo", "olpomdp", "--env", URIS, "-n", "200", "-f", str(tmp_path / "logs"), "--hyperparams"]
    _refused(run_cli(*base, "policy:'os.system'", cwd=tmp_path), "'policy'", "'os.system' is not allowed")
    _refused(
        run_cli(*base, "env_wrapper:'stable_baselines3.common.save_util.load_from_pkl'", cwd=tmp_path),
        "'env_wrapper'",
        "load_from_pkl' is not allowed",
    )
    assert not (tmp_path / "logs").exists()


def test_trusted_module_and_allow_listed_classes_run(tmp_path: Path) -> None:
    """SB3's, sb3-contrib's and the user's own (``--trust-module``) callbacks and wrappers still work."""
    (tmp_path / "mycallbacks.py").write_text(
        textwrap.dedent("""
        from pathlib import Path
        from stable_baselines3.common.callbacks import BaseCallback

        class Marker(BaseCallback):
            def __init__(self, path: str) -> None:
                super().__init__()
                self.path = path

            def _on_step(self) -> bool:
                Path(self.path).write_text(str(self.num_timesteps))
                return True
    """)
    )
    hyperparams = [
        f"callback:[{{'mycallbacks.Marker': {{'path': '{tmp_path / 'ran'}'}}}}, "
        "{'stable_baselines3.common.callbacks.StopTrainingOnMaxEpisodes': {'max_episodes': 100}}]",
        "env_wrapper:'sb3_contrib.common.wrappers.TimeFeatureWrapper'",
        "vec_env_wrapper:'stable_baselines3.common.vec_env.VecMonitor'",
    ]
    args = [
        *_train_args(tmp_path / "logs"),
        "--hyperparams",
        *hyperparams,
    ]
    _refused(run_cli(*args, cwd=tmp_path), "'mycallbacks.Marker' is not allowed", "--trust-module mycallbacks")
    assert not (tmp_path / "ran").exists()
    proc = run_cli(*args, "--trust-module", "mycallbacks", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (tmp_path / "ran").read_text() == "200"


def test_trust_module_is_a_module_name_and_in_the_help(tmp_path: Path) -> None:
    _refused(
        run_cli("train", "--algo", "olpomdp", "--env", URIS, "--trust-module", "../x", cwd=tmp_path),
        "--trust-module '../x' is not a Python module name",
    )
    for command in ("train", "enjoy"):
        proc = run_cli(command, "--help", cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr
        assert "--trust-module MODULE" in proc.stdout and "A .py --conf-file" in proc.stdout


def test_refused_module_is_not_even_imported(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from sb3_olpomdp.harness.zoo.allowlist import resolve

    (tmp_path / "sideeffect.py").write_text(f"open({str(tmp_path / 'imported')!r}, 'w').close()\nclass C: pass\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(UsageError, match="'sideeffect.C' is not allowed"):
        resolve("callback", "sideeffect.C")
    assert not (tmp_path / "imported").exists()
    assert resolve("callback", "sideeffect.C", trusted=["sideeffect"]).__name__ == "C"
    assert (tmp_path / "imported").exists()


@pytest.mark.parametrize(
    ("key", "name", "allowed"),
    [
        ("callback", "stable_baselines3.common.callbacks.CheckpointCallback", True),
        ("callback", "rl_zoo3.callbacks.ParallelTrainCallback", True),
        ("env_wrapper", "gymnasium.wrappers.FlattenObservation", True),
        ("env_wrapper", "stable_baselines3.common.atari_wrappers.AtariWrapper", True),
        ("vec_env_wrapper", "stable_baselines3.common.vec_env.VecFrameStack", True),
        ("policy", "stable_baselines3.common.policies.ActorCriticPolicy", True),
        ("callback", "stable_baselines3.common.vec_env.VecFrameStack", False),  # allowed module, wrong role
        ("env_wrapper", "stable_baselines3.common.callbacks.CheckpointCallback", False),
        ("callback", "stable_baselines3.common.save_util.load_from_pkl", False),  # a function
        ("env_wrapper", "rl_zoo3.utils.create_test_env", False),  # rl_zoo3.utils is not allow-listed
        ("callback", "builtins.exec", False),
        ("callback", "os.system", False),
    ],
)
def test_allow_list(key: str, name: str, allowed: bool) -> None:
    from sb3_olpomdp.harness.zoo.allowlist import resolve

    if allowed:
        assert resolve(key, name).__name__ == name.rsplit(".", 1)[1]
    else:
        with pytest.raises(UsageError, match="is not allowed"):
            resolve(key, name)


# ------------------------------------------------------------------ 1. a log folder is data (enjoy -f)
@pytest.fixture(scope="module")
def zoo_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A log folder written by ``sb3-olpomdp train`` (with VecNormalize statistics)."""
    root = tmp_path_factory.mktemp("zoo")
    proc = run_cli(
        *_train_args(root / "logs"),
        "--hyperparams",
        "normalize:True",
        "--seed",
        "3",
        cwd=root,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return root / "logs"


def _params_dir(logs: Path) -> Path:
    (params,) = logs.glob("olpomdp/*/URIS-TargetFollowing-v0")
    return params


def _enjoy(tmp_path: Path, logs: Path) -> subprocess.CompletedProcess:
    return run_cli("enjoy", "--algo", "olpomdp", "--env", URIS, "-f", str(logs), "-n", "5", "--no-render", cwd=tmp_path)


def test_log_folder_loader_reads_what_rl_zoo3_writes(zoo_folder: Path, tmp_path: Path) -> None:
    """rl-zoo3's own files (OrderedDict tags) read as its unsafe loader reads them, and enjoy runs on them."""
    from sb3_olpomdp.harness.spec.yaml_limits import LogFolderLoader, load_yaml_text

    for name in ("config.yml", "args.yml"):
        text = (_params_dir(zoo_folder) / name).read_text()
        assert "!!python/object/apply:collections.OrderedDict" in text
        assert load_yaml_text(text, name, LogFolderLoader) == yaml.load(text, Loader=yaml.UnsafeLoader)  # noqa: S506
    assert load_yaml_text("!!python/tuple [1, [2, 3]]", "x", LogFolderLoader) == (1, [2, 3])
    proc = _enjoy(tmp_path, zoo_folder)
    assert proc.returncode == 0, proc.stderr[-3000:]


HOSTILE_FOLDER_FILES: dict[str, Callable[[Path, Path], tuple[str, ...]]] = {
    "config.yml python tag": lambda d, m: _write(
        d / "config.yml",
        f'!!python/object/apply:os.system ["touch {m}"]\n',
        "'tag:yaml.org,2002:python/object/apply:os.system'",
        "config.yml",
    ),
    "args.yml python tag": lambda d, m: _write(
        d / "args.yml", f'!!python/object/apply:os.system ["touch {m}"]\n', "python/object/apply:os.system", "args.yml"
    ),
    "args.yml python name": lambda d, m: _write(
        d / "args.yml", "env: !!python/name:os.system ''\n", "python/name:os.system", "args.yml"
    ),
    "config.yml wrapper": lambda d, m: _write(
        d / "config.yml",
        yaml.safe_dump(
            {"normalize": False, "env_wrapper": [{"subprocess.run": {"args": f"touch {m}", "shell": True}}]}
        ),
        "'env_wrapper'",
        "'subprocess.run' is not allowed",
    ),
    "vecnormalize.pkl": lambda d, m: _write_pickle(d / "vecnormalize.pkl", m),
    "config.yml not a mapping": lambda d, m: _write(d / "config.yml", "- 1\n- 2\n", "config.yml", "not a mapping"),
    "config.yml billion laughs": lambda d, m: _write(d / "config.yml", LAUGHS, "config.yml", "billion laughs"),
}


def _write(path: Path, text: str, *words: str) -> tuple[str, ...]:
    path.write_text(text)
    return words


class _Payload:
    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self) -> tuple:
        return (os.system, (f"touch {self.marker}",))


def _write_pickle(path: Path, marker: Path) -> tuple[str, ...]:
    path.write_bytes(pickle.dumps(_Payload(marker)))
    return "vecnormalize.pkl", "system, which a VecNormalize statistics file does not hold"


@pytest.mark.parametrize("kind", list(HOSTILE_FOLDER_FILES))
def test_enjoy_on_a_hostile_log_folder(zoo_folder: Path, tmp_path: Path, kind: str) -> None:
    logs = tmp_path / "logs"
    shutil.copytree(zoo_folder, logs)
    marker = tmp_path / "PWNED"
    words = HOSTILE_FOLDER_FILES[kind](_params_dir(logs), marker)
    before = _tree(tmp_path)
    _refused(_enjoy(tmp_path, logs), *words)
    assert not marker.exists()
    assert _new_paths(tmp_path, before) == set()


def test_vecnormalize_statistics_load_through_the_guard(zoo_folder: Path) -> None:
    """What SB3 wrote is read back whole by the statistics-only unpickler."""
    import gymnasium as gym
    import numpy as np
    import uris_auv  # noqa: F401
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from sb3_olpomdp.harness.zoo.log_folder import load_vec_normalize

    path = _params_dir(zoo_folder) / "vecnormalize.pkl"
    venv = DummyVecEnv([lambda: gym.make(URIS)])
    ours, sb3 = load_vec_normalize(path, venv), VecNormalize.load(str(path), venv)
    np.testing.assert_array_equal(ours.obs_rms.mean, sb3.obs_rms.mean)
    np.testing.assert_array_equal(ours.obs_rms.var, sb3.obs_rms.var)
    assert ours.obs_rms.count == sb3.obs_rms.count > 0
    assert (ours.norm_obs, ours.norm_reward, ours.clip_obs) == (sb3.norm_obs, sb3.norm_reward, sb3.clip_obs)


# --------------------------------------------------------------- 2. nothing written outside --out
@pytest.mark.parametrize(
    ("label", "words"),
    [
        ("../../elsewhere", ["'/'"]),
        ("/abs/path", ["'/'"]),
        ("a\\b", ["'\\\\'"]),
        ("..", ["'..'"]),
        (".", ["'.'"]),
        ("", ["is empty"]),
        ("tab\there", ["U+0009"]),
        ("nul\x00", ["U+0000"]),
        ("x" * 300, ["300 bytes long"]),
    ],
)
def test_labels_are_names_not_paths(tmp_path: Path, label: str, words: list[str]) -> None:
    if "\x00" in label:  # YAML cannot carry a NUL unescaped: write it as an escape
        text = yaml.safe_dump({**TINY, "algos": {"LABEL": {"algo": "olpomdp"}}}).replace("LABEL", '"nul\\0"')
        spec = _spec_file(tmp_path, text)
    else:
        spec = _spec_file(tmp_path, algos={label: {"algo": "olpomdp"}})
    _compare_refused(tmp_path, spec, "spec key 'algos'", *words)


@pytest.mark.parametrize(
    ("change", "words"),
    [
        ({"name": "../../x"}, ["spec key 'name'", "'/'"]),  # the default --out is runs/<name>
        ({"algos": {"olpomdp": {}, "a/b": {"algo": "olpomdp"}}}, ["spec key 'algos'", "'a/b'"]),
        (
            {"grid": {"learning_rate": [1.0e-3], "policy_kwargs.activation_fn": ["x" * 300]}},
            ["spec key 'grid'", "bytes long"],
        ),
    ],
)
def test_spec_names_and_grid_cells_are_names_not_paths(tmp_path: Path, change: dict, words: list[str]) -> None:
    _compare_refused(tmp_path, _spec_file(tmp_path, **change), *words)


def test_name_length_checked_against_the_out_file_system(tmp_path: Path) -> None:
    """The longest name allowed leaves room for every suffix the harness adds; one byte more is refused."""
    from sb3_olpomdp.harness.spec.names import SUFFIX_ROOM, check_names_fit, name_max

    limit = name_max(tmp_path)
    assert limit == os.pathconf(tmp_path, "PC_NAME_MAX")
    longest = "n" * (limit - SUFFIX_ROOM)
    check_names_fit(tmp_path / "not" / "yet", [("algos", longest)])  # an --out that does not exist yet
    for name in (f"{longest}_seed4294967295.npz", f".{longest}_seed4294967295.npz.a1b2c3d4.tmp.npz"):
        (tmp_path / name).write_bytes(b"")  # the suffixes fit
    with pytest.raises(UsageError, match="bytes long"):
        check_names_fit(tmp_path, [("algos", longest + "n")])
    with pytest.raises(UsageError, match="bytes long"):
        check_names_fit(tmp_path, [("algos", "é" * ((limit - SUFFIX_ROOM) // 2 + 1))])  # bytes, not characters


def test_resume_never_deletes_through_a_symlink(tmp_path: Path) -> None:
    """``OUT/<label>`` a symlink to a folder elsewhere: ``--resume`` would have cleared ``elsewhere/seed-0``."""
    spec = _spec_file(tmp_path)
    elsewhere = tmp_path / "elsewhere"
    (elsewhere / "seed-0").mkdir(parents=True)
    (elsewhere / "seed-0" / "precious.txt").write_text("keep me")
    out = tmp_path / "out"
    out.mkdir()
    (out / "olpomdp").symlink_to(elsewhere, target_is_directory=True)
    before = _tree(tmp_path)
    _refused(
        run_cli("compare", str(spec), "--out", str(out), "--resume", "--no-progress", cwd=tmp_path),
        "is not inside --out",
        "symlink",
    )
    assert (elsewhere / "seed-0" / "precious.txt").read_text() == "keep me"
    assert _new_paths(tmp_path, before) <= {Path("out") / name for name in (".write-test",)}


def test_clear_run_dir_removes_only_run_folders_inside_the_root(tmp_path: Path) -> None:
    from sb3_olpomdp.harness.run.runner import clear_run_dir

    out, other = tmp_path / "out", tmp_path / "other"
    for folder in (out / "a" / "seed-0", other / "seed-0", out / "a" / "notes"):
        folder.mkdir(parents=True)
        (folder / "f").write_text("x")
    with pytest.raises(UsageError, match="not a run folder inside"):
        clear_run_dir(other / "seed-0", root=out)
    with pytest.raises(UsageError, match="not a run folder"):
        clear_run_dir(out / "a" / "notes", root=out)
    with pytest.raises(UsageError, match="not a run folder"):
        clear_run_dir(out / "a" / "seed-0" / ".." / "notes")
    (out / "b").symlink_to(other, target_is_directory=True)
    with pytest.raises(UsageError, match="resolves to"):
        clear_run_dir(out / "b" / "seed-0", root=out)
    assert (other / "seed-0" / "f").exists() and (out / "a" / "notes" / "f").exists()
    clear_run_dir(out / "a" / "seed-0", root=out)
    assert not (out / "a" / "seed-0").exists()


# ------------------------------------------------------------------------------- 3. specs bounded
#: nine levels of nine aliases: 9^9 leaves once expanded
LAUGHS = "a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n" + "".join(
    f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join(['*' + chr(97 + i)] * 9)}]\n" for i in range(8)
)


def _under_env_kwargs(body: str) -> str:
    head = yaml.safe_dump({k: v for k, v in TINY.items()}, sort_keys=False)
    return head + "env_kwargs:\n" + textwrap.indent(body, "  ")


@pytest.mark.parametrize(
    ("text", "words"),
    [
        (_under_env_kwargs(LAUGHS), ["expands to more than 100,000 nodes", "billion laughs"]),
        (_under_env_kwargs("loop: &x [1, *x]\n"), ["recursive anchor &x"]),
        (_under_env_kwargs("loop: &m {self: *m}\n"), ["recursive anchor &m"]),
        (_under_env_kwargs("deep: " + "[" * 200 + "]" * 200 + "\n"), ["nesting deeper than 64"]),
        (yaml.safe_dump(TINY) + "pad: '" + "x" * (1 << 20) + "'\n", ["larger than 1024 KiB"]),
        (yaml.safe_dump(TINY) + "evil: !!python/object/apply:os.system ['touch PWNED']\n", ["python/object/apply"]),
        (
            yaml.safe_dump({**TINY, "algos": {"ppo": {"policy_kwargs": "dict(net_arch=[" + "1+" * 20_000 + "1])"}}}),
            ["policy_kwargs", "too large"],
        ),
    ],
    ids=["billion-laughs", "recursive-list", "recursive-map", "deep", "huge", "python-tag", "huge-expression"],
)
def test_spec_bounded(tmp_path: Path, text: str, words: list[str]) -> None:
    """Refused while reading (the subprocess' timeout is the hang guard), by the CLI and by the API."""
    from sb3_olpomdp.harness.spec.comparison import load_spec

    spec = _spec_file(tmp_path, text)
    _compare_refused(tmp_path, spec, *words)
    assert not (tmp_path / "PWNED").exists()
    with pytest.raises(UsageError, match=words[0]):
        load_spec(spec)


def test_train_hyperparams_expression_bounded(tmp_path: Path) -> None:
    _refused(
        run_cli(
            *_train_args(tmp_path / "logs"),
            "--hyperparams",
            "learning_rate:" + "1+" * 20_000 + "1",
            cwd=tmp_path,
        ),
        "'learning_rate'",
        "too large",
    )
    from sb3_olpomdp.harness.spec.expressions import MAX_DEPTH, parse_expression

    assert parse_expression("k", "+".join(["1"] * (MAX_DEPTH - 1))) == MAX_DEPTH - 1  # as deep as allowed
    with pytest.raises(UsageError, match="nested deeper"):
        parse_expression("k", "+".join(["1"] * (MAX_DEPTH + 1)))
    with pytest.raises(UsageError, match="nested deeper"):
        parse_expression("k", "[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1))


def test_bounded_loader_reads_every_shipped_file_as_safe_load_does() -> None:
    from sb3_olpomdp.harness.spec.yaml_limits import read_yaml_file
    from sb3_olpomdp.harness.zoo.commands import comparisons_dir, zoo_configs_dir
    from sb3_olpomdp.harness.zoo.hyperparams import rl_zoo3_hyperparams_dir

    paths = [p for d in (comparisons_dir(), zoo_configs_dir(), rl_zoo3_hyperparams_dir()) for p in d.glob("*.yml")]
    assert len(paths) > 20
    for path in paths:
        assert read_yaml_file(path, "file") == yaml.safe_load(path.read_text()), path


def test_aliases_within_the_limit_still_expand() -> None:
    from sb3_olpomdp.harness.spec.yaml_limits import MAX_NODES, load_yaml_text

    data = load_yaml_text("base: &b {learning_rate: 0.001}\nppo: *b\ndqn: {<<: *b, gamma: 0.9}\n", "x")
    assert data == {
        "base": {"learning_rate": 0.001},
        "ppo": {"learning_rate": 0.001},
        "dqn": {"learning_rate": 0.001, "gamma": 0.9},
    }
    side = int(MAX_NODES**0.5) // 2  # side x side leaves: within the limit
    text = f"row: &r [{', '.join(['1'] * side)}]\ngrid: [{', '.join(['*r'] * side)}]\n"
    assert len(load_yaml_text(text, "x")["grid"]) == side


# ------------------------------------------------------------------- 4. report never tracebacks on data
@pytest.fixture(scope="module")
def sweep(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A finished sweep of two labels x two seeds."""
    root = tmp_path_factory.mktemp("sweep")
    spec = {**TINY, "algos": {"olpomdp": {}, "other": {"algo": "olpomdp", "learning_rate": 1.0e-3}}, "seeds": 2}
    (root / "spec.yml").write_text(yaml.safe_dump(spec))
    proc = run_cli(
        "compare", str(root / "spec.yml"), "--out", str(root / "out"), "--jobs", "2", "--no-progress", cwd=root
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return root / "out"


def _event_file(run: Path) -> Path:
    (path,) = run.rglob("events.out.tfevents.*")
    return path


#: ways a run's files can be unreadable
BREAK: dict[str, Callable[[Path], None]] = {
    "garbage result.json": lambda run: (run / "result.json").write_text("garbage"),
    "result.json a list": lambda run: (run / "result.json").write_text("[1, 2]"),
    "result.json too deep": lambda run: (run / "result.json").write_text("[" * 100_000 + "]" * 100_000),
    "bad last_eval_step": lambda run: (run / "result.json").write_text(
        json.dumps({**json.loads((run / "result.json").read_text()), "last_eval_step": "abc"})
    ),
    "no folder": lambda run: shutil.rmtree(run),
    "truncated event file": lambda run: _event_file(run).write_bytes(_event_file(run).read_bytes()[:30]),
    "event file a folder": lambda run: (_event_file(run).unlink(), _event_file_dir(run)),
    "bad startup_seconds": lambda run: (run / "result.json").write_text(
        json.dumps({**json.loads((run / "result.json").read_text()), "startup_seconds": "soon"})
    ),
}


def _event_file_dir(run: Path) -> None:
    (run / "tb_1" / "events.out.tfevents.0.x").mkdir(parents=True)


@pytest.mark.parametrize(
    "broken",
    [
        {"olpomdp/seed-0": "garbage result.json", "olpomdp/seed-1": "no folder"},  # every seed of one algo
        {"olpomdp/seed-0": "result.json a list", "olpomdp/seed-1": "result.json too deep"},
        {"olpomdp/seed-0": "truncated event file", "other/seed-1": "event file a folder"},
        {"other/seed-0": "bad last_eval_step", "other/seed-1": "garbage result.json"},
    ],
)
def test_report_names_every_unreadable_run_and_reports_the_rest(sweep: Path, tmp_path: Path, broken: dict) -> None:
    out = tmp_path / "out"
    shutil.copytree(sweep, out, symlinks=True)
    for run, how in broken.items():
        BREAK[how](out / run)
    BREAK["bad startup_seconds"](out / "other" / "seed-0") if (out / "other" / "seed-0").exists() else None
    proc = run_cli("report", str(out), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Traceback" not in proc.stderr
    left_out = proc.stdout[proc.stdout.index("left out") :]
    assert f"{len(broken)} run(s) left out" in proc.stdout
    for run in broken:
        assert run in left_out
    readable = {f"{a}/seed-{s}" for a in ("olpomdp", "other") for s in (0, 1)} - set(broken)
    table = pd.read_csv(out / "report" / "eval.csv")
    assert {f"{a}/seed-{s}" for a, s in zip(table["algo"], table["seed"])} == readable
    assert all(run in (out / "report" / "report.md").read_text() for run in broken)


def test_report_with_no_readable_run_is_one_line(sweep: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    shutil.copytree(sweep, out)
    for run in out.glob("*/seed-*"):
        (run / "result.json").write_text("{")
    _refused(run_cli("report", str(out), cwd=tmp_path), "no run", "olpomdp/seed-0", "other/seed-1")


@pytest.mark.parametrize(
    ("spec", "words"),
    [
        ({"algos": [{"label": "../../../escaped", "algo": "olpomdp"}]}, ["'../../../escaped'", "'/'"]),
        ({"algos": "olpomdp"}, ["no list 'algos'"]),
        ({"threshold": None}, ["'threshold'"]),
        ({"eval": {"freq": 100}}, ["'eval'"]),
        ({"seeds": [-1]}, ["seeds[0]"]),
        (["not", "a", "mapping"], ["is a list, not a mapping"]),
        ("billion laughs", ["billion laughs"]),
    ],
)
def test_report_on_a_hostile_stored_spec(sweep: Path, tmp_path: Path, spec: object, words: list[str]) -> None:
    out = tmp_path / "sub" / "out"
    shutil.copytree(sweep, out)
    if spec == "billion laughs":
        (out / "spec.yml").write_text(LAUGHS)
    elif isinstance(spec, dict):
        stored = yaml.safe_load((out / "spec.yml").read_text())
        (out / "spec.yml").write_text(yaml.safe_dump({**stored, **spec}))
    else:
        (out / "spec.yml").write_text(yaml.safe_dump(spec))
    before = _tree(tmp_path)
    _refused(run_cli("report", str(out), cwd=tmp_path), "spec.yml", *words)
    assert _new_paths(tmp_path, before) == set()


def test_multirun_report_leaves_out_unreadable_cells(tmp_path: Path) -> None:
    import numpy as np

    from sb3_olpomdp.harness.report.multirun import load_sweep_cells

    meta = {"alpha": 1e-5, "beta": 0.99, "runs": 2, "episodes": 100, "bin": 50, "net_arch": [3]}
    spec = {"algos": [{"label": name} for name in ("good", "garbage", "no-meta", "object", "missing")], "seeds": [0]}
    for name in ("good", "garbage", "no-meta", "object"):
        (tmp_path / name / "seed-0").mkdir(parents=True)
    cell = tmp_path / "{}" / "seed-0" / "cell.npz"
    np.savez(str(cell).format("good"), meta=json.dumps(meta), binned=np.zeros((2, 2)), theta=np.zeros((2, 5)))
    Path(str(cell).format("garbage")).write_bytes(b"PK\x03\x04 not a zip")
    np.savez(str(cell).format("no-meta"), meta=json.dumps({"alpha": 1}), binned=np.zeros((2, 2)), theta=np.zeros(1))
    np.savez(
        str(cell).format("object"), meta=json.dumps(meta), binned=np.array([[None]], dtype=object), theta=np.zeros(1)
    )
    cells, labels, problems = load_sweep_cells(tmp_path, spec)
    assert labels == ["good"] and cells[0][0] == meta
    names = ["garbage/seed-0", "no-meta/seed-0", "object/seed-0", "missing/seed-0"]
    assert [p.split(":")[0] for p in problems] == names
    assert "cannot be read" in problems[0] and "no meta" in problems[1] and "not finished" in problems[3]


# ------------------------------------------------------------------------- 5. one sweep per --out
def _lock_holder(out: Path) -> int | None:
    try:
        return json.loads((out / ".lock").read_text() or "{}").get("pid")
    except (OSError, ValueError):
        return None


def _wait_for(condition: Callable[[], bool], timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.1)


def test_second_compare_on_a_held_out_is_refused_naming_the_first(tmp_path: Path) -> None:
    """Two ``compare --resume`` on one --out: the second is refused while the first trains (pid, host, start)."""
    spec = _spec_file(tmp_path, n_timesteps=40_000_000)
    out = tmp_path / "out"
    args = [
        sys.executable,
        "-m",
        "sb3_olpomdp.cli",
        "compare",
        str(spec),
        "--out",
        str(out),
        "--resume",
        "--no-progress",
    ]
    first = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    try:
        _wait_for(lambda: _lock_holder(out) == first.pid, 120, "the first compare to hold the lock")
        _wait_for(lambda: (out / "olpomdp" / "seed-0" / "task.json").exists(), 120, "the first run to start")
        line = _refused(
            run_cli("compare", str(spec), "--out", str(out), "--resume", "--no-progress", cwd=tmp_path, timeout=90),
            "is in use by another sweep",
            f"pid {first.pid}",
            "started",
            "compare",
        )
        assert socket.gethostname() in line
        assert first.poll() is None  # the first goes on
    finally:
        first.send_signal(signal.SIGTERM)
        first.communicate(timeout=120)
    assert first.returncode == 143


def test_a_killed_holder_does_not_leave_the_lock_stuck(tmp_path: Path) -> None:
    from sb3_olpomdp.harness.run.lock import sweep_lock

    out = tmp_path / "out"
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            textwrap.dedent(f"""
        import time
        from sb3_olpomdp.harness.run.lock import sweep_lock
        with sweep_lock({str(out)!r}):
            time.sleep(600)
    """),
        ]
    )
    try:
        _wait_for(lambda: _lock_holder(out) == holder.pid, 60, "the holder to take the lock")
        with pytest.raises(UsageError, match=f"pid {holder.pid} on host"):
            with sweep_lock(out):
                pass
    finally:
        holder.kill()  # SIGKILL: it cannot release anything itself
        holder.wait(timeout=30)
    with sweep_lock(out):  # the kernel released it
        assert _lock_holder(out) == os.getpid()
    assert _lock_holder(out) is None  # released: no holder named


# ---------------------------------------------------------------- 6. rejected before the sweep starts
@pytest.mark.parametrize(
    ("text", "words"),
    [
        (yaml.safe_dump({**TINY, "seeds": [-1]}), ["seeds[0]", "0..4294967295", "-1"]),
        (yaml.safe_dump({**TINY, "seeds": [10**20]}), ["seeds[0]", "100000000000000000000"]),
        (yaml.safe_dump({**TINY, "seeds": [1.0e20]}), ["seeds[0]", "float"]),
        (yaml.safe_dump({**TINY, "seeds": [0.5]}), ["seeds[0]", "float 0.5"]),
        (yaml.safe_dump({**TINY, "seeds": [True]}), ["seeds[0]", "bool"]),
        (yaml.safe_dump({**TINY, "seeds": 10**20}), ["'seeds'", "1..10,000"]),
        (
            yaml.safe_dump({**TINY, "algos": {"olpomdp": {"policy_kwargs": {"net_arch": [4], "bogus": 1}}}}),
            ["algos.olpomdp", "policy_kwargs", "bogus", "net_arch"],
        ),
        (
            yaml.safe_dump({**TINY, "algos": {"ppo": {"policy_kwargs": "dict(net_arch=[8], netarch=[8])"}}}),
            ["algos.ppo", "ActorCriticPolicy", "netarch"],
        ),
        (yaml.safe_dump({**TINY, "algos": {"ppo": {"policy": "MlpPolicyy"}}}), ["algos.ppo", "MlpPolicyy"]),
        (yaml.safe_dump({**TINY, "grid": {"policy_kwargs.bogus": [1, 2]}}), ["policy_kwargs", "bogus"]),
        (
            yaml.safe_dump({**TINY, "algos": {"olpomdp": {"callback": [{"subprocess.run": {"args": "touch PWNED"}}]}}}),
            ["'callback'", "not supported by compare"],
        ),
    ],
)
def test_compare_rejects_before_any_run(tmp_path: Path, text: str, words: list[str]) -> None:
    _compare_refused(tmp_path, _spec_file(tmp_path, text), *words)


def test_largest_seed_runs(tmp_path: Path) -> None:
    """The bound is the real one: seed 2**32 - 1 trains and evaluates."""
    spec = _spec_file(tmp_path, seeds=[2**32 - 1])
    proc = run_cli("compare", str(spec), "--out", str(tmp_path / "out"), "--no-progress", cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr[-3000:]
    result = json.loads((tmp_path / "out" / "olpomdp" / f"seed-{2**32 - 1}" / "result.json").read_text())
    assert result["status"] == "ok"


@pytest.mark.parametrize("seed", ["-1", "4294967296"])
def test_reproduce_rejects_a_bad_seed(tmp_path: Path, seed: str) -> None:
    before = _tree(tmp_path)
    _refused(
        run_cli(
            "reproduce",
            "--seed",
            seed,
            "--runs",
            "2",
            "--episodes",
            "50",
            "--out",
            str(tmp_path / "out"),
            "--no-figures",
            "--no-progress",
            cwd=tmp_path,
        ),
        "--seed",
        seed,
        "0..4294967295",
    )
    assert _new_paths(tmp_path, before) == set()


def test_train_conf_file_with_a_python_tag(tmp_path: Path) -> None:
    conf = tmp_path / "conf.yml"
    payload = f"!!python/object/apply:os.system ['touch {tmp_path}/PWNED']"
    conf.write_text(f"{URIS}:\n  n_timesteps: 200\n  policy: {payload}\n")
    _refused(
        run_cli(
            "train",
            "--algo",
            "olpomdp",
            "--env",
            URIS,
            "-f",
            str(tmp_path / "logs"),
            "--conf-file",
            str(conf),
            cwd=tmp_path,
        ),
        "conf.yml",
        "python/object/apply:os.system",
        "line 3",
    )
    assert not (tmp_path / "PWNED").exists()
    assert not (tmp_path / "logs").exists()
