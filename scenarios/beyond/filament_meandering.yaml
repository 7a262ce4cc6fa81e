# Beyond the thesis (docs/beyond.md): a gas leak as a turbulent filament plume (Farrell et al. 2002, the
# model GADEN builds on) in a meandering wind, read through a MOX sensor with seconds of lag. The swarm
# starts 30 m downwind, in the plume; the wind blows from the source at (-24, 18) towards it and its
# direction wanders (30 deg, 10 s). Gas arrives in bursts: a fixed sensor 10 m downwind of the source
# detects about half the time (field_server.plume_classes: the benchmark's filament_meandering class).
name: filament_meandering
description: A meandering filament plume from a source 30 m upwind, read through MOX sensors, with anemometers.
agents:
  model: double_integrator
  initial_positions: [[0, 0], [-0.75, 1.5], [-1.5, 0], [-0.75, -1.5], [0.75, -1.5], [1.5, 0], [0.75, 1.5]]
formation:
  offsets: [[0, 0], [-0.75, 1.5], [-1.5, 0], [-0.75, -1.5], [0.75, -1.5], [1.5, 0], [0.75, 1.5]]
graph:
  preset: thesis_fig_1_4
field:
  filaments:
    sources: [[-24.0, 18.0]]
    wind: {speed: 1.0, direction_deg: -36.87, meander_deg: 30.0, meander_time_s: 10.0}
    release_rate: 1.0
    filament_amount: 5.0
    initial_radius: 0.3
    growth_rate: 0.05
    turbulence: 0.3
    lifetime_s: 60.0
    seed: 3
sensors:
  mox: {rise_time_s: 0.8, decay_time_s: 3.0, saturation: 10.0, threshold: 0.2}
  anemometer: {noise_std: 0.1}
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
