# frictiongym study: the third part of the benchmark study (train/studies/benchmark.yml): every
# trial that neither the committed archive (benchmarks/results/benchmark_runs/) nor
# benchmark_part2.yml holds, in the order of their value to the table:
#
#   frictiongym sweep train/studies/benchmark_part3.yml --dry-run
#   frictiongym sweep train/studies/benchmark_part3.yml --storage runs/sweeps
#   python benchmarks/benchmark_table.py benchmarks/results/benchmark_runs runs/sweeps/benchmark_part3
#
# Entries, each the same trials as benchmark.yml's entry of the same suite and algorithm (the
# same frame budgets, hyperparameter files, held-out evaluations and final evaluation), with
# only the seeds not yet archived or in part 2:
#   broadband-ppo, broadband-lstm   the PPO and RecurrentPPO specialists of the broadband suite
#                   (one per excitation family), seeds 0-4 (the archive's broadband PPO and
#                   RecurrentPPO runs are frictiongym compare's at 200k frames, not the study's
#                   1M and 500k);
#   broadband-td3, broadband-sac    its TD3 and SAC specialists, seeds 1-4 (seed 0 is part 2's);
#   frequency-lstm  the RecurrentPPO generalists (both actuators), seeds 1-4 (seed 0 is part 2's).
# On the project's 2-core machine the broadband trials of one seed take about 2 h of core time
# (TD3 18 min and SAC 23 min, part 2's seed 0; PPO about 15 min at 1M frames and RecurrentPPO
# about 1 h at 500k, from the 200k-frame runs of the archive); a RecurrentPPO generalist
# about 30-50 min.
name: benchmark_part3
seeds: [1, 2, 3, 4]
entries:
  - name: broadband-ppo
    suite: broadband
    train: suite
    algos: [ppo]
    seeds: [0, 1, 2, 3, 4]
    timesteps: {ppo: 1000000}
  - name: broadband-td3
    suite: broadband
    train: suite
    algos: [td3]
    timesteps: {td3: 100000}
  - name: broadband-sac
    suite: broadband
    train: suite
    algos: [sac]
    timesteps: {sac: 100000}
  - name: broadband-lstm
    suite: broadband
    train: suite
    algos: [ppo_lstm]
    seeds: [0, 1, 2, 3, 4]
    timesteps: {ppo_lstm: 500000}
  - name: frequency-lstm
    suite: frequency
    train: suite
    algos: [ppo_lstm]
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
