# What the truth of a simulated run says of the whole swarm at one moment,
# for plots (live in Foxglove, or from the bag). Published by the simulator;
# a value that does not apply to the run is NaN. Definitions as in the run's
# summary (field_server.metrics).

# stamp: the step's time; frame_id: world.
std_msgs/Header header

# Distance from the swarm's centroid (horizontal) to the field's maximum [m].
float64 distance_to_source

# RMS over agents of ||(r_i - centroid) - (r_Fi - mean r_F)|| [m].
float64 formation_error

# |psi(centroid) - psi_ref| while a level-curve phase is on, in the field's unit.
float64 level_error
