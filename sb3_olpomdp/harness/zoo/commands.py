"""rl-zoo3's ``train`` and ``enjoy`` with ``olpomdp`` added to its algorithms.

rl-zoo3 has no plugin hook for algorithms; its documented pattern is a wrapper script that adds the
algorithm to :data:`rl_zoo3.utils.ALGOS` before calling its ``train()``. ``ALGOS`` is one dict shared by
reference by ``rl_zoo3.train``, ``rl_zoo3.enjoy`` and ``rl_zoo3.exp_manager``, so adding the key once
makes ``--algo olpomdp`` available everywhere while every rl-zoo3 algorithm (dqn, ppo, a2c, qrdqn,
trpo, ars, ...) stays available.

The default hyperparameter file (``--conf-file``) is this project's ``zoo_configs/<algo>.yml`` when it
has a section for the env id, else rl-zoo3's own ``hyperparams/<algo>.yml``.
"""

from __future__ import annotations

import argparse
import contextlib
import itertools
import os
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.zoo.guard import guarded_zoo

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm

#: name under which OLPOMDP is known to rl-zoo3
ALGO_NAME = "olpomdp"


def _shipped(name: str) -> Path:
    """A data folder of the project: the package ``sb3_olpomdp.<name>`` in a wheel, else the checkout's."""
    package = Path(__file__).resolve().parents[2]  # sb3_olpomdp/
    packaged = package / name
    return packaged if packaged.is_dir() else package.parent / name


def zoo_configs_dir() -> Path:
    """Folder of this project's rl-zoo3 hyperparameter files (``zoo_configs/``), checkout or wheel."""
    return _shipped("zoo_configs")


def comparisons_dir() -> Path:
    """Folder of the shipped comparison specs (``comparisons/``), checkout or wheel."""
    return _shipped("comparisons")


def register_olpomdp() -> dict[str, type[BaseAlgorithm]]:
    """Add OLPOMDP to rl-zoo3's algorithms (idempotent) and register the URIS and ``DropIn/*`` env ids.

    :return: rl-zoo3's ``ALGOS`` dict, now with ``"olpomdp"``.
    """
    import rl_zoo3
    import rl_zoo3.utils
    import uris_auv  # noqa: F401  (registers URIS/* ids)

    from sb3_olpomdp import OLPOMDP
    from sb3_olpomdp.harness.zoo import hyperparams_opt
    from sb3_olpomdp.harness.zoo.dropin_envs import register_dropin_envs

    rl_zoo3.utils.ALGOS[ALGO_NAME] = OLPOMDP
    register_dropin_envs()  # DropIn/* ids: the image and Dict envs of the drop-in comparison
    hyperparams_opt.register()  # so that ``train --algo olpomdp -optimize`` has a search space
    # ``rl_zoo3.ALGOS`` is the same object; keep it so if some version copied it.
    if rl_zoo3.ALGOS is not rl_zoo3.utils.ALGOS:  # pragma: no cover - defensive
        rl_zoo3.ALGOS[ALGO_NAME] = OLPOMDP
    return rl_zoo3.utils.ALGOS


#: rl-zoo3 algorithm name -> "module:Class", so a run process need not import rl-zoo3 (seconds of startup)
_LIGHT_ALGOS = {
    "olpomdp": "sb3_olpomdp:OLPOMDP",
    "a2c": "stable_baselines3:A2C",
    "ddpg": "stable_baselines3:DDPG",
    "dqn": "stable_baselines3:DQN",
    "ppo": "stable_baselines3:PPO",
    "sac": "stable_baselines3:SAC",
    "td3": "stable_baselines3:TD3",
    "ars": "sb3_contrib:ARS",
    "crossq": "sb3_contrib:CrossQ",
    "qrdqn": "sb3_contrib:QRDQN",
    "tqc": "sb3_contrib:TQC",
    "trpo": "sb3_contrib:TRPO",
    "ppo_lstm": "sb3_contrib:RecurrentPPO",
}


def known_algos(name: str | None = None) -> list[str]:
    """Algorithm names: the built-in table if it has ``name`` (fast), else all of rl-zoo3's plus olpomdp."""
    if name is not None and name in _LIGHT_ALGOS:
        return list(_LIGHT_ALGOS)
    return sorted(set(_LIGHT_ALGOS) | set(register_olpomdp()))


def algo_class(name: str) -> type[BaseAlgorithm]:
    """The algorithm class rl-zoo3 (with olpomdp) knows as ``name``."""
    import importlib

    if name in _LIGHT_ALGOS:
        module, cls = _LIGHT_ALGOS[name].split(":")
        return getattr(importlib.import_module(module), cls)
    return register_olpomdp()[name]


def default_conf_file(algo: str, env_id: str) -> str | None:
    """``zoo_configs/<algo>.yml`` if it has a section for ``env_id`` (or ``default``), else ``None``."""
    path = zoo_configs_dir() / f"{algo}.yml"
    if not path.is_file():
        return None
    from sb3_olpomdp.harness.zoo.hyperparams import read_sections

    sections = read_sections(path)
    if env_id in sections or "default" in sections:
        return str(path)
    return None


def _option(argv: Sequence[str], *names: str) -> str | None:
    """Value of the last ``--name VALUE`` / ``--name=VALUE`` in ``argv`` (``None`` if absent)."""
    value = None
    for i, arg in enumerate(argv):
        for name in names:
            if arg == name and i + 1 < len(argv):
                value = argv[i + 1]
            elif arg.startswith(name + "="):
                value = arg.split("=", 1)[1]
    return value


@contextlib.contextmanager
def _argparse_errors_as_usage_errors() -> Iterator[None]:
    """Make rl-zoo3's argparse errors raise :class:`UsageError` (one line, exit 2) instead of exiting."""
    original = argparse.ArgumentParser.error

    def error(self: argparse.ArgumentParser, message: str) -> NoReturn:
        raise UsageError(message)

    argparse.ArgumentParser.error = error  # type: ignore[method-assign]
    try:
        yield
    finally:
        argparse.ArgumentParser.error = original  # type: ignore[method-assign]


@contextlib.contextmanager
def _argv(prog: str, argv: Sequence[str]) -> Iterator[None]:
    saved = sys.argv
    sys.argv = [prog, *argv]
    try:
        yield
    finally:
        sys.argv = saved


def _option_values(argv: Sequence[str], name: str) -> list[str]:
    """The values of every ``name V1 V2 ...`` (up to the next option) and ``name=V`` in ``argv``."""
    values: list[str] = []
    for i, arg in enumerate(argv):
        if arg == name:
            values += list(itertools.takewhile(lambda a: not a.startswith("-"), argv[i + 1 :]))
        elif arg.startswith(name + "="):
            values.append(arg.split("=", 1)[1])
    return values


def _check_algo_env(algos: dict[str, type], argv: list[str], default_algo: str = "ppo") -> tuple[str, str]:
    """Check ``--algo`` and ``--env`` once the ``--gym-packages`` modules are imported; an ``--env module:EnvId``
    (Gymnasium's form; its module is named on the command line) imports ``module`` and is handed to rl-zoo3 as
    ``EnvId`` (``argv`` is changed in place). Returns ``(algo, env id)``."""
    from sb3_olpomdp.harness.spec.envs import check_env_id, import_gym_packages, registered_id

    algo = _option(argv, "--algo") or default_algo
    env_id = _option(argv, "--env") or "CartPole-v1"
    if algo not in algos:
        raise UsageError(f"unknown algo {algo!r}; allowed: {', '.join(sorted(algos))}")
    import_gym_packages(_option_values(argv, "--gym-packages"))
    if ":" in env_id:
        import_gym_packages([env_id.partition(":")[0]])
    check_env_id(env_id, "--env")
    if ":" in env_id:
        for i, arg in enumerate(argv):
            if arg == "--env" and i + 1 < len(argv) and argv[i + 1] == env_id:
                argv[i + 1] = registered_id(env_id)
            elif arg == f"--env={env_id}":
                argv[i] = f"--env={registered_id(env_id)}"
    return algo, registered_id(env_id)


#: the ``--help`` text of what ``train`` and ``enjoy`` trust (see :file:`docs/trust.md`)
TRUST_HELP = """\
What is trusted: a hyperparameter file (--conf-file FILE.yml), --hyperparams strings and a log folder (-f) are
data: their strings are parsed, never run, and the callback, env_wrapper, vec_env_wrapper and policy classes they
name resolve only from stable_baselines3, sb3_contrib, rl_zoo3.callbacks, rl_zoo3.wrappers, gymnasium.wrappers,
sb3_olpomdp and uris_auv. A .py --conf-file (or a Python package given as --conf-file) is code by name: rl-zoo3
runs it; so are the --gym-packages modules, which rl-zoo3 imports.
  --trust-module MODULE  also resolve those names from MODULE and its submodules (repeatable): you trust its code

Evaluation (and the objective of -optimize) acts greedily, as rl-zoo3 does outside Atari and MiniGrid:
  --stochastic-eval      evaluate each policy as it acts in training instead (sampled actions; for DQN, epsilon-greedy)
"""


def _pop_trusted(argv: list[str]) -> list[str]:
    """Remove every ``--trust-module MODULE`` from ``argv`` and return the modules (checked names)."""
    from sb3_olpomdp.harness.zoo.allowlist import check_module_name

    modules: list[str] = []
    while True:
        module = _pop_option(argv, "--trust-module", what="a Python module name")
        if module is None:
            return modules
        modules.append(check_module_name(module))


def train_main(argv: Sequence[str]) -> int:
    """``sb3-olpomdp train``: rl-zoo3's ``train`` with olpomdp and ``zoo_configs/`` as defaults, plus
    ``--trust-module MODULE`` (:data:`TRUST_HELP`)."""
    argv = list(argv)
    trusted = _pop_trusted(argv)
    stochastic_eval = _pop_flag(argv, "--stochastic-eval")
    if any(a in ("-h", "--help") for a in argv):
        algos = register_olpomdp()
        print(f"sb3-olpomdp train: rl-zoo3's train, with olpomdp among the algorithms.\n\n{TRUST_HELP}")
        with _argv("sb3-olpomdp train", argv):
            from rl_zoo3.train import train

            train()
        return 0
    algos = register_olpomdp()
    argv = list(argv)
    algo, env_id = _check_algo_env(algos, argv)
    conf = _option(argv, "--conf-file", "-conf")
    if conf is None:
        conf = default_conf_file(algo, env_id)
        if conf is not None:
            argv += ["--conf-file", conf]
        elif algo == ALGO_NAME:
            raise UsageError(
                f"no olpomdp hyperparameters for {env_id!r} in {zoo_configs_dir() / 'olpomdp.yml'}; "
                "pass --conf-file FILE.yml with a section for it"
            )
    elif not Path(conf).is_file() and conf.endswith((".yml", ".yaml", ".py")):
        raise UsageError(f"--conf-file {conf!r} does not exist")
    from rl_zoo3.train import train

    with (
        _argv("sb3-olpomdp train", argv),
        _argparse_errors_as_usage_errors(),
        guarded_zoo(trusted),
        _stochastic_eval(stochastic_eval),
    ):
        try:
            train()
        except ValueError as err:
            if "Hyperparameters not found" in str(err):
                raise UsageError(str(err)) from None
            raise
    return 0


def _pop_flag(argv: list[str], name: str) -> bool:
    """Remove every ``name`` from ``argv``; whether there was one."""
    found = name in argv
    argv[:] = [a for a in argv if a != name]
    return found


@contextlib.contextmanager
def _stochastic_eval(enabled: bool) -> Iterator[None]:
    """While ``rl_zoo3.train`` runs, its ``ExperimentManager`` evaluates with sampled actions (``enabled``).

    rl-zoo3 decides ``deterministic_eval`` in the manager's constructor (greedy unless Atari or MiniGrid) and has no
    option for it; it is used by both the training ``EvalCallback`` and the ``-optimize`` objective.
    """
    if not enabled:
        yield
        return
    import rl_zoo3.train
    from rl_zoo3.exp_manager import ExperimentManager

    class StochasticEvalManager(ExperimentManager):
        def __init__(self, *args: object, **kwargs: object) -> None:
            super().__init__(*args, **kwargs)  # type: ignore[arg-type]
            self.deterministic_eval = False

    saved = rl_zoo3.train.ExperimentManager
    rl_zoo3.train.ExperimentManager = StochasticEvalManager  # type: ignore[misc]
    try:
        yield
    finally:
        rl_zoo3.train.ExperimentManager = saved  # type: ignore[misc]


def _pop_option(argv: list[str], name: str, what: str = "a .gif path") -> str | None:
    """Remove ``name VALUE`` from ``argv`` and return VALUE (``None`` if absent)."""
    for i, arg in enumerate(argv):
        if arg == name:
            if i + 1 >= len(argv):
                raise UsageError(f"{name} needs a value ({what})")
            value = argv[i + 1]
            del argv[i : i + 2]
            return value
        if arg.startswith(name + "="):
            del argv[i]
            return arg.split("=", 1)[1]
    return None


def enjoy_main(argv: Sequence[str]) -> int:
    """``sb3-olpomdp enjoy``: rl-zoo3's ``enjoy`` (shows the agent), plus ``--gif PATH`` to record one.

    Headless machines: set ``SDL_VIDEODRIVER=dummy`` (done here when no display is present).
    """
    if not os.environ.get("DISPLAY"):
        os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    algos = register_olpomdp()
    argv = list(argv)
    gif = _pop_option(argv, "--gif")
    trusted = _pop_trusted(argv)
    if any(a in ("-h", "--help") for a in argv):
        print(
            "sb3-olpomdp enjoy: rl-zoo3's enjoy; extra option: --gif PATH  record the episode(s) to a GIF\n\n"
            f"{TRUST_HELP}"
        )
    else:
        _check_algo_env(algos, argv)
    if gif is not None:
        from sb3_olpomdp.harness.zoo.gif import record_gif

        with _argparse_errors_as_usage_errors(), guarded_zoo(trusted):
            path = record_gif(argv, gif)
        print(f"wrote {path}")
        return 0
    from rl_zoo3.enjoy import enjoy

    with _argv("sb3-olpomdp enjoy", argv), _argparse_errors_as_usage_errors(), guarded_zoo(trusted):
        enjoy()
    return 0
