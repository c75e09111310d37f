# frictiongym suite: fixed seeded draws of the Random id (30-120 Hz, 40-100 N, mu 0.3-0.7).
name: random
version: 1
description: Eight fixed draws (seed 0) of frictiongym/FrictionDamperRandom-v0, each with its own references.
draws:
  - {scenario: {env_id: frictiongym/FrictionDamperRandom-v0}, n: 8, seed: 0}
