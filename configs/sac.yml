# SAC hyperparameters, rl-baselines3-zoo layout (top-level keys are env ids). Used by train.py
# (`python train.py --algo sac`) and by the zoo (`python -m rl_zoo3.train --algo sac -conf configs/sac.yml`).
# Only keys the zoo understands: n_timesteps, n_envs, policy, normalize, policy_kwargs, env_wrapper
# (and env_kwargs); the rest go to stable_baselines3.SAC. These values produced the shipped agents (agents/pretrained/).
beam_env/SlidingMassBeam-v0:
  # the agent decides every 10 steps (50 ms): ActionRepeat holds each action for 10 env steps and sums
  # their rewards, so n_timesteps, learning_starts and gamma are per decision (1M env steps)
  env_wrapper:
    - beam_env.envs.wrappers.ActionRepeat:
        repeat: 10
  n_timesteps: 100000
  policy: MlpPolicy
  n_envs: 4
  learning_starts: 800
  buffer_size: 200000
  batch_size: 256
  gamma: 0.951
  tau: 0.005
  learning_rate: 0.0003
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  normalize: "dict(norm_obs=True, norm_reward=False)"
  policy_kwargs: "dict(net_arch=[128, 128])"

beam_env/MovableSupportBeam-v0:
  # the agent decides every 10 steps (50 ms), as on SlidingMassBeam-v0: per-step SAC (100k steps)
  # lost to the best constant; n_timesteps, learning_starts and gamma are per decision (1M env steps)
  env_wrapper:
    - beam_env.envs.wrappers.ActionRepeat:
        repeat: 10
  n_timesteps: 100000
  policy: MlpPolicy
  n_envs: 4
  learning_starts: 800
  buffer_size: 200000
  batch_size: 256
  gamma: 0.904
  tau: 0.005
  learning_rate: 0.0003
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  normalize: "dict(norm_obs=True, norm_reward=False)"
  policy_kwargs: "dict(net_arch=[128, 128])"
