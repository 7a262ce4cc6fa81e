# Beyond the thesis (docs/beyond.md, section 15): swarm infotaxis as in infotaxis_averaged.yaml, weighing four hit
# models, of which the intermittent plume's is measured rather than fitted: the share of 1-s periods with a
# detection at each offset from the source along and across the mean wind, 6 m upwind to 40 m downwind and 12 m
# to either side, measured on seeds 3001-3003, which the benchmark does not fly
# (scripts/measure_hit_tables.sh; field_server.plume_searchers.tabled_swarm). No encounter rate fits that plume
# near its source, where its hits peak. The bodies are limited to 1 m/s and 1 m/s^2.
name: infotaxis_tables
description: Swarm infotaxis weighing three fitted hit models and one measured table in a meandering filament plume.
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
  alternative_models:  # the laminar and meandering plumes' fits (seeds 3001-3003); the intermittent plume's table
    - {diffusivity: 0.0605, lifetime_s: 2981.0, hit_rate: 55.4}
    - {diffusivity: 0.852, lifetime_s: 2981.0, hit_rate: 1.67}
    - period_s: 1.0
      along_m: [-6.0, -4.0, -3.0, -2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 3.0, 5.0, 7.5, 10.0, 15.0, 20.0, 30.0, 40.0]
      across_m: [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0]
      probability:  # one row per along_m offset, one column per across_m offset
        - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        - [0.0067, 0.0094, 0.0094, 0.0056, 0.0033, 0.0039, 0.005, 0.0061, 0.0061, 0.0056, 0.005, 0.0067, 0.0067]
        - [0.0156, 0.0144, 0.015, 0.0083, 0.0067, 0.0056, 0.0056, 0.0089, 0.0078, 0.0106, 0.0106, 0.0083, 0.0078]
        - [0.0222, 0.0228, 0.0239, 0.0133, 0.0133, 0.0111, 0.0078, 0.0083, 0.0133, 0.0144, 0.0122, 0.0083, 0.0089]
        - [0.0889, 0.0678, 0.0506, 0.0361, 0.0289, 0.0217, 0.0256, 0.0222, 0.0239, 0.0222, 0.0161, 0.0117, 0.0111]
        - [0.3144, 0.1328, 0.0933, 0.0561, 0.0483, 0.0406, 0.03, 0.0272, 0.0267, 0.0244, 0.0217, 0.0133, 0.0094]
        - [0.5722, 0.2378, 0.1222, 0.0778, 0.0667, 0.055, 0.0311, 0.0283, 0.0272, 0.025, 0.025, 0.0183, 0.0122]
        - [0.5433, 0.2778, 0.1378, 0.0961, 0.0778, 0.065, 0.0389, 0.0283, 0.0239, 0.0256, 0.0222, 0.0178, 0.0139]
        - [0.4189, 0.2739, 0.1478, 0.1022, 0.085, 0.0722, 0.0478, 0.0278, 0.0211, 0.0256, 0.0194, 0.0167, 0.0139]
        - [0.3044, 0.2767, 0.1922, 0.1244, 0.0933, 0.0756, 0.0506, 0.0317, 0.0222, 0.0156, 0.015, 0.0144, 0.0089]
        - [0.2333, 0.2278, 0.2061, 0.1311, 0.0994, 0.0661, 0.0433, 0.0322, 0.0222, 0.0139, 0.0111, 0.0089, 0.0122]
        - [0.1344, 0.1494, 0.14, 0.1172, 0.0994, 0.0933, 0.0728, 0.055, 0.0406, 0.0339, 0.0267, 0.025, 0.0267]
        - [0.1033, 0.0989, 0.1089, 0.1133, 0.095, 0.0828, 0.0711, 0.0589, 0.0556, 0.0561, 0.0583, 0.0467, 0.0372]
        - [0.0833, 0.0772, 0.075, 0.0889, 0.0956, 0.0839, 0.0644, 0.0461, 0.0467, 0.0483, 0.0539, 0.05, 0.045]
        - [0.1, 0.1017, 0.0956, 0.0756, 0.0656, 0.0561, 0.0594, 0.0528, 0.0428, 0.0372, 0.0278, 0.0206, 0.02]
        - [0.0444, 0.0489, 0.0572, 0.0672, 0.06, 0.0456, 0.0372, 0.0311, 0.0339, 0.0394, 0.0311, 0.0283, 0.0228]
        - [0.0167, 0.0172, 0.0239, 0.0278, 0.0283, 0.0233, 0.0283, 0.0317, 0.0256, 0.0156, 0.01, 0.0111, 0.0178]
        - [0.0089, 0.0067, 0.0078, 0.0072, 0.0078, 0.005, 0.0044, 0.0067, 0.0083, 0.0111, 0.0122, 0.0139, 0.0072]
control_period_s: 0.05
duration_s: 150
seed: 1
