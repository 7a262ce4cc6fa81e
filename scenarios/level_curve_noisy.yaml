# Thesis Ch. 7 (Fig. 7.2): double integrators tracking the level curve
# psi = 1 of eq. (1.8) with eq. (7.2), noise and consensus filters as in Sec. 7.5.
# Noise slows the formation along the curve: the normalised gradients of
# the agents disagree, so their average is shorter than 1.
# k_F = 1, theta = 1, gamma = 1.5 are the thesis' values; it gives
# only k_T / gamma = 0.4 m/s, so k_T = 0.6; k_psi = 1 is our choice.
name: level_curve_noisy
description: Thesis Ch. 7 level-curve tracking at psi_ref = 1, double integrators, noise and consensus filters.
agents:
  model: double_integrator
  initial_positions: [[0, 0], [0, 1], [1, 1], [1, 0], [2, 0], [2, 1], [3, 0]]
formation:
  offsets: [[0, 0], [-3, 6], [-6, 0], [-3, -6], [3, -6], [6, 0], [3, 6]]
graph:
  preset: thesis_fig_1_4
field:
  preset: thesis_eq_1_8
noise:
  position_variance: [0.23, 0.24, 0.21, 0.22, 0.23, 0.24, 0.25]
  concentration_variance: [0.23, 0.26, 0.24, 0.26, 0.28, 0.29, 0.30]
filters:
  enabled: true
  beta_concentration: 1.0
  beta_position: 1.2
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
