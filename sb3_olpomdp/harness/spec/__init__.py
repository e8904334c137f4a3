"""What an experiment is: the comparison spec (:mod:`.comparison`), its ``grid:``/``cells:`` (:mod:`.grid`) and
``multirun:`` (:mod:`.multirun`) sections, the checks of its names against the algorithms and envs they name
(:mod:`.checks`), and the restricted parser that reads hyperparameter strings as data (:mod:`.expressions`). A suite
(``tasks:``) is :mod:`.suite`, its normalising scores' allow-lists :mod:`.references`; env ids and ``--gym-packages``
are resolved by :mod:`.envs`.
A spec is data: loading one validates every key and runs no code."""
