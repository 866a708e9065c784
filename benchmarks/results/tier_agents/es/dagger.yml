beam_env/SlidingMassVibration-v0:
  env_kwargs:
    observe_modes: true
    observe_vibration: true
    preview: 40
    preview_stride: 2
  n_timesteps: 14112000
  population: 48
  episodes: 32
  sigma: 0.02
  learning_rate: 0.003
  hidden: 128
  relative: 0.022222222222222223
  pool: 1000
  constants: 21
  eval_every: 5
  workers: 2
  fitness: episode-ranks
  imitate: oracle-lqr
  imitate_rounds: 6
  imitate_episodes: 256
  imitate_epochs: 15
