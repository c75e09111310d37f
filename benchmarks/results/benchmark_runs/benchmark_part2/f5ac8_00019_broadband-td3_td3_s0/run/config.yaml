algo: td3
scenario:
  preset: ideal
  params: {}
  control_rate: 2000.0
  episode_duration: 0.25
  reward_normalization: none
  full_state: false
  obs_noise: 0.0
  start: rest
  randomize: false
  excitation:
    kind: band
    centre: 45.0
    bandwidth: 20.0
    rms: 40.0
  env_id: frictiongym/FrictionDamperIdeal-v0
  name: band-45Hz-20Hz-40N
n_envs: 8
total_timesteps: 100000
seed: 0
device: cpu
policy: MlpPolicy
hyperparams:
  batch_size: 256
  buffer_size: 200000
  gamma: 0.98
  gradient_steps: 2
  learning_rate: 0.001
  learning_starts: 5000
  noise_std: 0.2
  noise_type: normal
  policy_kwargs: dict(net_arch=[64, 64], activation_fn=nn.ReLU)
  train_freq: 1
normalize:
  norm_obs: true
  norm_reward: true
  gamma: 0.98
frame_stack: 1
eval_freq: 10000
eval_episodes: 8
eval_seed: 10000
checkpoint_freq: 10000
torch_threads: 1
numba_threads: 1
hyperparams_source: /tmp/ray/session_2026-12-22_12-19-36_900846_9685/artifacts/2026-12-22_12-19-39/benchmark_part2/working_dirs/f5ac8_00019_broadband-td3_td3_s0/hyperparams.yml[frictiongym/FrictionDamperIdeal-v0]
versions:
  frictiongym: 0.3.0.dev0
  stable_baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  numpy: 2.4.6
