algo: ppo
scenario:
  preset: ideal
  params: {}
  control_rate: 2000.0
  episode_duration: 0.5
  reward_normalization: viscous
  full_state: false
  obs_noise: 0.0
  start: rest
  randomize:
    frequency:
    - 14.0
    - 280.0
  obs_range: adaptive
  obs_frequency: true
  randomize_log: true
  randomize_resonance: 0.25
  env_id: frictiongym/FrictionDamperIdeal-v0
n_envs: 32
total_timesteps: 4000000
seed: 3
device: cpu
policy: MlpPolicy
hyperparams:
  batch_size: 1024
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.998
  learning_rate: 0.001
  n_epochs: 5
  n_steps: 256
  policy_kwargs: dict(net_arch=[256, 256], activation_fn=nn.ReLU)
normalize:
  norm_obs: true
  norm_reward: true
  gamma: 0.998
frame_stack: 1
eval_freq: 100000
eval_episodes: 8
eval_seed: 10000
checkpoint_freq: 100000
torch_threads: 1
numba_threads: 1
hyperparams_source: /tmp/ray/session_2026-12-22_12-19-36_900846_9685/artifacts/2026-12-22_12-19-39/benchmark_part2/working_dirs/f5ac8_00002_frequency-ppo_ppo_s3/hyperparams.yml[frictiongym/FrictionDamperIdeal-v0]
versions:
  frictiongym: 0.3.0.dev0
  stable_baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  numpy: 2.4.6
