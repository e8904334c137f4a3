"""An rl-zoo3 log folder read as data: its YAML files without PyYAML's unsafe loader, its ``vecnormalize.pkl``
without unpickling anything but normalisation statistics.

rl-zoo3 reads a log folder's ``config.yml`` and ``args.yml`` (``enjoy``, ``get_saved_hyperparams``,
``get_trained_models``) with ``yaml.load(f, Loader=yaml.UnsafeLoader)``, which runs whatever a
``!!python/object/apply:`` tag names, and ``VecNormalize.load`` unpickles ``vecnormalize.pkl``, which runs
whatever the pickle names. Inside :func:`~sb3_olpomdp.harness.zoo.guard.guarded_zoo`:

* :data:`GUARDED_YAML` stands in for the module ``yaml`` in rl-zoo3's modules: its ``load`` reads with
  :class:`~sb3_olpomdp.harness.spec.yaml_limits.LogFolderLoader` (plain YAML plus rl-zoo3's own ``OrderedDict``
  and ``tuple`` tags) whatever loader is asked for, its ``safe_load`` (the ``--conf-file``) with
  :class:`~sb3_olpomdp.harness.spec.yaml_limits.BoundedSafeLoader`; both bounded, both refusing every other tag
  in one line;
* :func:`load_vec_normalize` stands in for ``VecNormalize.load``: its unpickler finds only the classes a
  ``VecNormalize`` statistics file holds (:data:`PICKLE_GLOBALS`: ``VecNormalize``, ``RunningMeanStd``,
  Gymnasium spaces, NumPy arrays, dtypes and random generators).
"""

from __future__ import annotations

import pickle
from pathlib import Path
from typing import IO, Any

import yaml

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.spec.yaml_limits import BoundedSafeLoader, LogFolderLoader, read_yaml_stream

#: module -> names an unpickled ``vecnormalize.pkl`` may refer to ("*": any class of the module derived from
#: gymnasium's ``Space``, for the observation and action spaces)
PICKLE_GLOBALS: dict[str, tuple[str, ...]] = {
    "stable_baselines3.common.vec_env.vec_normalize": ("VecNormalize",),
    "stable_baselines3.common.running_mean_std": ("RunningMeanStd",),
    "collections": ("OrderedDict",),
    "numpy": ("dtype", "ndarray"),
    "numpy._core.multiarray": ("_reconstruct", "scalar"),
    "numpy.core.multiarray": ("_reconstruct", "scalar"),
    "numpy.random._pickle": ("__generator_ctor", "__bit_generator_ctor", "__randomstate_ctor"),
    "numpy.random.bit_generator": ("SeedSequence", "__pyx_unpickle_SeedSequence"),
    "numpy.random._pcg64": ("PCG64", "PCG64DXSM"),
    "numpy.random._mt19937": ("MT19937",),
    "numpy.random._philox": ("Philox",),
    "numpy.random._sfc64": ("SFC64",),
}
#: a dtype class of NumPy 2 (``numpy.dtypes.Float32DType``) may be named too
_DTYPE_MODULE = "numpy.dtypes"


def _stream_name(stream: Any) -> str:
    name = getattr(stream, "name", None)
    return repr(str(name)) if name is not None else "(a YAML stream)"


class _GuardedYaml:
    """The module ``yaml`` as rl-zoo3's modules see it inside the guard (see the module docstring)."""

    def __getattr__(self, name: str) -> Any:
        return getattr(yaml, name)

    @staticmethod
    def load(stream: IO[str] | str, Loader: Any = None) -> Any:  # noqa: N803 - yaml.load's own argument name
        """A log folder's YAML (``config.yml``, ``args.yml``), read with :class:`LogFolderLoader`."""
        data = _read(stream, f"log folder file {_stream_name(stream)}", LogFolderLoader)
        if not isinstance(data, dict):
            raise UsageError(f"log folder file {_stream_name(stream)} is not a mapping (a log folder rl-zoo3 wrote?)")
        return data

    @staticmethod
    def safe_load(stream: IO[str] | str) -> Any:
        """A hyperparameter file (``--conf-file``), read with :class:`BoundedSafeLoader`."""
        return _read(stream, f"hyperparameter file {_stream_name(stream)}", BoundedSafeLoader)


def _read(stream: IO[str] | str, what: str, loader: type[BoundedSafeLoader]) -> Any:
    from sb3_olpomdp.harness.spec.yaml_limits import load_yaml_text

    return load_yaml_text(stream, what, loader) if isinstance(stream, str) else read_yaml_stream(stream, what, loader)


#: stands in for ``yaml`` in ``rl_zoo3.utils``, ``rl_zoo3.enjoy``, ``rl_zoo3.exp_manager``
GUARDED_YAML = _GuardedYaml()


class _StatisticsUnpickler(pickle.Unpickler):
    """Finds only :data:`PICKLE_GLOBALS` (and Gymnasium spaces, NumPy dtype classes)."""

    def find_class(self, module: str, name: str) -> Any:  # noqa: D102 - see the class
        import gymnasium

        if name in PICKLE_GLOBALS.get(module, ()):
            return super().find_class(module, name)
        if module.startswith("gymnasium.spaces") or module == _DTYPE_MODULE:
            found = super().find_class(module, name)
            if isinstance(found, type) and (issubclass(found, gymnasium.spaces.Space) or module == _DTYPE_MODULE):
                return found
        raise pickle.UnpicklingError(f"it names {module}.{name}, which a VecNormalize statistics file does not hold")


def load_vec_normalize(load_path: str | Path, venv: Any) -> Any:
    """``VecNormalize.load`` whose unpickler finds only what normalisation statistics hold.

    :param load_path: the ``vecnormalize.pkl``
    :param venv: the VecEnv to wrap
    :raises UsageError: the file holds anything else, or is not a pickle of a ``VecNormalize``
    """
    from stable_baselines3.common.vec_env import VecNormalize

    where = f"VecNormalize statistics {str(load_path)!r}"
    try:
        with open(load_path, "rb") as f:
            vec_normalize = _StatisticsUnpickler(f).load()
    except pickle.UnpicklingError as err:
        raise UsageError(f"{where} are refused: {err} (a log folder is data; only statistics are read)") from None
    except (OSError, EOFError, ImportError, ValueError, TypeError, AttributeError, IndexError) as err:
        raise UsageError(f"{where} cannot be read: {type(err).__name__}: {err}") from None
    if not isinstance(vec_normalize, VecNormalize):
        raise UsageError(f"{where} hold a {type(vec_normalize).__name__}, not a VecNormalize")
    vec_normalize.set_venv(venv)
    return vec_normalize
