# Thesis Sec. 7.5.2 (Fig. 7.4): the quadrotors of Ch. 5 track psi = 1 with the
# level-curve controller (7.17) while the source of (1.8) moves at 0.2 m/s along x.
# Agents at 0.5 m/s along the curve: k_T = 0.5 / 1.57, where 1.57 m/s per unit
# of e_T is our K_FT's ramp gain (scripts/design_quadrotor.sh prints it);
# k_psi = 2 (ours; the thesis gives neither): the curve moves with the source, and
# K_FT's integral action settles where the normal push k_psi (psi_ref - psi) x 1.57
# matches the curve's normal speed (up to 0.2 m/s): a lag of up to 0.2 / (1.57 k_psi)
# = 0.064 in psi; a larger k_psi tracks tighter but distorts the formation more
# (formation RMS 0.34 m at k_psi = 1, 0.64 m at 2). No noise, as in the thesis' figure.
name: ch7_quadrotor_moving_source
description: 'Thesis Sec. 7.5.2, Fig. 7.4: quadrotors track psi = 1 around a source
  moving at 0.2 m/s.'
agents:
  model: quadrotor
  initial_positions: [[0, 0, 0], [0, 1, 0], [1, 1, 0], [1, 0, 0], [2, 0, 0], [2, 1, 0], [3, 0, 0]]
formation:
  offsets: [[0, 0, 0], [-3, 6, 0], [-6, 0, 0], [-3, -6, 0], [3, -6, 0], [6, 0, 0], [3, 6, 0]]
graph: {preset: thesis_fig_1_4}
field:
  preset: thesis_eq_1_8
  source_velocity: [0.2, 0.0]
estimator: {method: unweighted}
controller: {k_t: 0.318, k_psi: 2.0}
mode: {kind: level_curve, psi_ref: 1.0}
control_period_s: 0.01
duration_s: 300
seed: 1
