algo: ppo_lstm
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
seed: 0
device: cpu
policy: MlpLstmPolicy
hyperparams:
  batch_size: 1024
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.9
  gamma: 0.98
  learning_rate: 0.001
  n_epochs: 5
  n_steps: 256
  policy_kwargs: dict(net_arch=[64, 64], activation_fn=nn.ReLU, lstm_hidden_size=64)
normalize:
  norm_obs: true
  norm_reward: true
  gamma: 0.98
frame_stack: 1
eval_freq: 50000
eval_episodes: 8
eval_seed: 10000
checkpoint_freq: 50000
torch_threads: 1
numba_threads: 1
hyperparams_source: /tmp/ray/session_2026-12-22_12-19-36_900846_9685/artifacts/2026-12-22_12-19-39/benchmark_part2/working_dirs/f5ac8_00034_frequency-lstm_ppo_lstm_s0/hyperparams.yml[frictiongym/FrictionDamperIdeal-v0]
versions:
  frictiongym: 0.3.0.dev0
  stable_baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  numpy: 2.4.6
