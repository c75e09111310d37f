algo: ppo_lstm
scenario:
  preset: paper
  params: {}
  control_rate: 2000.0
  episode_duration: 0.25
  reward_normalization: none
  full_state: false
  obs_noise: 0.0
  start: rest
  randomize: false
  env_id: frictiongym/FrictionDamper-v0
n_envs: 32
total_timesteps: 500000
seed: 3
device: cpu
policy: MlpLstmPolicy
hyperparams:
  n_steps: 256
  batch_size: 1024
  gamma: 0.98
  gae_lambda: 0.9
  learning_rate: 0.001
  n_epochs: 5
  ent_coef: 0.0
  clip_range: 0.2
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
hyperparams_source: /tmp/ray/session_2026-12-22_12-19-36_900846_9685/artifacts/2026-12-22_12-19-39/benchmark_part2/working_dirs/f5ac8_00016_nominal-lstm_ppo_lstm_s3/hyperparams.yml[frictiongym/FrictionDamper-v0]
versions:
  frictiongym: 0.3.0.dev0
  stable_baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  numpy: 2.4.6
