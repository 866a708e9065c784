# Evolution strategies (agents/training/es.py), keyed by env id like the zoo files. Used by train.py
# (`python train.py --algo es`); rl_zoo3 has no ES. n_timesteps counts env steps: the run plays
# n_timesteps // ((population + 1) * episodes * episode steps) generations. The other keys are the
# fields of beam_agents.training.es.ESSettings; env_kwargs are the env's keywords (the observation options).
beam_env/SlidingMassVibration-v0:
  # The modal state (a modal observer), the tip vibration (tip sensor less the calibrated static
  # deflection) and a 0.4 s preview of the arm's planned angular acceleration, every 10 ms (the
  # robot's motion controller knows its plan), with the payload. The MLP is first taught by
  # oracle-lqr (agents/references/lqr.py) with DAgger (agents/training/imitation.py): 6 rounds of 256 episodes;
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
  # The support tier. The MLP is first taught by oracle-rollout (agents/references/rollout.py: the best of three
  # first moves, each followed by parking the support at its high bound, 0.5 l, 40 steps simulated) with DAgger:
  # 6 rounds of 128 episodes, a 256-unit student. The student alone loses to best-fixed; 60 ES
  # generations then fine-tune it on the tier's own score. Observed: the modal state (a modal observer), the tip vibration, a 0.4 s
  # preview of the arm's planned motion every 10 ms, the payload. Its command is at most two steps
  # of full-speed travel from where the support is (relative = 2 x 0.005 m / 0.4 m). ES from random
  # weights (benchmarks/results/tier_agents/es/es-support.yml) only found the high-bound constant.
  env_kwargs:
    observe_modes: true
    observe_vibration: true
    preview: 40
    preview_stride: 2
  n_timesteps: 28224000   # 60 generations of 49 x 32 episodes of 300 steps
  population: 48
  episodes: 32
  sigma: 0.02
  learning_rate: 0.003
  hidden: 256
  relative: 0.05
  pool: 1000
  constants: 21
  eval_every: 5
  workers: 1   # the DAgger student depends on how its rollouts are split over processes
  fitness: episode-ranks
  imitate: oracle-rollout
  imitate_rounds: 6
  imitate_episodes: 128
  imitate_epochs: 15

beam_env/SlidingMassVibration-v1:
  # The -v1 tier: the policy sees only the instruments (one step late), the robot's plan and the
  # nominal payload, with history=8: the readings of the 8 steps before and the last 8 commands.
  # The teacher is oracle-lqr with the drive's acceleration in its model (rho_change 0.01,
  # agents/references/lqr.py), parked mid-beam. Not a winning recipe (yet): see
  # benchmarks/results/tier_agents_v1/README.md for what this run and the alternatives measured.
  env_kwargs:
    history: 8
  n_timesteps: 9408000   # 20 generations of 49 x 32 episodes of 300 steps (60 peaked at 15)
  population: 48
  episodes: 32
  sigma: 0.02
  learning_rate: 0.003
  hidden: 128
  relative: 0.022222222222222223
  pool: 500
  constants: 21
  eval_every: 5
  workers: 2
  fitness: episode-ranks
  imitate: oracle-lqr
  imitate_rounds: 4
  imitate_episodes: 192
  imitate_epochs: 15

beam_env/MovableSupportVibration-v1:
  # The support's -v1 tier, observed as the block's -v1 entry (the instruments one step late, the
  # robot's plan, the nominal payload, history=8). No teacher beats best-fixed here: oracle-rollout
  # parked at the high bound, the support's -v0 teacher, loses by 92 % on -v1 (the drive cannot
  # dither the support; benchmarks/results/tier_agents_v1/README.md). So the search starts from
  # random weights, with the -v0 support's command range (relative 0.05) and the block's -v1 budget
  # (20 generations). What it measured: benchmarks/results/tier_agents_v1/README.md.
  env_kwargs:
    history: 8
  n_timesteps: 9408000   # 20 generations of 49 x 32 episodes of 300 steps
  population: 48
  episodes: 32
  sigma: 0.02
  learning_rate: 0.003
  hidden: 128
  relative: 0.05
  pool: 500
  constants: 21
  eval_every: 5
  workers: 2
  fitness: episode-ranks

