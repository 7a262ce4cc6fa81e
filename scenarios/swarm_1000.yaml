# A batch-scale swarm: 1000 double integrators in a hexagonal patch
# (triangular lattice, 4 m spacing), each linked to its 6 nearest in the
# formation, started scattered in a disc, seeking the source of one broad
# Gaussian with the default run's noise and filters, at 100 Hz for 200 s.
# `scripts/simulate.sh scenarios/swarm_1000.yaml` (the batch simulator;
# through ROS it would be 1000 processes).
name: swarm_1000
description: 1000 double integrators, triangular-lattice formation, 6-nearest-neighbour graph, noise and filters.
agents:
  model: double_integrator
  initial_positions: {generator: cluster, center: [0, 0], spread: 120}
formation:
  offsets: {generator: triangular_lattice, count: 1000, spacing: 4}
graph:
  generator: knn
  k: 6
field:
  components:
    - {amplitude: 30, center: [50, 50], sigma: [150, 150]}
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
control_period_s: 0.01
duration_s: 200
seed: 1
