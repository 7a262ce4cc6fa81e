# Thesis Ch. 7 (Fig. 7.2): level-curve tracking (7.2) at psi_ref = 1 with the
# noise and filters of Sec. 7.5; k_F = 1, theta = 1, gamma = 1.5, k_T = 0.6
# (k_T/gamma = 0.4 m/s), k_psi = 1 (ours). At t = 600 s agents 1, 3 and 4 are
# displaced by (4, -4) m (the thesis' "disturbance steps"; their size is not given).
name: ch7_level_curve
description: 'Thesis Ch. 7, Fig. 7.2: level curve psi = 1 with noise, disturbance
  steps on agents 1, 3, 4 at 600 s.'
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
field: {preset: thesis_eq_1_8}
noise:
  position_variance: [0.23, 0.24, 0.21, 0.22, 0.23, 0.24, 0.25]
  concentration_variance: [0.23, 0.26, 0.24, 0.26, 0.28, 0.29, 0.3]
filters: {enabled: true, beta_concentration: 1.0, beta_position: 1.2}
estimator: {method: unweighted}
controller: {k_f: 1.0, theta: 1.0, gamma: 1.5, k_t: 0.6, k_psi: 1.0}
mode: {kind: level_curve, psi_ref: 1.0}
control_period_s: 0.05
duration_s: 800
seed: 1
disturbances:
- time_s: 600.0
  agents: [1, 3, 4]
  displacement: [4.0, -4.0]
