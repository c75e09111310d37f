# PPO hyperparameters with a long horizon, rl-baselines3-zoo format (top-level keys are env ids):
# the broadband suite's specialists (one per excitation family) train with them (the suite's
# hyperparams key); the frequency suite's generalists use ppo_generalist.yml, these settings with
# a wider net and, on the ideal preset, a longer horizon still. The packaged ppo.yml settings with
# a longer horizon: near resonance the response rings up over about 0.15 s (ideal preset,
# 44.1 Hz, damping ratio 0.056 without friction: time constant 1/(zeta omega_n) = 64 ms), while
# gamma 0.98 at the 2 kHz control rate looks 1/(1 - gamma) = 50 steps (25 ms) ahead. gamma 0.995
# (200 steps, 0.1 s) and gae_lambda 0.95 give the advantage estimate more of the ring-up time;
# benchmarks/results/specialists.json measures 0.995 against 0.998 and 0.999 at resonance.
frictiongym/FrictionDamperIdeal-v0: &ppo-long-horizon
  n_envs: 32
  n_timesteps: !!float 2e6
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
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.ReLU)"

frictiongym/FrictionDamper-v0:
  <<: *ppo-long-horizon

frictiongym/FrictionDamperRandom-v0:
  <<: *ppo-long-horizon
