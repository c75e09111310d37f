# frictiongym tuning study: PPO on the ideal preset at 80 Hz.
#
#   frictiongym sweep train/studies/tune_ppo.yml --dry-run       # the plan and the estimate
#   nice -n 10 frictiongym sweep train/studies/tune_ppo.yml --workers 1
#
# Search: Optuna's TPE sampler (Ray Tune's OptunaSearch, seeded) over the space below, 32 trials,
# each from the packaged ppo.yml entry of frictiongym/FrictionDamperIdeal-v0 with the sampled
# values in place of its own (n_envs 32, ReLU, the observation and reward normalization stay).
# Early stopping: ASHA (reduction factor 2) on the held-out score, first cut after 50k frames.
#
# Objective: the held-out mean score (dissipated power less any drop of stored energy) of the
# trial's last evaluation (8 episodes, the held-out evaluation seed, every 25k frames), maximized; over the ideal 80 Hz best known
# programme (39.57 W, benchmarks/results/best_known.json; best known, not certified) it is the
# ratio "score / best known", the same ranking. Tuned on training seed 100 only: seeds 0-4 (the
# benchmark's, on which benchmarks/tuned_vs_default.py compares tuned and default) are not seen here.
#
# Budget: 150k frames per trial (the default reaches 2.0x the best constant near 65k-130k
# frames, ppo.yml's header): the search ranks how fast a setting learns, which the held-out
# comparison at 500k frames then checks. Ranges around the packaged values:
#   learning_rate  loguniform [1e-4, 3e-3]          (packaged 1e-3)
#   gamma          choice 0.95, 0.98, 0.99, 0.995    (0.98)
#   gae_lambda     choice 0.8, 0.9, 0.95, 0.98       (0.9)
#   n_steps        choice 64, 128, 256, 512          (256; rollout n_steps x 32 envs)
#   batch_size     choice 256, 512, 1024, 2048       (1024; <= the smallest rollout, 2048)
#   n_epochs       int [3, 10]                       (5)
#   clip_range     choice 0.1, 0.2, 0.3              (0.2)
#   ent_coef       choice 0.0, 1e-4, 1e-3            (0.0)
#   policy_kwargs  choice [64, 64], [128, 128], [64, 64, 64] with ReLU  ([64, 64])
name: tune_ppo
scenarios: [frictiongym/FrictionDamperIdeal-v0]
algos: [ppo]
seeds: [100]
timesteps: 150000
eval_freq: 25000
eval_episodes: 8
search:
  num_samples: 32
  scheduler: asha
  grace_period: 50000
  seed: 0
  space:
    learning_rate: {loguniform: [0.0001, 0.003]}
    gamma: {choice: [0.95, 0.98, 0.99, 0.995]}
    gae_lambda: {choice: [0.8, 0.9, 0.95, 0.98]}
    n_steps: {choice: [64, 128, 256, 512]}
    batch_size: {choice: [256, 512, 1024, 2048]}
    n_epochs: {int: [3, 10]}
    clip_range: {choice: [0.1, 0.2, 0.3]}
    ent_coef: {choice: [0.0, 0.0001, 0.001]}
    policy_kwargs:
      choice:
        - "dict(net_arch=[64, 64], activation_fn=nn.ReLU)"
        - "dict(net_arch=[128, 128], activation_fn=nn.ReLU)"
        - "dict(net_arch=[64, 64, 64], activation_fn=nn.ReLU)"
