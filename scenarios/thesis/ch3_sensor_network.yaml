# Thesis Sec. 3.3 (Figs. 3.2-3.7): a static network of 7 sensors (p = 1) on the
# Fig. 1.4 graph fuses r_a(t) = 5 + sin(t) + sin(2t + 3) + sin(5t + 4) measured with
# noise of variance diag(0.5 0.29 0.15 0.3 0.45 0.4 0.6) (per sample at the 100 Hz
# filter rate; the thesis gives no sample time), filter states starting at
# x(0) = [0 2 4 6 8 10 12]. The sensors stand still (mode prescribed, velocity 0) and
# share their inputs and states exactly as moving agents do. scripts/reproduce_thesis.sh
# runs it with Olfati-Saber & Shamma and the modified filter at beta = 1.4 and 2.5, for
# r_a, r_b = 5 + sin(2t) and r_c = 5 + sin(5t).
name: ch3_sensor_network
description: 'Thesis Sec. 3.3: a static sensor network fuses a noisy uniform signal with
  the consensus filters.'
agents:
  model: single_integrator
  initial_positions: [[0, 0], [-3, 6], [-6, 0], [-3, -6], [3, -6], [6, 0], [3, 6]]
formation:
  offsets: [[0, 0], [-3, 6], [-6, 0], [-3, -6], [3, -6], [6, 0], [3, 6]]
graph: {preset: thesis_fig_1_4}
field:
  uniform_signal:
    offset: 5.0
    terms:
    - {amplitude: 1.0, frequency: 1.0, phase: 0.0}
    - {amplitude: 1.0, frequency: 2.0, phase: 3.0}
    - {amplitude: 1.0, frequency: 5.0, phase: 4.0}
noise:
  concentration_variance: [0.5, 0.29, 0.15, 0.3, 0.45, 0.4, 0.6]
filters:
  enabled: true
  kind: modified
  beta_concentration: 1.4
  beta_position: 1.4
  initial_state: [0, 2, 4, 6, 8, 10, 12]
mode: {kind: prescribed, velocity: [0.0, 0.0]}
control_period_s: 0.01
duration_s: 20
seed: 1
