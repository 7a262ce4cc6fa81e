# Beyond the thesis (docs/beyond.md): a source under spatial noise, which puts local maxima everywhere
# a small formation looks. The thesis' seven-agent shape at a quarter of its size (Table 4.1 / 4) with
# the Ch. 4 double-integrator law widens its formation when it stalls (formation_scale, eqs.
# (B.1)-(B.6)), up to the thesis' own size (max_scale 4), and narrows again once it has looked.
# The same mission without formation_scale stalls on the noise: scripts/seek_benchmark.sh compares them.
name: spatial_noise_adaptive
description: A source under spatial noise (std 0.3, correlation 3 m); a quarter-size formation that widens when it stalls.
agents:
  model: double_integrator
  initial_positions: [[0, 0], [-0.75, 1.5], [-1.5, 0], [-0.75, -1.5], [0.75, -1.5], [1.5, 0], [0.75, 1.5]]
formation:
  offsets: [[0, 0], [-0.75, 1.5], [-1.5, 0], [-0.75, -1.5], [0.75, -1.5], [1.5, 0], [0.75, 1.5]]
graph:
  preset: thesis_fig_1_4
field:
  components:
    - {amplitude: 3.0, center: [-24.0, 18.0], sigma: [15.0, 15.0]}
  spatial_noise: {amplitude: 0.3, correlation_length: 3.0, extent: [[-45.0, -20.0], [20.0, 40.0]], seed: 4}
noise:
  position_variance: 0.01
  concentration_variance: 0.0025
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
  k_f: 4.0
  theta: 1.0
  gamma: 1.5
  k_t: 2.0
formation_scale:
  max_scale: 4
mode:
  kind: source_seeking
control_period_s: 0.05
duration_s: 150
seed: 1
