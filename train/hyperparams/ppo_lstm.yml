# RecurrentPPO (sb3-contrib) hyperparameters for the frictiongym envs, rl-baselines3-zoo format
# (the zoo's algorithm name for RecurrentPPO is ppo_lstm): top-level keys are env ids. Also usable
# as python -m rl_zoo3.train --algo ppo_lstm --env <id> --gym-packages frictiongym --conf-file <this file>.
#
# Starting point: the tuned PPO settings of ppo.yml (same rollout size, discount, learning rate,
# network and ReLU), plus an LSTM of 64 units shared by actor and critic (sb3-contrib's default
# enable_critic_lstm). Untuned beyond that: a memory is for excitations whose frequency or
# spectrum the policy must infer, so compare it with PPO on those scenarios.
frictiongym/FrictionDamperIdeal-v0: &ppo-lstm-default
  n_envs: 32
  n_timesteps: !!float 5e5
  policy: MlpLstmPolicy
  normalize: "dict(norm_obs=True, norm_reward=True)"
  n_steps: 256
  batch_size: 1024
  gamma: 0.98
  gae_lambda: 0.9
  learning_rate: !!float 1e-3
  n_epochs: 5
  ent_coef: 0.0
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.ReLU, lstm_hidden_size=64)"

frictiongym/FrictionDamper-v0:
  <<: *ppo-lstm-default

frictiongym/FrictionDamperRandom-v0:
  <<: *ppo-lstm-default
  n_timesteps: !!float 2e6
