# PPO hyperparameters, rl-baselines3-zoo layout (top-level keys are env ids). Used by train.py
# (`python train.py --algo ppo`) and by the zoo (`python -m rl_zoo3.train --algo ppo -conf configs/ppo.yml`).
# Only keys the zoo understands: n_timesteps, n_envs, policy, normalize, policy_kwargs, env_wrapper
# (and env_kwargs); the rest go to stable_baselines3.PPO. These values produced the shipped agents (agents/pretrained/).
beam_env/SlidingMassBeam-v0:
  # the agent decides every 10 steps (50 ms): ActionRepeat holds each action for 10 env steps and sums
  # their rewards, so n_timesteps, n_steps and gamma are per decision (2M env steps; 0.995 per env step)
  env_wrapper:
    - beam_env.envs.wrappers.ActionRepeat:
        repeat: 10
  n_timesteps: 200000
  policy: MlpPolicy
  n_envs: 8
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.951
  gae_lambda: 0.95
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
  gae_lambda: 0.95
  learning_rate: 0.001
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  normalize: "dict(norm_obs=True, norm_reward=True)"
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=0.0, ortho_init=False)"

beam_env/SlidingMassVibration-v0:
  # The vibration tier (`python train.py --algo ppo --env ...`; without --algo the tier trains ES,
  # configs/es.yml). This trains, but does NOT beat best-fixed: on the validation seeds it lands
  # near the best constant command (-40 to -55 % against best-fixed), as every PPO and SAC variant
  # tried did (benchmarks/results/tier_agents/README.md, run B). No PPO is shipped for this id.
  # One decision per 5 ms step; the modal state observed (observe_modes).
  env_kwargs:
    observe_modes: true
  n_timesteps: 1500000
  policy: MlpPolicy
  n_envs: 32
  n_steps: 256
  batch_size: 2048
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  normalize: "dict(norm_obs=True, norm_reward=True)"
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-0.5, ortho_init=False)"
