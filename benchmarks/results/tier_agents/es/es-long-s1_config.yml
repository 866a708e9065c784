algo: es
env_id: beam_env/SlidingMassVibration-v0
seed: 1
n_envs: 512
n_timesteps: 188160000
device: cpu
config_file: benchmarks/results/tier_agents/es/es-long.yml
eval_freq: 9408000
eval_episodes: 20
save_freq: 18816000
compare_episodes: 10
seeds:
  training_first_resets:
  - 1001000
  - 1001511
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
  n_envs: 512
versions:
  python: 3.11.7
  beam_env: 0.1.0
  stable_baselines3: 2.9.2
  gymnasium: 1.4.0
  torch: 2.13.0+cpu
  numpy: 2.4.6
command: python train.py --algo es --env beam_env/SlidingMassVibration-v0 --config
  benchmarks/results/tier_agents/es/es-long.yml --seed 1 --eval-episodes 20 --out
  runs/es-tier-long-s1 --no-progress
created: '2026-12-17T05:49:16'
