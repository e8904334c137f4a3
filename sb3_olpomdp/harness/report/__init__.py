"""Reading experiments back: the runs of a sweep from their event files (:mod:`.run_data`), learning curves
with bootstrap intervals (:mod:`.curves`, :mod:`.figures`), the convergence table and rliable aggregates
(:mod:`.sweep`, :mod:`.tables`, :mod:`.rliable_compat`), several sweeps in one report (:mod:`.compare`), the
comparison as TensorBoard data (:mod:`.tensorboard`) and the reports of multi-run cells, the paper's
Figs. 6-9 among them (:mod:`.multirun`, :mod:`.paper_figures`). Event files are read by :mod:`.event_reader`; rliable's
stratified bootstrap and probability of improvement, vectorised, are :mod:`.stratified` and :mod:`.improvement`
(:mod:`.final_returns` for one task); a suite's cross-task report is :mod:`.cross_task` (its figures
:mod:`.cross_task_figures`, its TensorBoard data :mod:`.cross_task_tensorboard`)."""
