algo: es
env_id: beam_env/SlidingMassVibration-v0
seed: 0
n_envs: 1000
n_timesteps: 14112000
device: cpu
config_file: /work/scratch/cfg/dag.yml
eval_freq: 705600
eval_episodes: 20
save_freq: 1411200
compare_episodes: 10
seeds:
  training_first_resets:
  - 1000000
  - 1000999
  training_later_episodes: each env continues its own generator (autoreset without
    a seed)
  evaluation:
  - 10000
  - 10019
  validation:
  - 20000
  - 20009
  reserved_for_reported_results:
  - 0
  - 9999
hyperparams:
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
  n_envs: 1000
versions:
  python: 3.11.7
  beam_env: 0.1.0
  stable_baselines3: 2.9.2
  gymnasium: 1.4.0
  torch: 2.13.0+cpu
  numpy: 2.4.6
command: python train.py --algo es --env beam_env/SlidingMassVibration-v0 --config
  /work/scratch/cfg/dag.yml --seed 0 --eval-episodes 20 --out runs/dag-s0 --no-progress
created: '2026-12-17T08:07:13'
