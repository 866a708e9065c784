beam_env/MovableSupportVibration-v0:
  env_kwargs:
    observe_modes: true
    observe_vibration: true
    preview: 40
    preview_stride: 2
  n_timesteps: 28224000
  population: 48
  episodes: 32
  sigma: 0.02
  learning_rate: 0.003
  hidden: 256
  relative: 0.05
  pool: 1000
  constants: 21
  eval_every: 5
  workers: 1
  fitness: episode-ranks
  init: agents/pretrained/starts/dagger-student-MovableSupportVibration-v0.json
