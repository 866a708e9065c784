"""The library behind ``train.py``: one job per module, imported by the script and the tests.

========================  =====================================================================
:mod:`.errors`            :class:`UsageError` (a bad command line or config)
:mod:`.seeds`             the seed ranges a run uses (training, evaluation, validation)
:mod:`.hyperparams`       the rl-baselines3-zoo hyperparameter file: reading and interpreting it
:mod:`.run_config`        :class:`RunConfig`, the frozen settings of a run (``config.yml``)
:mod:`.envs`              the training and evaluation vector envs
:mod:`.checkpoint_files`  model, VecNormalize and replay-buffer files, written atomically
:mod:`.callbacks`         Ctrl-C, evaluation and checkpoint callbacks
:mod:`.model`             a new model, or the one a checkpoint continues; the logger
:mod:`.learning_curve`    ``learning_curve.png``
:mod:`.comparison`        the final comparison with the baselines on the validation seeds
:mod:`.ship`              copying a run's best model to ``agents/pretrained/``
========================  =====================================================================

The run directory's layout is :class:`beam_agents.files.run_directory.RunDirectory` (read back by
:mod:`beam_agents.learned.sb3_policy`). Nothing is imported here, so that importing one module does not import
Stable-Baselines3 and torch for the others.
"""
