# The benchmark's real-time case of 50 robots (scripts/bench.sh, realtime.50_agents_20hz; docs/design.md):
# scenarios/swarm_100.yaml with 50 agents (triangular lattice, 6-nearest graph), controlled at 20 Hz.
# `scripts/run_swarm.sh scenarios/bench/lattice_50_20hz.yaml --realtime`.
name: bench_lattice_50_20hz
description: 50 double integrators, triangular-lattice formation, 6-nearest-neighbour graph, noise and filters, 20 Hz.
agents:
  model: double_integrator
  initial_positions: {generator: cluster, center: [0, 0], spread: 40}
formation:
  offsets: {generator: triangular_lattice, count: 50, spacing: 6}
graph:
  generator: knn
  k: 6
field:
  components:
    - {amplitude: 10, center: [25, 25], sigma: [40, 40]}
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
  k_f: 2.0  # half the default's: the 6-nearest graph's fastest Laplacian mode (10.9) needs T < 0.043 s at k_f 4
  theta: 1.0
  gamma: 1.5
  k_t: 2.0
mode:
  kind: source_seeking
control_period_s: 0.05
duration_s: 20
seed: 1
