# frictiongym suite: the two nominal scenarios of `frictiongym compare` (80 Hz).
name: nominal
version: 1
description: The ideal and the paper preset at their 80 Hz defaults.
scenarios:
  - {env_id: frictiongym/FrictionDamperIdeal-v0}
  - {env_id: frictiongym/FrictionDamper-v0}
