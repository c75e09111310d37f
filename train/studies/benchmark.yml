# frictiongym benchmark study: every algorithm, seeds 0-4, one command.
#
#   frictiongym sweep train/studies/benchmark.yml --dry-run   # the trial list and the estimate
#   frictiongym sweep train/studies/benchmark.yml             # run (or resume) on embedded Ray
#   frictiongym sweep benchmark                               # the same, the file shipped with the package
#
# Entries (what `frictiongym compare` / `compare --suite` train, through the same code):
#   nominal     PPO, RecurrentPPO, SAC, TD3 specialists on the two nominal scenarios (ideal
#               actuator and paper preset at 80 Hz), the packaged hyperparameter files;
#   frequency   PPO and RecurrentPPO generalists, one per actuator, trained on the frequency
#               suite's train: section (14-280 Hz) and evaluated on its 18 scenarios
#               (PPO with the suite's ppo_generalist.yml, RecurrentPPO with its packaged file);
#   broadband   PPO, RecurrentPPO, SAC, TD3 specialists, one per excitation family (train: each,
#               the suite's long-horizon files for PPO and RecurrentPPO, packaged SAC/TD3 files).
# 220 trials: 4 x 2 x 5 nominal, 2 x 2 x 5 frequency, 4 x 8 x 5 broadband.
#
# Frame budgets per trial, in rl-zoo3's manner (off-policy algorithms at far fewer frames), from
# the training rates of one trial on one core of the project's 2-core machine: SAC about 0.7k
# frames/s, TD3 1.3k, RecurrentPPO 2.4k, PPO 10-25k (the estimate takes 10k, the generalists'
# [256, 256] net):
#
#   algo      nominal  frequency  broadband  frames        core-hours (training)
#   ppo       500k     4M         1M         85.0M         2.36
#   ppo_lstm  500k     4M         500k       65.0M         7.52
#   sac       200k     -          100k        6.0M         2.38
#   td3       200k     -          100k        6.0M         1.28
#   total                                    162.0M        13.55
#
# plus the evaluations: 10 s per evaluated scenario and trial (200 specialists x 1 + 20
# generalists x 18 = 560, 1.56 core-hours; measured 4-6 s with a warm cache) and the references
# of the 28 scenarios, computed once each into the shared tuning cache (best constant, tuned
# classical laws, best known programme: 300 s each, 2.33 core-hours; measured 292 s for ideal
# 80 Hz and 140 s for the tones, cold cache, load 5 on 2 cores). Estimate (`--dry-run`, one
# trial per core, trials in this order): 17.4 core-hours, 8.7 h of wall time on 2 cores; the
# rest of the 12 h is the margin for a machine shared with other jobs (the rates above are an
# idle core's). It runs in parts: Ctrl-C (or a crash) and the same command resume it, every
# finished trial kept, an interrupted one resumed from its last checkpoint.
name: benchmark
seeds: [0, 1, 2, 3, 4]
entries:
  - name: nominal
    suite: nominal  # one specialist per scenario, packaged hyperparameters (as frictiongym compare)
    algos: [ppo, ppo_lstm, sac, td3]
    timesteps: {ppo: 500000, ppo_lstm: 500000, sac: 200000, td3: 200000}
  - name: frequency
    suite: frequency
    train: suite  # the suite's generalists (as frictiongym compare --suite frequency)
    algos: [ppo, ppo_lstm]
    timesteps: {ppo: 4000000, ppo_lstm: 4000000}
  - name: broadband
    suite: broadband
    train: suite  # the suite's specialists, one per family (as frictiongym compare --suite broadband)
    algos: [ppo, ppo_lstm, sac, td3]
    timesteps: {ppo: 1000000, ppo_lstm: 500000, sac: 100000, td3: 100000}
# held-out evaluations during training (the learning curves): about 40 per PPO generalist, 20 per
# off-policy run
eval_freq: {ppo: 100000, ppo_lstm: 50000, sac: 10000, td3: 10000}
eval_episodes: 8
evaluate:
  # the classical laws give the probability of improvement over the best of them
  agents: [best-constant, switching, clipped-optimal, clipped-optimal-lugre]
  seeds: [0, 1, 2]
  episodes: 2
  quick: false
  optimum: true  # the best known programme of each scenario: the "/ best known" ratios
  shared_cache: true  # the references of a scenario computed once per node, not once per trial
