# What agent i shares with its neighbours every control step so that they can
# run the consensus filters of thesis eqs. (3.22)/(3.23) and the damping term
# of eqs. (4.28)/(7.2): the raw inputs it fed into its filters, the filters'
# states, and its velocity. The raw inputs travel here too (not only on the
# odometry and concentration topics) so that u_j and x_j of the same step
# arrive together.

# stamp: time of the control step; frame_id: the world frame of positions.
std_msgs/Header header

# The agent's id (1-based, as in the scenario) and its control step index.
uint32 agent_id
uint64 step

# Concentration filter (3.22): raw measured input u_i and filter state x_i.
float64 concentration_input
float64 concentration_state

# Position filter (3.23): raw measured position input and filter state [m].
geometry_msgs/Point position_input
geometry_msgs/Point position_state

# Velocity used by the neighbours' damping term [m/s].
geometry_msgs/Vector3 velocity

# The agent's current gradient estimate (for monitoring and analysis only)
# and whether its neighbourhood allowed one this step.
geometry_msgs/Vector3 gradient
bool gradient_valid

# The adaptive formation scale s_i of docs/beyond.md, eq. (B.5): the factor on the formation offsets
# this agent uses, agreed with its neighbours by consensus; 1 when the mission has no formation_scale.
float64 formation_scale

# The plume search's memory (docs/beyond.md, section 7; swarm_agent.core.plume_search), shared by
# max-consensus: the mission time of the latest gas detection the agent knows of [s] (-1e6: none yet), and
# the most upwind point where it knows gas rose [m] (valid: it knows one). Unused (those values) without
# the mission's plume_search.
float64 plume_detection_s
geometry_msgs/Point plume_anchor
bool plume_anchor_valid

# Basin hopping's count of the maxima concluded (docs/beyond.md, section 18; swarm_agent.core.basin_hopping, eq.
# (H.2)), shared by max-consensus so that the formation leaves a maximum as one; 0 without the mission's
# basin_hopping.
uint32 basin_hops

# The sequence of the swarm command (swarm_msgs/MissionCommand) the agent flew at its last step; 0: none
# (the mission's own plan).
uint32 command_sequence

# Signing (docs/topics.md "Signed messages"; swarm_agent.signing), all zero / empty when the swarm has no key:
# the signer's clock, a nonce random per run of the signer, HMAC-SHA256(key, topic | this message's CDR bytes
# with an empty signature).
uint64 signed_at_ns
uint64 signer_nonce
uint8[] signature
