# Evolution strategies (agents/training/es.py), keyed by env id like the zoo files. Used by train.py
# (`python train.py --algo es`); rl_zoo3 has no ES. n_timesteps counts env steps: the run plays
# n_timesteps // ((population + 1) * episodes * episode steps) generations. The other keys are the
# fields of agents.training.es.ESSettings; env_kwargs are the env's keywords (the observation options).
beam_env/SlidingMassVibration-v0:
  # The modal state (a modal observer), the tip vibration (tip sensor less the calibrated static
  # deflection) and a 0.8 s preview of the arm's planned angular acceleration (the robot's motion
  # controller knows its plan), with the payload.
  env_kwargs:
    observe_modes: true
    observe_vibration: true
    preview: 16
    preview_stride: 10
  n_timesteps: 79968000   # 170 generations of 49 x 32 episodes of 300 steps: under 10 min on 2 cores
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
