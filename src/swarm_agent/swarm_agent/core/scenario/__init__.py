"""Scenarios: what a run is, read from YAML, validated, frozen.

By job: ``schema`` (the dataclasses: Mission, World, Scenario and their
sections; a leaf), ``yaml_file`` (safe YAML reading), ``sections`` (a YAML
mapping read key by key, typed, with key-naming errors),
``mission_sections`` and ``world_sections`` (the file's sections to the
schema's dataclasses), ``loading`` (files and dicts to a validated Mission
or Scenario), ``checks`` (across sections), ``generators`` (formations,
graphs and start positions generated for large swarms), ``presets`` (the
thesis' fields and graph), ``variants`` (dotted-key changes). Every error is a ScenarioError naming the
key, the bad value and the fix; docs/scenarios.md is the reference.
"""

from swarm_agent.core.scenario.loading import load_mission, load_scenario, mission_from_dict, scenario_from_dict
from swarm_agent.core.scenario.schema import (
    COMMAND_KINDS,
    FIELD_DIMENSION,
    BasinHoppingConfig,
    CommandKind,
    ControllerConfig,
    Disturbance,
    EstimatorConfig,
    FieldConfig,
    FilterConfig,
    FormationScaleConfig,
    GaussianComponent,
    Mission,
    ModeConfig,
    NoiseConfig,
    Obstacle,
    Phase,
    RobotNames,
    Scenario,
    SwarmCommand,
    UniformSignal,
    World,
)
from swarm_agent.core.scenario.variants import apply_changes

__all__ = [
    "COMMAND_KINDS",
    "FIELD_DIMENSION",
    "CommandKind",
    "ControllerConfig",
    "Disturbance",
    "EstimatorConfig",
    "FieldConfig",
    "FilterConfig",
    "BasinHoppingConfig",
    "FormationScaleConfig",
    "GaussianComponent",
    "Mission",
    "ModeConfig",
    "NoiseConfig",
    "Obstacle",
    "Phase",
    "RobotNames",
    "Scenario",
    "SwarmCommand",
    "UniformSignal",
    "World",
    "apply_changes",
    "load_mission",
    "load_scenario",
    "mission_from_dict",
    "scenario_from_dict",
]
