# PPO hyperparameters of the frequency suite's generalists (one policy per actuator, trained over
# 14-280 Hz and evaluated over 20-200 Hz; the suite's train: section), rl-baselines3-zoo format
# (top-level keys are env ids).
# ppo_long_horizon.yml (gamma 0.995, gae_lambda 0.95) with a wider network, a longer horizon on
# the lightly damped ideal preset, and twice its frames:
# - net_arch [256, 256]: one policy acts in two regimes, a strongly modulated normal force away
#   from resonance (about 2x the best constant) and a nearly constant one at resonance, and must
#   switch between them on the frequency entry. With [64, 64] the paper preset's generalist
#   stayed below the best constant at 20 Hz (0.88x, below its resonance of 28.2 Hz;
#   benchmarks/results/generalist_net64.json) although a specialist of that net learns more
#   than the best constant there (benchmarks/results/specialists.json).
# - gamma 0.998 on the ideal preset (a 500-step, 0.25 s horizon at 2 kHz): at its resonance
#   (44.1 Hz, 2m/c = 64 ms, Table 1) a lower normal force pays only once the mode has rung up,
#   and gamma 0.995 discounts that (benchmarks/results/specialists.json: a specialist there
#   reaches 0.91x the best constant with 0.995, 0.97x with 0.998 and 1.005x with 0.999; 0.999
#   did worse on the generalist in the one run tried). The calibrated paper
#   preset is damped about 3x more (2m/c = 23 ms: c = 49.1 N s/m, 0.556 kg) and keeps 0.995.
# - n_timesteps 4M, twice ppo_long_horizon.yml's.
# About 10.5k frames/s on 2 cores (26.5k with [64, 64]): 6.5 minutes per generalist
# (benchmarks/results/generalist.json, generalist_net64.json).
frictiongym/FrictionDamper-v0: &ppo-generalist
  n_envs: 32
  n_timesteps: !!float 4e6
  policy: MlpPolicy
  normalize: "dict(norm_obs=True, norm_reward=True)"
  n_steps: 256
  batch_size: 1024
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: !!float 1e-3
  n_epochs: 5
  ent_coef: 0.0
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=[256, 256], activation_fn=nn.ReLU)"

frictiongym/FrictionDamperIdeal-v0: &ppo-generalist-ideal
  <<: *ppo-generalist
  gamma: 0.998

frictiongym/FrictionDamperRandom-v0:
  <<: *ppo-generalist-ideal
