beam_env/SlidingMassVibration-v0:
  env_kwargs:
    observe_modes: true
    observe_vibration: true
    preview: 40
    preview_stride: 2
  policy: GatedMlpPolicy
  init: /work/scratch/ppo/student256.json
  n_timesteps: 1000000
  n_envs: 16
  n_steps: 256
  batch_size: 1024
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.00003
  clip_range: 0.1
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  normalize: "dict(norm_obs=False, norm_reward=True)"
  policy_kwargs: "dict(vf_arch=[64, 64], log_std_init=-5.0, actor_warmup=200)"
