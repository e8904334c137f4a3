"""rl-zoo3 with OLPOMDP among its algorithms: ``train`` and ``enjoy`` (:mod:`.commands`) under this project's
input rules (:mod:`.guard`), rl-zoo3-format hyperparameter sections (:mod:`.hyperparams`), OLPOMDP's optuna
search space (:mod:`.hyperparams_opt`), ``enjoy --gif`` (:mod:`.gif`) and the image and ``Dict`` drop-in envs
(:mod:`.dropin_envs`)."""
