# frictiongym suite: one policy across the excitation frequency, through resonance.
# The undamped resonance of Table 1 is sqrt(k/m)/(2 pi) = 44.1 Hz (ideal preset); the calibrated
# paper preset (effective mass 0.556 kg) resonates at 28.2 Hz.
name: frequency
version: 1
description: Ideal and paper presets from 20 to 200 Hz, including resonance near 44 Hz.
sweeps:
  - base: {env_id: frictiongym/FrictionDamperIdeal-v0}
    vary: {frequency: [20, 30, 44, 60, 80, 100, 120, 160, 200]}
  - base: {env_id: frictiongym/FrictionDamper-v0}
    vary: {frequency: [20, 30, 44, 60, 80, 100, 120, 160, 200]}
# What `frictiongym compare --suite frequency` trains: one generalist per actuator, each over the
# suite's frequency range with a margin, with the options that make a wide range learnable (Scenario docstring):
# - obs_range adaptive: x, v, a scaled by each episode's tone response (with the fixed scales the
#   displacement is clipped on 64 % of the steps at 44 Hz, ideal preset, at a constant 20 N);
# - obs_frequency: the policy sees log10(f / 80 Hz) (the phase features give no frequency);
# - reward_normalization viscous: the reward over the best constant viscous damper's power, which
#   follows the achievable power across frequency (watts vary 20x over 20-200 Hz, and the
#   analytic optimum of Eq. 16 overshoots it about 50x near resonance);
# - randomize frequency 14-280 Hz: a margin of 1.4x beyond the suite's 20-200 Hz, since a policy is
#   weakest at the edges of its training range (compared with and without the margin in training);
# - randomize_resonance 0.25 on the ideal preset: the margin thins the episodes at its sharp
#   44 Hz resonance, where the policy must switch to a nearly constant force; a quarter of them
#   is drawn in the resonance band f_n/1.25 to 1.25 f_n (about 36 % with the log-uniform rest);
# - randomize_log: as many episodes per octave at the low end as at the high end;
# - hyperparams: ppo_generalist.yml: gamma 0.995 and gae_lambda 0.95 (near resonance the mode
#   decays with 2m/c = 64 ms on the ideal preset, Table 1, beyond gamma 0.98's 25 ms horizon at
#   2 kHz), 0.998 on the lightly damped ideal preset, trained on 0.5 s episodes; a [256, 256]
#   net, so that one policy can act both at and away from resonance; 4M frames.
# Trained models carry these options; the evaluation observes every suite scenario as they did.
train:
  - env_id: frictiongym/FrictionDamperIdeal-v0
    episode_duration: 0.5  # twice the default: its resonance rings up over about 0.1-0.3 s
    randomize: {frequency: [14, 280]}
    randomize_log: true
    randomize_resonance: 0.25  # a quarter of the episodes at 35-55 Hz, around its sharp resonance
    obs_range: adaptive
    obs_frequency: true
    reward_normalization: viscous
  - env_id: frictiongym/FrictionDamper-v0
    randomize: {frequency: [14, 280]}
    randomize_log: true
    obs_range: adaptive
    obs_frequency: true
    reward_normalization: viscous
hyperparams:
  ppo: ppo_generalist.yml
