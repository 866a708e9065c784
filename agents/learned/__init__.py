"""Learned agents: the ES agents' MLP and its file (:mod:`.es_policy`), the shipped agents
(:mod:`.catalogue`), what lies in and beside an SB3 zip (:mod:`.sb3_files`), Stable-Baselines3
loading (:mod:`.sb3_policy`), and the MLP as SB3 PPO and SAC policies (:mod:`.sb3_gated`)."""
