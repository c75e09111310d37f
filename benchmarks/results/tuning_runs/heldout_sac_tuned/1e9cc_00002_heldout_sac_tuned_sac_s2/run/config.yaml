algo: sac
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
  env_id: frictiongym/FrictionDamperIdeal-v0
n_envs: 8
total_timesteps: 200000
seed: 2
device: cpu
policy: MlpPolicy
hyperparams:
  batch_size: 256
  buffer_size: 200000
  ent_coef: 0.001
  gamma: 0.98
  gradient_steps: 4
  learning_rate: 0.0004087935070011506
  learning_starts: 5000
  policy_kwargs: dict(net_arch=[256, 256], activation_fn=nn.ReLU)
  tau: 0.02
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
hyperparams_source: /tmp/ray/session_2026-12-22_15-34-01_050440_3231/artifacts/2026-12-22_15-34-04/heldout_sac_tuned/working_dirs/1e9cc_00002_heldout_sac_tuned_sac_s2/hyperparams.yml[frictiongym/FrictionDamperIdeal-v0]
versions:
  frictiongym: 0.3.0.dev0
  stable_baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  numpy: 2.4.6
