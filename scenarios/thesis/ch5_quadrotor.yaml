# Thesis Ch. 5 (Sec. 5.4, Figs. 5.2-5.5): seven linearised quadrotors (Appendix A,
# our inertias: docs/quadrotor.md) with the LQR inner loop and the H-infinity
# formation controller K_FT of eq. (5.2), synthesised from the thesis' weights
# when the scenario is loaded. Noise and filters of Sec. 5.4 (weighted gradient
# of the filtered signals, eq. (3.27)); k_T = 0.5. Noise: variance per sample
# at the 100 Hz control rate, on x, y and altitude; attitudes are noise-free.
# The sampled loop is stable up to T = 0.0177 s (the loader checks it).
name: ch5_quadrotor
description: 'Thesis Ch. 5, Figs. 5.2-5.5: quadrotor source seeking with H-infinity
  formation control, noise and consensus filters.'
agents:
  model: quadrotor
  initial_positions: [[0, 0, 0], [0, 1, 0], [1, 1, 0], [1, 0, 0], [2, 0, 0], [2, 1, 0], [3, 0, 0]]  # Table 5.2
formation:
  offsets: [[0, 0, 0], [-3, 6, 0], [-6, 0, 0], [-3, -6, 0], [3, -6, 0], [6, 0, 0], [3, 6, 0]]  # Table 5.1
graph: {preset: thesis_fig_1_4}
field: {preset: thesis_eq_1_8}
noise:
  position_variance: [0.21, 0.22, 0.23, 0.24, 0.25, 0.26, 0.27]
  concentration_variance: [0.26, 0.27, 0.26, 0.27, 0.26, 0.26, 0.27]
filters:
  enabled: true
  kind: modified
  beta_concentration: 1.2
  beta_position: 1.0
  initial_state: zero
estimator: {method: weighted, fallback: average, normalise: true}
controller: {k_t: 0.5}
mode: {kind: source_seeking}
control_period_s: 0.01
duration_s: 220
seed: 1
