# RecurrentPPO (sb3-contrib) hyperparameters with a long horizon, rl-baselines3-zoo format: the
# packaged ppo_lstm.yml settings with gamma 0.995 and gae_lambda 0.95, for the reasons given in
# ppo_long_horizon.yml (the broadband suite's RecurrentPPO specialists train with them).
frictiongym/FrictionDamperIdeal-v0: &ppo-lstm-long-horizon
  n_envs: 32
  n_timesteps: !!float 5e5
  policy: MlpLstmPolicy
  normalize: "dict(norm_obs=True, norm_reward=True)"
  n_steps: 256
  batch_size: 1024
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: !!float 1e-3
  n_epochs: 5
  ent_coef: 0.0
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.ReLU, lstm_hidden_size=64)"

frictiongym/FrictionDamper-v0:
  <<: *ppo-lstm-long-horizon

frictiongym/FrictionDamperRandom-v0:
  <<: *ppo-lstm-long-horizon
  n_timesteps: !!float 2e6
