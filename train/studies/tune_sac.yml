# frictiongym tuning study: SAC on the ideal preset at 80 Hz.
#
#   frictiongym sweep train/studies/tune_sac.yml --dry-run
#   nice -n 10 frictiongym sweep train/studies/tune_sac.yml --workers 1
#   python benchmarks/tuned_vs_default.py tune runs/sweeps/tune_sac
#
# As tune_ppo.yml: Optuna's TPE sampler through Ray Tune (seeded), ASHA early stopping on the
# held-out score (first cut after 20k frames), from the packaged sac.yml entry of
# frictiongym/FrictionDamperIdeal-v0 (n_envs 8, buffer 200k, normalization kept) with the sampled
# values in place of its own. Objective: the held-out mean dissipated power of the last
# evaluation (8 episodes, every 10k frames), maximized; over the ideal 80 Hz best known
# programme (39.57 W, benchmarks/results/best_known.json; not certified) it is "P_dis / best
# known". Training seed 100 (not the benchmark's 0-4, the held-out seeds of the comparison).
#
# Budget: 50k frames per trial, 30 trials (the packaged settings reach about 2x the best
# constant after 40k frames, sac.yml's header); SAC trains about 0.7k frames/s on an idle
# core, so the study is at most 1.5M frames. Ranges around the packaged values:
#   learning_rate  loguniform [1e-4, 3e-3]         (packaged 1e-3)
#   gamma          choice 0.95, 0.98, 0.99         (0.98)
#   batch_size     choice 128, 256, 512            (256)
#   learning_starts choice 1000, 5000, 10000       (5000)
#   gradient_steps choice 1, 2, 4                  (2, per 8-frame step of the 8 envs)
#   policy_kwargs  choice [64, 64], [128, 128], [256, 256] with ReLU  ([64, 64])
#   ent_coef       choice auto, auto_0.1, 0.01, 0.001   (auto: SB3 default, initial value 1;
#                  fixed small values because the packaged SAC never drives the force within
#                  1 % of its bounds, where TD3 and the best known programme spend over 90 % of
#                  the steady steps: benchmarks/action_saturation.py, results/action_saturation.json)
name: tune_sac
scenarios: [frictiongym/FrictionDamperIdeal-v0]
algos: [sac]
seeds: [100]
timesteps: 50000
eval_freq: 10000
eval_episodes: 8
search:
  num_samples: 30
  scheduler: asha
  grace_period: 20000
  seed: 0
  space:
    learning_rate: {loguniform: [0.0001, 0.003]}
    gamma: {choice: [0.95, 0.98, 0.99]}
    batch_size: {choice: [128, 256, 512]}
    learning_starts: {choice: [1000, 5000, 10000]}
    gradient_steps: {choice: [1, 2, 4]}
    policy_kwargs:
      choice:
        - "dict(net_arch=[64, 64], activation_fn=nn.ReLU)"
        - "dict(net_arch=[128, 128], activation_fn=nn.ReLU)"
        - "dict(net_arch=[256, 256], activation_fn=nn.ReLU)"
    ent_coef: {choice: ["auto", "auto_0.1", 0.01, 0.001]}
