beam_env/SlidingMassVibration-v0:
  env_kwargs:
    observe_modes: true
    observe_vibration: true
    preview: 40
    preview_stride: 2
  policy: GatedMlpPolicy
  init: /work/scratch/ppo/student256.json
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
  policy_kwargs: "dict(qf_arch=[256, 256], log_std_init=-5.0, actor_warmup=10000, actor_lr_scale=0.1, anchor=1.0)"
