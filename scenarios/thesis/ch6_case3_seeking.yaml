# Thesis Ch. 6: formation, inter-agent avoidance and source seeking (Fig. 6.4); k_F = 1, k_phi = 0.2 and the
# gains of Sec. 6.5. Table 6.1 starts agents 6 and 7 at the same pose; agent 7
# starts at (9, 0) instead. s = 1 m, S = 3 m (not given in the thesis).
name: ch6_case3_seeking
description: 'Thesis Ch. 6 (Table 6.1 start, agent 7 moved to (9, 0)): formation,
  inter-agent avoidance and source seeking (Fig. 6.4).'
agents:
  model: unicycle
  initial_positions:
  - [1, -4]
  - [13, 9]
  - [5, 15]
  - [-15, 1]
  - [-3, 4]
  - [7, 2]
  - [9, 0]
  initial_headings_deg: [0, 0, 90, 0, 90, 30, 30]
formation:
  offsets:
  - [0, 0]
  - [-3, 6]
  - [-6, 0]
  - [-3, -6]
  - [3, -6]
  - [6, 0]
  - [3, 6]
graph: {preset: thesis_fig_1_4}
field: {preset: thesis_ch6}
estimator: {method: unweighted, normalise: true}
controller: {k_f: 1.0, k_t: 1.0, k_phi: 0.2, k_a: 1.0, k_o: 0.0, avoidance_radius: 1.0,
  detection_radius: 3.0, avoidance_cap: 20.0}
mode: {kind: source_seeking}
control_period_s: 0.02
duration_s: 200
seed: 1
