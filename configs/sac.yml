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

beam_env/SlidingMassVibration-v0:
  # The vibration tier (`python train.py --algo sac --env ...`). Not an rl_zoo3 entry: the policy and
  # the start are train.py's own (agents/training/warm_start.py). The actor is the ES policy's MLP
  # (agents/learned/sb3_gated.py: GatedSACPolicy), started from the DAgger student of configs/ppo.yml's run
  # (oracle-lqr, 8 rounds of 256 episodes, 256 units, seed 1; the same weights as the shipped ppo's
  # start); 10,000 critic-only gradient steps, then the actor at 1/10 of the critics' learning rate,
  # held near the student by a behaviour-cloning term (anchor=10). Without the anchor SAC lost the
  # student's gain within 16k steps; with it, it keeps the gain and adds none (run sacD of
  # benchmarks/results/tier_agents/README.md, section PPO and SAC from the DAgger student). Shipped.
  env_kwargs:
    observe_modes: true
    observe_vibration: true
    preview: 40
    preview_stride: 2
  policy: GatedMlpPolicy
  init: agents/pretrained/starts/dagger-student-SlidingMassVibration-v0.json
  n_timesteps: 120000
  n_envs: 4
  learning_starts: 4000
  buffer_size: 300000
  batch_size: 256
  gamma: 0.99
  tau: 0.005
  learning_rate: 0.0003
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto_0.001
  target_entropy: -4.0
  normalize: "dict(norm_obs=False, norm_reward=False)"
  policy_kwargs: "dict(qf_arch=[256, 256], log_std_init=-5.0, actor_warmup=10000, actor_lr_scale=0.1, anchor=10.0)"

beam_env/MovableSupportVibration-v0:
  # The support tier: SlidingMassVibration-v0's anchored SAC, started from the shipped es agent of the
  # support (taught by oracle-rollout with DAgger, then ES), 80k steps (the support env, 8 substeps
  # a step, trains at about 80 steps/s). Shipped (benchmarks/results/tier_agents/README.md, section
  # The support).
  env_kwargs:
    observe_modes: true
    observe_vibration: true
    preview: 40
    preview_stride: 2
  policy: GatedMlpPolicy
  init: agents/pretrained/es-MovableSupportVibration-v0.json
  n_timesteps: 80000
  n_envs: 4
  learning_starts: 4000
  buffer_size: 300000
  batch_size: 256
  gamma: 0.99
  tau: 0.005
  learning_rate: 0.0003
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto_0.001
  target_entropy: -4.0
  normalize: "dict(norm_obs=False, norm_reward=False)"
  policy_kwargs: "dict(qf_arch=[256, 256], log_std_init=-5.0, actor_warmup=10000, actor_lr_scale=0.1, anchor=10.0)"
