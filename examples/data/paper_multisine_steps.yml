units:
  time: s
  x: m
  F_exc: N
  U_N: V
  F_N: N
sample_rate: 10000.0
noise:
  x: 5.0e-07
  F_exc: 0.01
  F_N: 0.1
quantization:
  x: 3.0517578125e-08
  F_exc: 0.006103515625
  F_N: 0.0152587890625
provenance:
  source: frictiongym simulate --record (synthetic)
  seed: 1
  command: steps
  command_levels: null
  excitation: multisine
  duration_s: 0.5
  substeps_per_sample: 5
  preset: paper
  true_params:
    mass: 0.5558
    stiffness: 17500.0
    damping: 49.1
    frequency: 80.0
    amplitude: 55.91
    phase: 0.0
    friction_model: lugre
    mu_c: 0.5413
    mu_s: 0.81195
    v_s: 0.02
    sigma0: 65200.0
    sigma1: 20.066046502044745
    sigma2: 0.21652000000000002
    v_d: 0.02
    actuator: piezo
    preload: 106.82
    g_pzt: 4.5
    k_pzt: 120000000.0
    k_e: 3722000.0
    u_min: -200.0
    u_max: 200.0
    blocking_force: 900.0
    free_stroke: 8.0e-06
    pad_force_loss: 51.13
    amp_bandwidth: inf
    amp_slew_rate: inf
    dt: 2.0e-05
