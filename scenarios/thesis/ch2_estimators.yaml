# Thesis Sec. 2.3 (Figs. 2.3-2.4): the formation of Fig. 1.4 crosses the circular
# field (A = 10, sigma = 20, source at (60, 60)) at constant velocity with a fixed
# shape (mode prescribed: every agent is commanded the same velocity; the gradient
# estimators run on the data and are recorded, they do not steer). No noise.
# scripts/reproduce_thesis.sh runs it once per estimator (same data: the motion does
# not depend on the estimate) and with the offsets scaled x0.5, x1, x2.
name: ch2_estimators
description: 'Thesis Sec. 2.3, Figs. 2.3-2.4: gradient estimators on a formation crossing
  the circular field at constant velocity.'
agents:
  model: single_integrator
  initial_positions: [[20, 20], [17, 26], [14, 20], [17, 14], [23, 14], [26, 20], [23, 26]]
formation:
  offsets: [[0, 0], [-3, 6], [-6, 0], [-3, -6], [3, -6], [6, 0], [3, 6]]
graph: {preset: thesis_fig_1_4}
field: {preset: thesis_ch2}
estimator: {method: unweighted, fallback: average, normalise: false}
mode: {kind: prescribed, velocity: [0.5, 0.5]}
control_period_s: 0.1
duration_s: 160
seed: 1
