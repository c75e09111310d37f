"""frictiongym.train: training stable-baselines3 agents on the batched friction-damper env.

* :mod:`.config`: rl-baselines3-zoo hyperparameter files (``hyperparams/<algo>.yml``, tuned
  defaults per env id) and the resolved :class:`~.config.TrainConfig` of a run;
* :mod:`.trainer`: :func:`~.trainer.train`, :func:`~.trainer.resume`, :func:`~.trainer.load_run`;
* :mod:`.callbacks`: progress bar (mean dissipated power), held-out evaluation, checkpoints;
* :mod:`.resume_state`: what an exact resume needs beyond the model file;
* :mod:`.run_dir`: the run folder layout and atomic writes; :mod:`.signals`: SIGTERM as Ctrl-C;
* :mod:`.experiment`: the one experiment pipeline (train, evaluate, tabulate, report) of
  :mod:`.compare` (the headline comparison behind ``frictiongym compare``), :mod:`.suite_compare`
  (``compare --suite``) and :mod:`.sweep` (``frictiongym sweep``, the trials on Ray Tune).

stable-baselines3, torch and PyYAML are needed (``pip install 'frictiongym[train]'``).
"""
