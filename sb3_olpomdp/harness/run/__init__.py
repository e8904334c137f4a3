"""Running experiments: one (algo, seed) run in its own process (:mod:`.runner`), the sweep of a spec (:mod:`.compare`)
on a local pool or Ray (:mod:`.backends`, :mod:`.ray_session`), signals that stop it whole (:mod:`.interrupts`),
``--resume`` of the same experiment only (:mod:`.resume`), files written atomically (:mod:`.atomic`), the machine a
run ran on (:mod:`.machine`), runs on the fused engine (:mod:`.fused`, ``engine: fused``; :mod:`.multirun`,
multi-run cells) and ``sb3-olpomdp reproduce`` (:mod:`.reproduce_args`, its flags; :mod:`.reproduce`, its cells as a
sweep). A suite's runs are :mod:`.suite` (its normalising scores :mod:`.scores`); ``compare --plan`` is
:mod:`.plan`."""
