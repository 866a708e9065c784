"""Baselines: the paper's stepwise optimizer (:mod:`.stepwise`) and fixed positions (:mod:`.fixed`)."""
