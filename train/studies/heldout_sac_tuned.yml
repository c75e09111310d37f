# frictiongym study: the benchmark's SAC nominal specialists (seeds 0-4, 200k frames, evaluated as
# the benchmark evaluates) with the tuning study's best trial (tune_sac.yml) in place of the
# packaged settings; the tuned side of benchmarks/tuned_vs_default.py (written by python benchmarks/tuned_vs_default.py tune /work/sweeps/tune_sac --write-study train/studies/heldout_sac_tuned.yml).
# Its resolved hyperparameters, the same on both scenarios:
#   n_envs: 8
#   policy: MlpPolicy
#   normalize: dict(norm_obs=True, norm_reward=True)
#   learning_rate: 0.0004087935070011506
#   buffer_size: 200000
#   learning_starts: 5000
#   batch_size: 256
#   gamma: 0.98
#   tau: 0.02
#   train_freq: 1
#   gradient_steps: 4
#   policy_kwargs: dict(net_arch=[256, 256], activation_fn=nn.ReLU)
#   ent_coef: 0.001
#
#   nice -n 10 frictiongym sweep train/studies/heldout_sac_tuned.yml --workers 1
scenarios:
- frictiongym/FrictionDamperIdeal-v0
- frictiongym/FrictionDamper-v0
seeds:
- 0
- 1
- 2
- 3
- 4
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
name: heldout_sac_tuned
algos:
- sac
timesteps: 200000
eval_freq: 10000
hyperparams:
  frictiongym/FrictionDamperIdeal-v0:
    n_envs: 8
    policy: MlpPolicy
    normalize: dict(norm_obs=True, norm_reward=True)
    learning_rate: 0.0004087935070011506
    buffer_size: 200000
    learning_starts: 5000
    batch_size: 256
    gamma: 0.98
    tau: 0.02
    train_freq: 1
    gradient_steps: 4
    policy_kwargs: dict(net_arch=[256, 256], activation_fn=nn.ReLU)
    ent_coef: 0.001
  frictiongym/FrictionDamper-v0:
    n_envs: 8
    policy: MlpPolicy
    normalize: dict(norm_obs=True, norm_reward=True)
    learning_rate: 0.0004087935070011506
    buffer_size: 200000
    learning_starts: 5000
    batch_size: 256
    gamma: 0.98
    tau: 0.02
    train_freq: 1
    gradient_steps: 4
    policy_kwargs: dict(net_arch=[256, 256], activation_fn=nn.ReLU)
    ent_coef: 0.001
