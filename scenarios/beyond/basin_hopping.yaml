# Beyond the thesis (docs/beyond.md, section 18): a source with two decoys, one of them on the way. The thesis'
# seven-agent shape at a quarter of its size climbs to the first maximum it meets, as the thesis' law does, then
# leaves it on legs of 15 m (straight on, then 120 degrees to either side of its first climb), climbs again after
# each, and returns to the highest maximum it found (basin_hopping, eqs. (H.1)-(H.5)). Without basin_hopping the
# formation stays on the decoy 29 m from the source. The field is field 25 of the benchmark's multi_source class on
# seed 1001, a seed the benchmark's tables do not use.
name: basin_hopping
description: A source and two decoys; the formation leaves each maximum it climbs to and returns to the highest.
agents:
  model: double_integrator
  initial_positions: [[0, 0], [-0.75, 1.5], [-1.5, 0], [-0.75, -1.5], [0.75, -1.5], [1.5, 0], [0.75, 1.5]]
formation:
  offsets: [[0, 0], [-0.75, 1.5], [-1.5, 0], [-0.75, -1.5], [0.75, -1.5], [1.5, 0], [0.75, 1.5]]
graph:
  preset: thesis_fig_1_4
field:
  components:
    - {amplitude: 3.0, center: [18.5, -28.4], sigma: [15.0, 15.0]}
    - {amplitude: 1.19, center: [-18.3, -6.8], sigma: [5.1, 5.1]}
    - {amplitude: 1.9, center: [9.4, -0.1], sigma: [5.1, 5.1]}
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
basin_hopping:
  leg_angles_deg: [0.0, 120.0, -120.0]
  leg_m: 15.0
  search_s: 105.0  # then back to the best maximum found, before the run's 150 s end
mode:
  kind: source_seeking
control_period_s: 0.05
duration_s: 150
seed: 1
