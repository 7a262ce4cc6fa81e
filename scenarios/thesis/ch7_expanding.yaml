# Thesis Ch. 7: level tracking of psi = 1 in an expanding field (sigmas grow
# by 0.1 % per second), no noise, gains as in level_curve.yaml.
name: ch7_expanding
description: 'Thesis Ch. 7: level curve psi = 1 in a field expanding at 0.1 %/s.'
agents:
  model: double_integrator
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
field: {preset: thesis_eq_1_8, spread_rate: 0.001}
estimator: {method: unweighted}
controller: {k_f: 1.0, theta: 1.0, gamma: 1.5, k_t: 0.6, k_psi: 1.0}
mode: {kind: level_curve, psi_ref: 1.0}
control_period_s: 0.05
duration_s: 400
seed: 1
