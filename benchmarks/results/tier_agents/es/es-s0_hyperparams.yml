beam_env/SlidingMassVibration-v0:
  env_kwargs:
    observe_modes: true
    observe_vibration: true
    preview: 16
    preview_stride: 10
  n_timesteps: 70560000
  population: 48
  episodes: 24
  sigma: 0.05
  learning_rate: 0.02
  hidden: 32
  relative: 0.3
  pool: 512
  constants: 21
  eval_every: 10
  workers: 2
  fitness: episode-ranks
  n_envs: 512
