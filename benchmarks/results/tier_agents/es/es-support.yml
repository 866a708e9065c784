# configs/es.yml's entry for the support as it was for run es-support-s0 (ES from random weights):
# python train.py --algo es --env beam_env/MovableSupportVibration-v0 --config benchmarks/results/tier_agents/es/es-support.yml --out runs/es-support-s0
beam_env/MovableSupportVibration-v0:
  # The same observation and search as SlidingMassVibration-v0's, for 150 generations: the support
  # env (8 substeps) steps about 1.7x slower.
  env_kwargs:
    observe_modes: true
    observe_vibration: true
    preview: 16
    preview_stride: 10
  n_timesteps: 70560000   # 150 generations of 49 x 32 episodes of 300 steps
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
