# A command to every agent of the swarm at run time (docs/robots.md "Commanding a swarm"), on /mission_command
# (reliable, transient local: an agent that starts late hears the commands still held). Whoever issues it (the
# simulator's schedule, scripts/swarm_cmd.sh, a mission commander) is not in the control loop; every agent
# relays the commands it heard, so a restarted agent learns them from its neighbours' relays too.

uint8 SEEK = 1    # seek the source (the mission's source-seeking gains)
uint8 TRACK = 2   # track the level curve psi = psi_ref
uint8 PAUSE = 3   # come to rest and hold (each model's hold law); filters keep running
uint8 RESUME = 4  # fly again the newest seek or track before this (else the mission's own plan)
uint8 ABORT = 5   # hold, as pause, and the mission's goal has ended

# The newest sequence (1, 2, ...) wins once its switch time has come.
uint32 sequence
uint8 kind

# Mission time [s] at which every agent switches, a lead time after it was issued; an agent that hears a
# command after its switch time switches on receipt.
float64 switch_s

# TRACK: the level to track; NaN for the other kinds.
float64 psi_ref

# SEEK, TRACK: the factor on the formation offsets while it is flown (0 or 1: the mission's offsets).
float64 formation_scale

# Signing (docs/topics.md "Signed messages"; swarm_agent.signing), all zero / empty when the swarm has no key:
# the signer's clock, a nonce random per run of the signer, HMAC-SHA256(key, topic | this message's CDR bytes
# with an empty signature).
uint64 signed_at_ns
uint64 signer_nonce
uint8[] signature
