# frictiongym study: the benchmark study's nominal entry for the off-policy algorithms only
# (TD3, then SAC), seeds 0-4: the rows of benchmarks/results/benchmark_table.md that
# `frictiongym compare` (PPO only) cannot train.
#
#   frictiongym sweep train/studies/nominal_offpolicy.yml --dry-run
#   nice -n 10 frictiongym sweep train/studies/nominal_offpolicy.yml --workers 1
#   python benchmarks/benchmark_table.py <PPO compare folders> runs/sweeps/nominal_offpolicy
#
# The same trials as benchmark.yml's nominal entry (suite nominal, one specialist per scenario,
# the packaged sac.yml / td3.yml, 200k frames each), the same held-out evaluations during
# training and the same evaluation afterwards (best constant, classical laws, best known
# programme, shared reference cache): a trial here trains and scores what the benchmark study's
# trial of the same (algo, seed, scenario) does. Two entries so that Tune runs every TD3 trial
# (ideal preset seeds 0-4, then the paper preset) before the first SAC one; benchmark_table.py
# groups them by suite (nominal) and algorithm, as it groups the benchmark study's.
# 20 trials: 4M frames, about 1.4 core-hours of training on an idle core (TD3 1.3k, SAC 0.7k
# frames/s; `--dry-run` gives the estimate with the evaluations).
name: nominal_offpolicy
seeds: [0, 1, 2, 3, 4]
entries:
  - name: nominal-td3
    suite: nominal
    algos: [td3]
    timesteps: {td3: 200000}
  - name: nominal-sac
    suite: nominal
    algos: [sac]
    timesteps: {sac: 200000}
eval_freq: {sac: 10000, td3: 10000}
eval_episodes: 8
evaluate:
  agents: [best-constant, switching, clipped-optimal, clipped-optimal-lugre]
  seeds: [0, 1, 2]
  episodes: 2
  quick: false
  optimum: true
  shared_cache: true
