# The mission of scenarios/default.yaml alone: what each robot's agent reads
# (agent_node scenarios/missions/default.yaml ID). No field, start positions,
# noise or duration: those are the world's (the simulator's, or reality's).
# tests/test_scenarios.py keeps it equal to the scenario's mission.
name: default
description: Thesis Ch. 4 source seeking, double integrators, consensus filters, 20 Hz control (mission only).
agents:
  model: double_integrator
formation:
  offsets: [[0, 0], [-3, 6], [-6, 0], [-3, -6], [3, -6], [6, 0], [3, 6]]  # Table 4.1
graph:
  preset: thesis_fig_1_4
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
