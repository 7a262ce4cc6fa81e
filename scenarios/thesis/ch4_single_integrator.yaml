# Thesis Ch. 4 (Figs. 4.5-4.7): single integrators with eq. (4.2), the thesis
# gains k_F = 10, k_T = 2, noisy position and concentration through the
# consensus filters (beta_phi = 1, beta_nu = 1.2). The sampled loop needs
# T < 2 / (k_F lambda_max) = 0.037 s; 100 Hz.
name: ch4_single_integrator
description: 'Thesis Ch. 4, Figs. 4.5-4.7: single integrators, thesis gains k_F =
  10, k_T = 2, noise and filters.'
agents:
  model: single_integrator
  initial_positions:
  - [0, 0]
  - [0, 1]
  - [1, 1]
  - [1, 0]
  - [2, 0]
  - [2, 1]
  - [3, 0]
formation:
  offsets:
  - [0, 0]
  - [-3, 6]
  - [-6, 0]
  - [-3, -6]
  - [3, -6]
  - [6, 0]
  - [3, 6]
graph: {preset: thesis_fig_1_4}
field: {preset: thesis_eq_1_8}
noise:
  position_variance: [0.23, 0.24, 0.21, 0.22, 0.23, 0.24, 0.25]
  concentration_variance: [0.23, 0.26, 0.24, 0.26, 0.28, 0.29, 0.3]
filters: {enabled: true, beta_concentration: 1.0, beta_position: 1.2}
estimator: {method: unweighted}
controller: {k_f: 10.0, k_t: 2.0}
mode: {kind: source_seeking}
control_period_s: 0.01
duration_s: 100
seed: 1
