"""Learned agents: the ES agents' MLP and its file (:mod:`.es_policy`), Stable-Baselines3 loading and the
shipped catalogue (:mod:`.sb3_policy`), and the MLP as SB3 PPO and SAC policies (:mod:`.sb3_gated`)."""
