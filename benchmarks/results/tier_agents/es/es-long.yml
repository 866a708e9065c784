# configs/es.yml's SlidingMassVibration-v0 settings for 400 generations (the default runs 170): the longer run
# of benchmarks/results/tier_agents/README.md, section Evolution strategies.
beam_env/SlidingMassVibration-v0:
  env_kwargs:
    observe_modes: true
    observe_vibration: true
    preview: 16
    preview_stride: 10
  n_timesteps: 188160000
  population: 48
  episodes: 32
  sigma: 0.05
  learning_rate: 0.01
  hidden: 32
  relative: 0.3
  pool: 512
  constants: 21
  eval_every: 10
  workers: 2
  fitness: episode-ranks
