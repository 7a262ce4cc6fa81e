# Thesis Ch. 4 (Sec. 4.4, Figs. 4.2-4.4) with the thesis' gains k_F = 10,
# theta = 5, gamma = 1.5, k_T = 2. The sampled loop's fastest mode is about
# k_F theta lambda_max(L) = 270 1/s: at T = 0.01 s it is unstable (the
# scenario loader refuses it and names the largest stable period, about
# 0.0073 s), so this runs at 200 Hz. Noise: variance per sample at 200 Hz.
name: ch4_double_integrator
description: Thesis Ch. 4 source seeking with the thesis gains k_F = 10, theta = 5 (200 Hz control).
agents:
  model: double_integrator
  initial_positions: [[0, 0], [0, 1], [1, 1], [1, 0], [2, 0], [2, 1], [3, 0]]  # Table 4.2
formation:
  offsets: [[0, 0], [-3, 6], [-6, 0], [-3, -6], [3, -6], [6, 0], [3, 6]]  # Table 4.1
graph:
  preset: thesis_fig_1_4
field:
  preset: thesis_eq_1_8
noise:  # variance per sample, one sample per control period (docs/scenarios.md)
  position_variance: [0.23, 0.24, 0.21, 0.22, 0.23, 0.24, 0.25]
  concentration_variance: [0.23, 0.26, 0.24, 0.26, 0.28, 0.29, 0.30]
filters:
  enabled: true
  kind: modified
  beta_concentration: 1.0
  beta_position: 1.2
  initial_state: zero
estimator:
  method: unweighted
  fallback: average
  normalise: true
controller:
  k_f: 10.0
  theta: 5.0
  gamma: 1.5
  k_t: 2.0
mode:
  kind: source_seeking
control_period_s: 0.005
duration_s: 300
seed: 1
