"""rl-zoo3-format hyperparameter sections: read one for (algo, env id), apply overrides, turn it into
the keyword arguments of the algorithm's constructor (the subset of rl-zoo3's preprocessing that the
comparison harness supports)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.spec.expressions import parse_expression
from sb3_olpomdp.harness.spec.yaml_limits import read_yaml_file

#: rl-zoo3 keys that are not constructor arguments and that ``compare`` handles itself
RUN_KEYS = ("n_timesteps", "n_envs", "policy")
#: rl-zoo3 keys ``compare`` does not support (they change the env, which must stay the same for all algos)
UNSUPPORTED_KEYS = ("frame_stack", "env_wrapper", "vec_env_wrapper", "callback", "env_kwargs")
#: keyword arguments of ``VecNormalize`` that a ``normalize`` dict may set
NORMALIZE_KEYS = ("norm_obs", "norm_reward", "clip_obs", "clip_reward", "gamma", "epsilon")


def rl_zoo3_hyperparams_dir() -> Path | None:
    """rl-zoo3's own tuned hyperparameter folder (``None`` if rl-zoo3 is not installed)."""
    try:
        import rl_zoo3
    except ImportError:
        return None
    return Path(rl_zoo3.__file__).parent / "hyperparams"


def load_section(folder: Path, algo: str, env_id: str, fallback: bool = True) -> dict[str, Any]:
    """The ``env_id`` section (or ``default``) of ``folder/<algo>.yml``; with ``fallback``, then of
    rl-zoo3's own ``hyperparams/<algo>.yml`` (so e.g. ppo on CartPole-v1 gets rl-zoo3's tuned values).

    :raises UsageError: no such file or section.
    """
    return find_section(folder, algo, env_id, fallback)[0]


def find_section(
    folder: Path, algo: str, env_id: str, fallback: bool = True, label: str | None = None
) -> tuple[dict[str, Any], str]:
    """The hyperparameter section of (``algo``, ``env_id``) as rl-zoo3 looks it up, and where it was found.

    Files are tried in order: ``folder/<label>.yml`` (an entry labelled apart from its algorithm, e.g.
    ``olpomdp_variant``, may have its own file), ``folder/<algo>.yml``, then with ``fallback`` rl-zoo3's own
    ``hyperparams/<algo>.yml``; the first with a section for ``env_id`` wins, else the first with a ``default``
    section.

    :param folder: the spec's hyperparameter folder
    :param algo: the rl-zoo3 algorithm name
    :param env_id: the env id (a ``module:EnvId`` id is looked up as ``EnvId`` too)
    :param fallback: also try rl-zoo3's own files
    :param label: the spec entry's label
    :return: ``(section, source)``, the source as ``"<folder name>/<file> [<section>]"`` (rl-zoo3's folder named
        ``rl-zoo3 <version>``)
    :raises UsageError: no such file or section.
    """
    path, key, source, sections = _locate(folder, algo, env_id, fallback, label)
    return _section(path, sections, key), source


def locate_section(
    folder: Path, algo: str, env_id: str, fallback: bool = True, label: str | None = None
) -> tuple[Path, str, str]:
    """Where :func:`find_section` finds the section of (``algo``, ``env_id``): ``(file, section key, source)``.

    :raises UsageError: no such file or section.
    """
    return _locate(folder, algo, env_id, fallback, label)[:3]


def _locate(
    folder: Path, algo: str, env_id: str, fallback: bool, label: str | None
) -> tuple[Path, str, str, dict[str, Any]]:
    """:func:`locate_section`'s answer and the sections of the file it found (read once)."""
    folders = [(Path(folder), Path(folder).name)]
    zoo = rl_zoo3_hyperparams_dir() if fallback else None
    if zoo is not None and zoo.resolve() != Path(folder).resolve():
        folders.append((zoo, f"rl-zoo3 {_zoo_version()}"))
    names = ([label] if label and label != algo else []) + [algo]
    files = [(d / f"{name}.yml", where) for d, where in folders for name in names if name == algo or d == folders[0][0]]
    keys = [env_id] + ([env_id.partition(":")[2]] if ":" in env_id else [])
    loaded = [(path, where, read_sections(path)) for path, where in files if path.is_file()]
    for key in [*keys, "default"]:  # no exact section anywhere: a "default" section, if one exists
        for path, where, sections in loaded:
            if key in sections:
                return path, key, f"{where}/{path.name} [{key}]{tuned_note(path, key)}", sections
    tried = " or ".join(str(path) for path, _ in files)
    raise UsageError(f"no hyperparameters for algo {algo!r} on env {env_id!r} in {tried}")


#: the first words of the record ``sb3-olpomdp tune --export`` writes above a section it tuned
TUNED_RECORD = "# Tuned with sb3-olpomdp tune ("


def tuned_note(path: Path, key: str) -> str:
    """`` (tuned: NAME)`` if the section ``key`` of ``path`` carries the record of a ``tune --export`` (the comment
    lines right above it), else ``""``."""
    lines = path.read_text().splitlines()
    for i, line in enumerate(lines):
        if line.startswith(f"{key}:"):
            above = lines[max(0, i - 2) : i]
            record = next((x for x in above if x.startswith(TUNED_RECORD)), None)
            return "" if record is None else f" (tuned: {record[len(TUNED_RECORD) :].split(')', 1)[0]})"
    return ""


def is_published(source: str) -> bool:
    """Whether a section's source (:func:`locate_section`) is rl-zoo3's own tuned files."""
    return source.startswith("rl-zoo3 ")


def _zoo_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("rl_zoo3")
    except PackageNotFoundError:  # pragma: no cover - rl-zoo3 found but not installed as a distribution
        return "hyperparams"


def read_sections(path: Path) -> dict[str, Any]:
    """The sections of the rl-zoo3 hyperparameter file ``path`` (env id -> hyperparameters), read as bounded data
    (:mod:`~sb3_olpomdp.harness.spec.yaml_limits`).

    :raises UsageError: not bounded YAML, or not a mapping
    """
    sections = read_yaml_file(path, "hyperparameter file") or {}
    if not isinstance(sections, dict):
        kind = type(sections).__name__
        raise UsageError(f"hyperparameter file {str(path)!r} must map env ids to sections, got {kind}")
    return sections


def _section(path: Path, sections: dict[str, Any], key: str) -> dict[str, Any]:
    section = sections[key] or {}
    if not isinstance(section, dict):
        raise UsageError(f"section {key!r} of {str(path)!r} must be a mapping, got {type(section).__name__}")
    return dict(section)


def normalize_kwargs(hyperparams: dict[str, Any]) -> dict[str, Any] | None:
    """rl-zoo3's ``normalize`` key as ``VecNormalize`` keyword arguments (``None``: no normalisation).

    ``normalize: true`` normalises observations and rewards; a dict (or its Python-expression string, as
    rl-zoo3 writes it, e.g. ``"{'norm_obs': True, 'norm_reward': False}"``) picks from
    :data:`NORMALIZE_KEYS`. As in rl-zoo3, the reward discount defaults to the section's ``gamma``.
    Only the training env's rewards are normalised; evaluation sees raw rewards and the training env's
    observation statistics.

    :raises UsageError: any other value or key.
    """
    value = hyperparams.get("normalize", False)
    if isinstance(value, str):
        value = parse_expression("normalize", value)
    if value is False or value is None:
        return None
    if value is True:
        value = {}
    if not isinstance(value, dict) or set(value) - set(NORMALIZE_KEYS):
        raise UsageError(
            f"hyperparameter 'normalize' must be true, false or a dict of {', '.join(NORMALIZE_KEYS)}, "
            f"got {hyperparams['normalize']!r}"
        )
    out = dict(value)
    if "gamma" in hyperparams and "gamma" not in out:
        out["gamma"] = float(hyperparams["gamma"])
    return out


def to_model_kwargs(hyperparams: dict[str, Any]) -> tuple[str, int, dict[str, Any]]:
    """Split an rl-zoo3 section into ``(policy, n_envs, constructor kwargs)``.

    ``policy_kwargs``/``replay_buffer_class``/``replay_buffer_kwargs``/``train_freq`` strings are parsed (as data,
    never executed: :func:`~sb3_olpomdp.harness.spec.expressions.parse_expression`), ``lin_<x>``
    learning rates and clip ranges become linear schedules; ``normalize`` is validated and removed (see
    :func:`normalize_kwargs`, which the runner applies to the env).
    """
    hp = dict(hyperparams)
    for key in UNSUPPORTED_KEYS:
        if key in hp:
            raise UsageError(f"hyperparameter {key!r} is not supported by compare (all algos share one env)")
    normalize_kwargs(hp)
    hp.pop("normalize", None)
    policy = hp.pop("policy", "MlpPolicy")
    n_envs = int(hp.pop("n_envs", 1))
    hp.pop("n_timesteps", None)
    for key in ("policy_kwargs", "replay_buffer_class", "replay_buffer_kwargs", "train_freq"):
        if isinstance(hp.get(key), str):
            hp[key] = parse_expression(key, hp[key])
    for key in ("learning_rate", "clip_range", "clip_range_vf"):
        value = hp.get(key)
        if isinstance(value, str) and value.startswith("lin_"):
            from rl_zoo3.utils import linear_schedule  # rl-zoo3's own reading of "lin_<value>"

            hp[key] = linear_schedule(float(value.split("_", 1)[1]))
    return policy, n_envs, hp
