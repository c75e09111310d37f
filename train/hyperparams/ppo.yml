# PPO hyperparameters for the frictiongym envs, rl-baselines3-zoo format: top-level keys are env
# ids. Also usable as python -m rl_zoo3.train --algo ppo --env frictiongym/FrictionDamperIdeal-v0
# --gym-packages frictiongym --conf-file <this file>.
#
# Tuned by measurement on 2 shared cores (PPO seed 0, held-out power after 600k frames over the
# best constant 18.3 W, ideal preset at 80 Hz; one hand-run training each, no result file holds
# these figures; the chosen settings' figures: benchmarks/bench_training.py, README "Training targets"):
#   gamma 0.95: 2.09x | 0.90: 1.81x | 0.98: 2.15x | 0.99: 2.14x | 0.995: 2.11x
#   n_envs 16 / 64 (n_steps 128): 2.10x / 2.10x (no gain over 32)
#   learning_rate 3e-4 / 3e-3: 2.08x / 2.06x; n_epochs 10: 2.10x (slower); net [32, 32]: 2.08x
#   net [128, 128]: 2.14x; gae_lambda 0.95: 2.15x; log_std_init -1: 2.11x; lin_2e-3: 2.14x
#   ReLU instead of tanh (gamma 0.98): 2.15x, and 2.0x after 65k frames (3 s) instead of 131k
#   reward: VecNormalize's running return scaling (norm_reward) 2.09x = env's
#     reward_normalization="analytic" 2.10x; raw W without scaling: 1.3x after 600k frames
#   torch threads 2: 12x slower on a busy machine (OpenMP spin-waits), so torch_threads stays 1
frictiongym/FrictionDamperIdeal-v0: &ppo-default
  n_envs: 32
  n_timesteps: !!float 5e5
  policy: MlpPolicy
  normalize: "dict(norm_obs=True, norm_reward=True)"
  n_steps: 256
  batch_size: 1024
  gamma: 0.98
  gae_lambda: 0.9
  learning_rate: !!float 1e-3
  n_epochs: 5
  ent_coef: 0.0
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.ReLU)"

# Paper preset (limited voltage authority): the same settings reach 1.34x the best constant
# (gamma 0.95 with tanh: 1.33x).
frictiongym/FrictionDamper-v0:
  <<: *ppo-default

# Frequency 30-120 Hz, amplitude and mu drawn per episode: one policy, 1.68x the best constant
# averaged over 30, 45, 60, 80, 100, 120 Hz after 2M frames.
frictiongym/FrictionDamperRandom-v0:
  <<: *ppo-default
  n_timesteps: !!float 2e6
