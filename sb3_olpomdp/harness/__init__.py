"""The comparison harness behind ``sb3-olpomdp train | enjoy | compare | report | reproduce``.

Four rooms, each a subpackage:

* :mod:`~sb3_olpomdp.harness.spec` -- what an experiment is: the comparison spec, its grids and multi-run cells,
  the checks of its names, and hyperparameter strings parsed as data;
* :mod:`~sb3_olpomdp.harness.zoo` -- rl-zoo3: ``train`` and ``enjoy`` with OLPOMDP added, its hyperparameter
  files, the optuna search space, the drop-in envs;
* :mod:`~sb3_olpomdp.harness.run` -- running it: one run, the sweep and its backends (local pool, Ray), signals,
  ``--resume``, atomic files, the fused engine's runs and ``reproduce``;
* :mod:`~sb3_olpomdp.harness.report` -- reading it back: event files to pandas, tables, figures, rliable
  aggregates and the comparison as TensorBoard data.

Nothing is imported here: ``import sb3_olpomdp`` stays free of the harness and its optional dependencies.
"""
