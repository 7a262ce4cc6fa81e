"""Exit codes of every swarm-seek node and script, in one place (docs/topics.md, "Exit codes").

A process stopped by signal N exits with 128 + N (130 after Ctrl-C), as shells do.
"""

OK = 0
FAILED = 1  # the run or job failed after it started; the message says why
BAD_INPUT = 2  # a scenario, mission, bag, option or output directory was refused before anything started
AGENT_TIMEOUT = 3  # simulator, lockstep: an agent sent no command in time (named)
MODEL_RANGE = 4  # simulator and batch: the true state left the model's range (a quadrotor rotated by 180 degrees)
INTRUSION = 5  # a node stopped because a second publisher appeared on a topic it reads or owns (named)
WRITE_FAILED = 6  # recorder: the bag could not be written (disk full, I/O error); what was written stays readable
