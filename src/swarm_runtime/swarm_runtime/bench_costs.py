"""What a benchmarked run cost per unit of work, and how far each figure is above the floor (bench_floor).

Cost keys of every lockstep and real-time case of scripts/bench.sh (CPU from step 0 to the end of the run,
per process kind): ``agent_cpu_ms_per_step`` (all agent processes' CPU over the agent-steps acted, N per
simulated step), ``simulator_cpu_ms_per_agent_step`` and ``recorder_cpu_us_per_message`` (over the bag's
messages). The floor of one unit is what its messages alone cost between two processes here, raw
(bench_floor): an agent step takes its odometry, its concentration, its neighbours' states (and /clock in
lockstep) and publishes its state and its command; the simulator's share of an agent step takes a command
and publishes the odometry, the concentration and the ground truth; the recorder takes a message. A real
time step's latency floor is two hops (the measurement to the agent, its command back). ``*_x_floor`` is
the figure over its floor.
"""

from __future__ import annotations

from swarm_agent.core.scenario import scenario_from_dict


def _take_us(floor: dict, name: str) -> float:
    """CPU of taking one message (the ponger's take + publish, less the publish)."""
    raw = floor[name]["raw"]
    return raw["take_and_publish_cpu_us"] - raw["publish_cpu_us"]


def _publish_us(floor: dict, name: str) -> float:
    return floor[name]["raw"]["publish_cpu_us"]


def unit_floors(floor: dict, mean_degree: float, lockstep: bool) -> dict:
    """The floors [ms, us] of an agent step, the simulator's share of one, a recorded message, a step's latency."""
    agent_in = _take_us(floor, "Odometry") + _take_us(floor, "Concentration") + mean_degree * _take_us(floor, "ConsensusState")
    agent_in += _take_us(floor, "Clock") if lockstep else 0.0
    agent_out = _publish_us(floor, "ConsensusState") + _publish_us(floor, "AccelStamped")
    simulator = _take_us(floor, "AccelStamped") + 2 * _publish_us(floor, "Odometry") + _publish_us(floor, "Concentration")
    return {
        "agent_ms_per_step": (agent_in + agent_out) / 1e3,
        "simulator_ms_per_agent_step": simulator / 1e3,
        "recorder_us_per_message": _take_us(floor, "ConsensusState"),
        "latency_ms": (floor["Odometry"]["raw"]["hop_p50_us"] + floor["AccelStamped"]["raw"]["hop_p50_us"]) / 1e3,
    }


def cost_keys(run: dict, scenario: dict, steps: int, floor: dict | None, lockstep: bool) -> dict:
    """The cost keys of one measured run (bench_run.measured_run) of ``steps`` simulated steps, with their
    multiples of the floor when ``floor`` (bench_floor's figures) is given."""
    sc = scenario_from_dict(scenario)
    n = sc.n_agents
    cpu = run["cpu_s_by_kind"]
    agent_steps = max(n * steps, 1)
    keys = {
        "agent_cpu_ms_per_step": round(1e3 * cpu.get("agent", 0.0) / agent_steps, 3),
        "simulator_cpu_ms_per_agent_step": round(1e3 * cpu.get("simulator", 0.0) / agent_steps, 3),
        "recorder_cpu_us_per_message": round(1e6 * cpu.get("recorder", 0.0) / max(run["messages_recorded"], 1), 1),
    }
    if floor is None:
        return keys
    floors = unit_floors(floor, float(sc.mission.adjacency().sum()) / n, lockstep)
    keys |= {
        "agent_cpu_x_floor": round(keys["agent_cpu_ms_per_step"] / floors["agent_ms_per_step"], 1),
        "simulator_cpu_x_floor": round(keys["simulator_cpu_ms_per_agent_step"] / floors["simulator_ms_per_agent_step"], 1),
        "recorder_cpu_x_floor": round(keys["recorder_cpu_us_per_message"] / floors["recorder_us_per_message"], 1),
    }
    latency = run["final"].get("latency_p50_ms")
    if latency is not None:
        keys["latency_p50_x_floor"] = round(latency / floors["latency_ms"], 1)
    return keys
