# Beyond the thesis (docs/beyond.md, section 8): swarm infotaxis in the meandering filament plume of
# filament_meandering.yaml. Each agent holds a posterior over where the source is, on a grid of 81 x 81 cells
# around the start, fed every second by its own hits and misses and its graph neighbours' (read from the states
# they share every step), and flies the leg that it expects to teach it most; no formation. The model's
# parameters are the benchmark's (field_server.plume_searchers.INFOTAXIS_SWARM). The bodies are limited to
# 1 m/s and 1 m/s^2, as in the benchmark.
name: infotaxis_swarm
description: Swarm infotaxis (pooled neighbours' hits) in a meandering filament plume, MOX sensors, anemometers.
agents:
  model: double_integrator
  body: {max_speed: 1.0, max_acceleration: 1.0}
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
  # the searches fly no formation: each agent keeps 0.5 m from those its proximity sensor (nearby_agents, 1.5 m) sees,
  # eq. (6.3)'s push added to its leg (core.step); without it they meet at the source's mode (0.002 m apart)
  k_a: 1.0
  avoidance_radius: 0.5
  detection_radius: 1.5
mode:
  kind: source_seeking
infotaxis:
  speed: 1.0
  decision_s: 1.0
  velocity_gain: 2.0
  grid_centre: [0.0, 0.0]
  grid_radius_m: 40.0
  cell_m: 1.0
  diffusivity: 0.25
  lifetime_s: 100.0
  hit_rate: 10.0
  pool_neighbours: true
control_period_s: 0.05
duration_s: 150
seed: 1
