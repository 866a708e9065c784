# Evolution strategies (agents/training/es.py), keyed by env id like the zoo files. Used by train.py
# (`python train.py --algo es`); rl_zoo3 has no ES. n_timesteps counts env steps: the run plays
# n_timesteps // ((population + 1) * episodes * episode steps) generations. The other keys are the
# fields of agents.training.es.ESSettings; env_kwargs are the env's keywords (the observation options).
beam_env/SlidingMassVibration-v0:
  # The modal state (a modal observer), the tip vibration (tip sensor less the calibrated static
  # deflection) and a 0.4 s preview of the arm's planned angular acceleration, every 10 ms (the
  # robot's motion controller knows its plan), with the payload. The MLP is first taught by
  # oracle-lqr (agents/lqr.py) with DAgger (agents/training/imitation.py): 6 rounds of 256 episodes;
  # then 15 ES generations fine-tune it on the tier's own score. Its command is at most two steps of
  # full-speed travel from where the block is (relative = 2 x 0.005 m / 0.45 m).
  env_kwargs:
    observe_modes: true
    observe_vibration: true
    preview: 40
    preview_stride: 2
  n_timesteps: 7056000   # 15 generations of 49 x 32 episodes of 300 steps: under 10 min on 2 cores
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
