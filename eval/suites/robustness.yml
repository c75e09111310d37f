# frictiongym suite: each nuisance varied alone around the nominal ideal 80 Hz scenario.
name: robustness
version: 1
description: mu, amplitude, sensor noise, amplifier lag and slew, control rate, each varied alone (ideal, 80 Hz).
scenarios:
  - {env_id: frictiongym/FrictionDamperIdeal-v0, name: nominal}
sweeps:
  - base: {env_id: frictiongym/FrictionDamperIdeal-v0}
    vary: {mu_c: [0.35, 0.65]}
  - base: {env_id: frictiongym/FrictionDamperIdeal-v0}
    vary: {amplitude: [40.0, 120.0]}
  - base: {env_id: frictiongym/FrictionDamperIdeal-v0}
    vary: {obs_noise: [0.02, 0.1]}
  - base: {env_id: frictiongym/FrictionDamperIdeal-v0}
    vary: {amp_bandwidth: [500.0, 2000.0]}
  - base: {env_id: frictiongym/FrictionDamperIdeal-v0}
    vary: {amp_slew_rate: [20000.0, 100000.0]}
  - base: {env_id: frictiongym/FrictionDamperIdeal-v0}
    vary: {control_rate: [1000.0, 5000.0]}
