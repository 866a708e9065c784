# PPO hyperparameters, rl-baselines3-zoo layout (top-level keys are env ids). Used by train.py
# (`python train.py --algo ppo`) and by the zoo (`python -m rl_zoo3.train --algo ppo -conf configs/ppo.yml`).
# Only keys the zoo understands: n_timesteps, n_envs, policy, normalize, policy_kwargs (and env_kwargs);
# the rest go to stable_baselines3.PPO. These values produced the shipped agents (agents/pretrained/).
beam_env/SlidingMassBeam-v0:
  n_timesteps: 2000000
  policy: MlpPolicy
  n_envs: 8
  n_steps: 2048
  batch_size: 512
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.9
  learning_rate: 0.0005
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  normalize: "dict(norm_obs=True, norm_reward=True)"
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=0.0, ortho_init=False)"

beam_env/MovableSupportBeam-v0:
  n_timesteps: 800000
  policy: MlpPolicy
  n_envs: 8
  n_steps: 1024
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.9
  learning_rate: 0.001
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  normalize: "dict(norm_obs=True, norm_reward=True)"
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=0.0, ortho_init=False)"
