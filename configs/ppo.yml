# PPO hyperparameters, rl-baselines3-zoo layout (top-level keys are env ids). Used by train.py
# (`python train.py --algo ppo`) and by the zoo (`python -m rl_zoo3.train --algo ppo -conf configs/ppo.yml`).
# Only keys the zoo understands: n_timesteps, n_envs, policy, normalize, policy_kwargs, env_wrapper
# (and env_kwargs); the rest go to stable_baselines3.PPO. These values produced the shipped agents (agents/pretrained/).
beam_env/SlidingMassBeam-v0:
  # the agent decides every 10 steps (50 ms): ActionRepeat holds each action for 10 env steps and sums
  # their rewards, so n_timesteps, n_steps and gamma are per decision (2M env steps; 0.995 per env step)
  env_wrapper:
    - beam_env.envs.wrappers.ActionRepeat:
        repeat: 10
  n_timesteps: 200000
  policy: MlpPolicy
  n_envs: 8
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.951
  gae_lambda: 0.95
  learning_rate: 0.0005
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  normalize: "dict(norm_obs=True, norm_reward=True)"
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=0.0, ortho_init=False)"

beam_env/MovableSupportBeam-v0:
  n_timesteps: 800000
  policy: MlpPolicy
  n_envs: 8
  n_steps: 1024
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.001
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  normalize: "dict(norm_obs=True, norm_reward=True)"
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=0.0, ortho_init=False)"

beam_env/SlidingMassVibration-v0:
  # The vibration tier (`python train.py --algo ppo --env ...`; without --algo the tier trains ES,
  # configs/es.yml). Not an rl_zoo3 entry: the policy and the start are train.py's own
  # (agents/training/warm_start.py). The actor is the ES policy's MLP (agents/learned/sb3_gated.py), first
  # taught by oracle-lqr with DAgger (8 rounds of 256 episodes, as the shipped es agent was), then
  # PPO: 200 critic-only gradient steps, then small steps (lr 1e-5, clip 0.1). PPO from random
  # weights never beat best-fixed here; from the student it keeps the student's gain and adds none
  # (benchmarks/results/tier_agents/README.md, section PPO and SAC from the DAgger student).
  # Observed, as for es: the modal state (a modal observer), the tip vibration, a 0.4 s preview of
  # the arm's planned motion every 10 ms, the payload. One decision per 5 ms step.
  env_kwargs:
    observe_modes: true
    observe_vibration: true
    preview: 40
    preview_stride: 2
  policy: GatedMlpPolicy
  imitate: oracle-lqr
  imitate_rounds: 8
  imitate_episodes: 256
  imitate_epochs: 15
  n_timesteps: 600000
  n_envs: 16
  n_steps: 256
  batch_size: 1024
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.00001
  clip_range: 0.1
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  # the actor normalizes with the student's fixed statistics: VecNormalize scales the rewards only
  normalize: "dict(norm_obs=False, norm_reward=True)"
  policy_kwargs: "dict(hidden=256, relative=0.022222222222222223, vf_arch=[64, 64], log_std_init=-5.5, actor_warmup=200)"

beam_env/MovableSupportVibration-v0:
  # The support tier, as SlidingMassVibration-v0's entry (critic-only start, small steps) but started
  # from the shipped es agent of the support (taught by oracle-rollout with DAgger, then ES), with its
  # observation: the modal state, the tip vibration, a 0.4 s preview every 10 ms, the payload.
  # Shipped (benchmarks/results/tier_agents/README.md, section The support).
  env_kwargs:
    observe_modes: true
    observe_vibration: true
    preview: 40
    preview_stride: 2
  policy: GatedMlpPolicy
  init: agents/pretrained/es-MovableSupportVibration-v0.json
  n_timesteps: 600000
  n_envs: 16
  n_steps: 256
  batch_size: 1024
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.00001
  clip_range: 0.1
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  normalize: "dict(norm_obs=False, norm_reward=True)"
  policy_kwargs: "dict(vf_arch=[64, 64], log_std_init=-5.5, actor_warmup=200)"
