"""What an experiment is: the comparison spec (:mod:`.comparison`), its ``grid:``/``cells:`` (:mod:`.grid`) and
``multirun:`` (:mod:`.multirun`) sections, the checks of its names against the algorithms and envs they name
(:mod:`.checks`), and the restricted parser that reads hyperparameter strings as data (:mod:`.expressions`).
A spec is data: loading one validates every key and runs no code."""
