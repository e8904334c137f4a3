"""Reading experiments back: the runs of a sweep from their event files (:mod:`.run_data`), learning curves
with bootstrap intervals (:mod:`.curves`, :mod:`.figures`), the convergence table and rliable aggregates
(:mod:`.sweep`, :mod:`.tables`, :mod:`.rliable_compat`), several sweeps in one report (:mod:`.compare`), the
comparison as TensorBoard data (:mod:`.tensorboard`) and the reports of multi-run cells, the paper's
Figs. 6-9 among them (:mod:`.multirun`, :mod:`.paper_figures`)."""
