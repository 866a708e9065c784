"""The files agents are kept in: one atomic writer (:mod:`.atomic`), safe loading of model files
(:mod:`.safe_loading`; VecNormalize statistics as JSON, :mod:`.vecnormalize`) and a run's directory
(:mod:`.run_directory`). Nothing here runs code a file carries."""
