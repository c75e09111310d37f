# frictiongym study: a part of the benchmark study (train/studies/benchmark.yml), the trials it
# runs that the committed archive (benchmarks/results/benchmark_runs/) did not yet hold, in the
# order of their value to the table:
#
#   frictiongym sweep train/studies/benchmark_part2.yml --dry-run
#   frictiongym sweep train/studies/benchmark_part2.yml --storage runs/sweeps
#   python benchmarks/benchmark_table.py benchmarks/results/benchmark_runs runs/sweeps/benchmark_part2
#
# Entries, each the same trials as benchmark.yml's entry of the same suite and algorithm (the
# same frame budgets, hyperparameter files, held-out evaluations and final evaluation), with
# only the seeds not yet archived:
#   frequency-ppo   the PPO generalists (both actuators) of seeds 0, 2, 3, 4 (seed 1 is archived);
#   nominal-lstm    RecurrentPPO specialists on the nominal pair, seeds 0-4;
#   broadband-td3, broadband-sac   the off-policy specialists of the broadband suite, seed 0;
#   frequency-lstm  the RecurrentPPO generalists, seed 0.
# benchmark_table.py groups trials by suite and algorithm, so these rows join the archive's.
name: benchmark_part2
seeds: [0, 1, 2, 3, 4]
entries:
  - name: frequency-ppo
    suite: frequency
    train: suite
    algos: [ppo]
    seeds: [0, 2, 3, 4]
    timesteps: {ppo: 4000000}
  - name: nominal-lstm
    suite: nominal
    algos: [ppo_lstm]
    timesteps: {ppo_lstm: 500000}
  - name: broadband-td3
    suite: broadband
    train: suite
    algos: [td3]
    seeds: [0]
    timesteps: {td3: 100000}
  - name: broadband-sac
    suite: broadband
    train: suite
    algos: [sac]
    seeds: [0]
    timesteps: {sac: 100000}
  - name: frequency-lstm
    suite: frequency
    train: suite
    algos: [ppo_lstm]
    seeds: [0]
    timesteps: {ppo_lstm: 4000000}
eval_freq: {ppo: 100000, ppo_lstm: 50000, sac: 10000, td3: 10000}
eval_episodes: 8
evaluate:
  agents: [best-constant, switching, clipped-optimal, clipped-optimal-lugre]
  seeds: [0, 1, 2]
  episodes: 2
  quick: false
  optimum: true
  shared_cache: true
