algo: sac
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
n_envs: 8
total_timesteps: 200000
seed: 3
device: cpu
policy: MlpPolicy
hyperparams:
  learning_rate: 0.001
  buffer_size: 200000
  learning_starts: 5000
  batch_size: 256
  gamma: 0.98
  tau: 0.02
  train_freq: 1
  gradient_steps: 2
  policy_kwargs: dict(net_arch=[64, 64], activation_fn=nn.ReLU)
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
hyperparams_source: /tmp/ray/session_2026-12-22_10-57-57_788980_27019/artifacts/2026-12-22_09-19-02/nominal_offpolicy/working_dirs/ba403_00018_nominal-sac_sac_s3/hyperparams.yml[frictiongym/FrictionDamper-v0]
versions:
  frictiongym: 0.3.0.dev0
  stable_baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  numpy: 2.4.6
