# Thesis Sec. 7.5.1 (Fig. 7.3): source seeking (4.28) at 1/gamma = 0.66 m/s,
# level tracking (7.2) from t = 150 s at k_T/gamma = 0.5 m/s, psi_ref switching
# 1 -> 2 -> 1; k_psi = 3 (ours).
name: ch7_combined
description: 'Thesis Sec. 7.5.1, Fig. 7.3: seek at 0.66 m/s, track from 150 s at 0.5
  m/s, psi_ref 1 -> 2 -> 1.'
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
controller: {k_f: 1.0, theta: 1.0, gamma: 1.5, k_t: 1.0, k_psi: 3.0}
mode:
  kind: combined
  phases:
  - {start_s: 0, law: source_seeking, k_t: 1.0, gamma: 1.5}
  - {start_s: 150, law: level_curve, psi_ref: 1.0, k_t: 0.75, gamma: 1.5}
  - {start_s: 450, law: level_curve, psi_ref: 2.0, k_t: 0.75, gamma: 1.5}
  - {start_s: 750, law: level_curve, psi_ref: 1.0, k_t: 0.75, gamma: 1.5}
control_period_s: 0.05
duration_s: 1050
seed: 1
