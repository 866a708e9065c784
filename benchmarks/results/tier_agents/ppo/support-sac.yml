# configs/sac.yml's support entry as it was for the runs from the tip-parking ES agent:
# python train.py --algo sac --env beam_env/MovableSupportVibration-v0 --config benchmarks/results/tier_agents/ppo/support-sac.yml --out runs/sac-support-s0
beam_env/MovableSupportVibration-v0:
  # The support tier: SlidingMassVibration-v0's SAC settings, started from the ES agent trained on the
  # support (no teacher exists there), 5,000 critic-only gradient steps. NOT shipped: once the actor
  # learns, the eval return falls from the start's -0.08 to -0.56 within 36k steps (98 steps/s;
  # benchmarks/results/tier_agents/ppo/sac-support-s0.log).
  env_kwargs:
    observe_modes: true
    observe_vibration: true
    preview: 16
    preview_stride: 10
  policy: GatedMlpPolicy
  init: benchmarks/results/tier_agents/es/es-support-s0_best_model.json
  n_timesteps: 60000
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
  policy_kwargs: "dict(qf_arch=[256, 256], log_std_init=-5.0, actor_warmup=5000, actor_lr_scale=0.03)"
