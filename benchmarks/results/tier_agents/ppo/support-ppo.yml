# configs/ppo.yml's support entry as it was for the runs from the tip-parking ES agent:
# python train.py --algo ppo --env beam_env/MovableSupportVibration-v0 --config benchmarks/results/tier_agents/ppo/support-ppo.yml --out runs/support-ppo-s0
beam_env/MovableSupportVibration-v0:
  # The support tier, as SlidingMassVibration-v0's entry but started from the ES agent trained there
  # (not shipped: it parks the support at the tip and ties that constant); oracle-lqr has no support
  # model to teach. The observation of configs/es.yml's support entry (a 0.8 s preview every 50 ms).
  env_kwargs:
    observe_modes: true
    observe_vibration: true
    preview: 16
    preview_stride: 10
  policy: GatedMlpPolicy
  init: benchmarks/results/tier_agents/es/es-support-s0_best_model.json
  n_timesteps: 600000
  n_envs: 16
  n_steps: 256
  batch_size: 1024
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.00001
  clip_range: 0.1
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  normalize: "dict(norm_obs=False, norm_reward=True)"
  policy_kwargs: "dict(vf_arch=[64, 64], log_std_init=-5.5, actor_warmup=200)"
