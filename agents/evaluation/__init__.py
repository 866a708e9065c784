"""Evaluation: running a policy's episodes and the statistics every script reports (:mod:`.episodes`,
re-exported here), the scripts' arguments (:mod:`.args`), the env each policy runs on (:mod:`.envs`)
and evaluate.py's report (:mod:`.report`)."""

from beam_agents.evaluation.episodes import mean_ci, paired_difference, relative_gains, run_episode, summarize

__all__ = ["mean_ci", "paired_difference", "relative_gains", "run_episode", "summarize"]
