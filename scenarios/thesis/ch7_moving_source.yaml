# Thesis Sec. 7.5: the source of (1.8) moves at 0.2 m/s along x; the agents
# track psi = 1 at k_T/gamma = 0.5 m/s (k_T = 0.75, gamma = 1.5), no noise.
name: ch7_moving_source
description: 'Thesis Sec. 7.5: level curve psi = 1 around a source moving at 0.2 m/s,
  agents at 0.5 m/s.'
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
field:
  preset: thesis_eq_1_8
  source_velocity: [0.2, 0.0]
estimator: {method: unweighted}
controller: {k_f: 1.0, theta: 1.0, gamma: 1.5, k_t: 0.75, k_psi: 1.0}
mode: {kind: level_curve, psi_ref: 1.0}
control_period_s: 0.05
duration_s: 400
seed: 1
