# Thesis Ch. 7 (Fig. 7.2): double integrators tracking the level curve
# psi = 1 of eq. (1.8) with eq. (7.2), noise-free measurements (the noisy
# variant with the consensus filters of Sec. 7.5 is level_curve_noisy.yaml).
# k_F = 1, theta = 1, gamma = 1.5 are the thesis' values; it gives
# only k_T / gamma = 0.4 m/s, so k_T = 0.6; k_psi = 1 is our choice.
name: level_curve
description: Thesis Ch. 7 level-curve tracking at psi_ref = 1, double integrators, no noise.
agents:
  model: double_integrator
  initial_positions: [[0, 0], [0, 1], [1, 1], [1, 0], [2, 0], [2, 1], [3, 0]]
formation:
  offsets: [[0, 0], [-3, 6], [-6, 0], [-3, -6], [3, -6], [6, 0], [3, 6]]
graph:
  preset: thesis_fig_1_4
field:
  preset: thesis_eq_1_8
estimator:
  method: unweighted
controller:
  k_f: 1.0
  theta: 1.0
  gamma: 1.5
  k_t: 0.6
  k_psi: 1.0
mode:
  kind: level_curve
  psi_ref: 1.0
control_period_s: 0.05
duration_s: 400
seed: 1
