# Beyond the thesis (docs/beyond.md): no fixed shape. The seven agents of
# spatial_noise_adaptive.yaml keep no offsets; springs of rest length 1.7 m along the communication
# graph's edges (eq. (B.7)) hold them together and apart, the relative-velocity damping aligns them
# and the distributed gradient estimate steers: a school of fish looking for food (the thesis' outlook).
name: free_formation
description: A formation without a fixed shape (springs along the graph, eq. (B.7)) seeks a smooth source.
agents:
  model: double_integrator
  initial_positions: [[0, 0], [-0.75, 1.5], [-1.5, 0], [-0.75, -1.5], [0.75, -1.5], [1.5, 0], [0.75, 1.5]]
formation:
  offsets: [[0, 0], [-0.75, 1.5], [-1.5, 0], [-0.75, -1.5], [0.75, -1.5], [1.5, 0], [0.75, 1.5]]  # checks Assumption 1 only
  shape: free
  spacing: 1.7
graph:
  preset: thesis_fig_1_4
field:
  components:
    - {amplitude: 3.0, center: [-24.0, 18.0], sigma: [15.0, 15.0]}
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
mode:
  kind: source_seeking
control_period_s: 0.05
duration_s: 150
seed: 1
