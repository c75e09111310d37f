# frictiongym suite: one scenario per excitation family beyond the single tone.
# Ideal preset (force command 0-200 N), whose undamped resonance is sqrt(k/m)/(2 pi) = 44.1 Hz:
# every family puts its power near it. The realization is drawn per episode from the episode
# seed (see frictiongym.envs.excitation); rewards are in W (reward_normalization "analytic"
# exists for the single tone only). The record is synthetic (eval/data/README.md).
# `frictiongym compare --suite broadband` trains one specialist per family (train: each) and
# evaluates each on its own family, with the packaged hyperparameters of the ideal id except a
# longer horizon (ppo_long_horizon.yml, ppo_lstm_long_horizon.yml): gamma 0.98 (tuned on the
# 80 Hz tone) looks 1/(1 - gamma) = 50 steps = 25 ms ahead at 2 kHz, about one period at the
# 44 Hz resonance and shorter than the decay of the lightly damped mode (2m/c = 64 ms, Table 1);
# gamma 0.995 looks 0.1 s ahead. With gamma 0.995 and gae_lambda 0.95 PPO (200k frames, seed 0)
# reaches 0.97x the best constant on the tones, 1.20x on the pulse, 0.93x on the burst and 1.17x
# on the band (benchmarks/results/broadband.json), against 0.76x, 0.95x, 0.86x and 1.14x with
# the packaged ppo.yml's gamma 0.98 (benchmarks/results/broadband_gamma098.json: the same runs
# trained before this file named its own, i.e. with --hyperparams train/hyperparams/ppo.yml).
name: broadband
version: 1
description: Sum of tones, band-limited noise, Ornstein-Uhlenbeck, linear and log sweeps, pulse, burst and a record (ideal preset, near the 44 Hz resonance).
scenarios:
  - env_id: frictiongym/FrictionDamperIdeal-v0
    name: tones-30-44-90Hz
    excitation: {kind: tones, frequencies: [30.0, 44.0, 90.0], amplitudes: [30.0, 40.0, 20.0]}
  - env_id: frictiongym/FrictionDamperIdeal-v0
    name: band-45Hz-20Hz-40N
    excitation: {kind: band, centre: 45.0, bandwidth: 20.0, rms: 40.0}
  - env_id: frictiongym/FrictionDamperIdeal-v0
    name: ou-4ms-40N
    excitation: {kind: ou, correlation_time: 0.004, rms: 40.0}
  - env_id: frictiongym/FrictionDamperIdeal-v0
    name: sweep-linear-20-120Hz
    episode_duration: 1.0
    excitation: {kind: sweep, f_start: 20.0, f_end: 120.0, amplitude: 60.0, law: linear}
  - env_id: frictiongym/FrictionDamperIdeal-v0
    name: sweep-log-20-200Hz
    episode_duration: 1.0
    excitation: {kind: sweep, f_start: 20.0, f_end: 200.0, amplitude: 60.0, law: log}
  - env_id: frictiongym/FrictionDamperIdeal-v0
    name: pulse-400N-4ms
    excitation: {kind: transient, shape: pulse, peak: 400.0, width: 0.004, delay: 0.01, delay_jitter: 0.01}
  - env_id: frictiongym/FrictionDamperIdeal-v0
    name: burst-45Hz-5cycles
    excitation: {kind: transient, shape: burst, peak: 80.0, frequency: 45.0, cycles: 5, delay: 0.01, delay_jitter: 0.01}
  - env_id: frictiongym/FrictionDamperIdeal-v0
    name: record-synthetic
    excitation: {kind: record, path: ../data/broadband_record.csv, random_offset: true}
train: each
hyperparams:
  ppo: ppo_long_horizon.yml
  ppo_lstm: ppo_lstm_long_horizon.yml
