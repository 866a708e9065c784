algo: es
env_id: beam_env/MovableSupportVibration-v0
seed: 0
n_envs: 1000
n_timesteps: 28224000
device: cpu
config_file: /work/scratch/sup/es_b.yml
eval_freq: 1411200
eval_episodes: 10
save_freq: 2822400
compare_episodes: 10
seeds:
  training_first_resets:
  - 1000000
  - 1000999
  training_later_episodes: each env continues its own generator (autoreset without
    a seed)
  evaluation:
  - 10000
  - 10009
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
  n_envs: 1000
versions:
  python: 3.11.7
  beam_env: 0.1.0
  stable_baselines3: 2.9.2
  gymnasium: 1.4.0
  torch: 2.13.0+cpu
  numpy: 2.4.6
command: python train.py --algo es --env beam_env/MovableSupportVibration-v0 --config
  /work/scratch/sup/es_b.yml --seed 0 --no-progress --out /work/scratch/sup/es_b
created: '2026-12-17T12:48:11'
