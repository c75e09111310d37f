# frictiongym study: the benchmark's PPO nominal specialists (seeds 0-4, 500k frames, evaluated as
# frictiongym compare evaluates) with the tuning study's best trial (tune_ppo.yml) in place of the
# packaged settings; the tuned side of benchmarks/tuned_vs_default.py (written by python benchmarks/tuned_vs_default.py tune runs/sweeps/tune_ppo --write-study train/studies/heldout_ppo_tuned.yml).
# Its resolved hyperparameters, the same on both scenarios:
#   n_envs: 32
#   policy: MlpPolicy
#   normalize: dict(norm_obs=True, norm_reward=True)
#   n_steps: 64
#   batch_size: 1024
#   gamma: 0.99
#   gae_lambda: 0.8
#   learning_rate: 0.002639040312335373
#   n_epochs: 6
#   ent_coef: 0.0
#   clip_range: 0.3
#   policy_kwargs: dict(net_arch=[64, 64], activation_fn=nn.ReLU)
#
#   nice -n 10 frictiongym sweep train/studies/heldout_ppo_tuned.yml --workers 1
name: heldout_ppo_tuned
scenarios:
- frictiongym/FrictionDamperIdeal-v0
- frictiongym/FrictionDamper-v0
algos:
- ppo
seeds:
- 0
- 1
- 2
- 3
- 4
timesteps: 500000
eval_freq: 65536
eval_episodes: 8
evaluate:
  agents:
  - best-constant
  - switching
  - clipped-optimal
  - clipped-optimal-lugre
  seeds:
  - 0
  - 1
  - 2
  episodes: 2
  quick: false
  optimum: true
  shared_cache: true
hyperparams:
  frictiongym/FrictionDamperIdeal-v0:
    n_envs: 32
    policy: MlpPolicy
    normalize: dict(norm_obs=True, norm_reward=True)
    n_steps: 64
    batch_size: 1024
    gamma: 0.99
    gae_lambda: 0.8
    learning_rate: 0.002639040312335373
    n_epochs: 6
    ent_coef: 0.0
    clip_range: 0.3
    policy_kwargs: dict(net_arch=[64, 64], activation_fn=nn.ReLU)
  frictiongym/FrictionDamper-v0:
    n_envs: 32
    policy: MlpPolicy
    normalize: dict(norm_obs=True, norm_reward=True)
    n_steps: 64
    batch_size: 1024
    gamma: 0.99
    gae_lambda: 0.8
    learning_rate: 0.002639040312335373
    n_epochs: 6
    ent_coef: 0.0
    clip_range: 0.3
    policy_kwargs: dict(net_arch=[64, 64], activation_fn=nn.ReLU)
