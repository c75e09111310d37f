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
# suite's whole frequency range. The reward stays in watts, scaled by VecNormalize's running
# return (the packaged PPO settings): the analytic optimum (Eq. 16) overshoots the achievable
# power by far near resonance and not at 80 Hz (compare the analytic and best-constant columns of
# `frictiongym eval --suite frequency`), so dividing by it would shrink the rewards there.
train:
  - {env_id: frictiongym/FrictionDamperIdeal-v0, randomize: {frequency: [20, 200]}}
  - {env_id: frictiongym/FrictionDamper-v0, randomize: {frequency: [20, 200]}}
