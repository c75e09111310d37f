# TD3 hyperparameters for the frictiongym envs, rl-baselines3-zoo format
# (python -m rl_zoo3.train --algo td3 --env frictiongym/FrictionDamperIdeal-v0 --gym-packages frictiongym
#  --conf-file this-file.yml). Starting values, not tuned as far as PPO (see README).
# Measured (ideal preset, 80 Hz, seed 0, held-out power / best constant 18.3 W): 2.03x after 40k frames (30 s of training on 2 cores)
# (one hand-run training; no result file holds it)
frictiongym/FrictionDamperIdeal-v0: &td3-default
  n_envs: 8
  n_timesteps: !!float 1e5
  policy: MlpPolicy
  normalize: "dict(norm_obs=True, norm_reward=True)"
  noise_type: normal
  noise_std: 0.2
  learning_rate: !!float 1e-3
  buffer_size: 200000
  learning_starts: 5000
  batch_size: 256
  gamma: 0.98
  train_freq: 1
  gradient_steps: 2
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.ReLU)"

frictiongym/FrictionDamper-v0:
  <<: *td3-default

frictiongym/FrictionDamperRandom-v0:
  <<: *td3-default
  n_timesteps: !!float 3e5
