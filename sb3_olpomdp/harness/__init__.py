"""The comparison harness behind ``sb3-olpomdp train | enjoy | compare | report``.

Modules, one concept each: :mod:`~sb3_olpomdp.harness.zoo` (rl-zoo3's train/enjoy with olpomdp),
:mod:`~sb3_olpomdp.harness.hyperparams` (rl-zoo3-format sections), :mod:`~sb3_olpomdp.harness.spec`
(comparison spec), :mod:`~sb3_olpomdp.harness.runner` (one run), :mod:`~sb3_olpomdp.harness.backends`
(local pool / Ray), :mod:`~sb3_olpomdp.harness.compare` (the sweep), :mod:`~sb3_olpomdp.harness.report`
(TensorBoard -> pandas -> figures, tables, rliable). Nothing is imported here: ``import sb3_olpomdp``
stays free of the harness and its optional dependencies.
"""
