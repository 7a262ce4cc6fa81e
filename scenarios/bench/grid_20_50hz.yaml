# The benchmark's real-time case of 20 robots (scripts/bench.sh, realtime.20_agents_50hz; docs/design.md):
# the default run's double integrators, noise, filters and gains on a 4 x 5 grid formation (6 m spacing),
# each agent linked to its grid neighbours, controlled at 50 Hz.
# `scripts/run_swarm.sh scenarios/bench/grid_20_50hz.yaml --realtime`: summary.json has the run's latency,
# missed fraction and realtime factor.
name: bench_grid_20_50hz
description: 20 double integrators on a 4 x 5 grid, grid-neighbour graph, noise and filters, 50 Hz control.
agents:
  model: double_integrator
  initial_positions: [[0, 0], [3, 0], [6, 0], [9, 0], [12, 0], [0, 3], [3, 3], [6, 3], [9, 3], [12, 3], [0, 6], [3, 6], [6, 6], [9, 6], [12, 6], [0, 9], [3, 9], [6, 9], [9, 9], [12, 9]]
formation:
  offsets: [[0, 0], [6, 0], [12, 0], [18, 0], [24, 0], [0, 6], [6, 6], [12, 6], [18, 6], [24, 6], [0, 12], [6, 12], [12, 12], [18, 12], [24, 12], [0, 18], [6, 18], [12, 18], [18, 18], [24, 18]]
graph:
  edges: [[1, 2], [2, 3], [3, 4], [4, 5], [6, 7], [7, 8], [8, 9], [9, 10], [11, 12], [12, 13], [13, 14], [14, 15], [16, 17], [17, 18], [18, 19], [19, 20], [1, 6], [2, 7], [3, 8], [4, 9], [5, 10], [6, 11], [7, 12], [8, 13], [9, 14], [10, 15], [11, 16], [12, 17], [13, 18], [14, 19], [15, 20]]
field:
  preset: thesis_eq_1_8
noise:
  position_variance: 0.23
  concentration_variance: 0.25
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
mode:
  kind: source_seeking
control_period_s: 0.02
duration_s: 20
seed: 1
