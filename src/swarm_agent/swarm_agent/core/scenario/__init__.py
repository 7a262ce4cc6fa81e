"""Scenarios: what a run is, read from YAML, validated, frozen.

By job: ``schema`` (the dataclasses: Mission, World, Scenario and their
sections), ``yaml_file`` (safe YAML reading), ``reading`` (typed section
reading with key-naming errors), ``reader`` (YAML data to dataclasses),
``checks`` (across sections), ``presets`` (the thesis' fields and graph),
``variants`` (dotted-key changes). Every error is a ScenarioError naming the
key, the bad value and the fix; docs/scenarios.md is the reference.
"""

from swarm_agent.core.scenario.reader import load_mission, load_scenario, mission_from_dict, scenario_from_dict
from swarm_agent.core.scenario.schema import (
    FIELD_DIMENSION,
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
    UniformSignal,
    World,
)
from swarm_agent.core.scenario.variants import apply_changes

__all__ = [
    "FIELD_DIMENSION",
    "ControllerConfig",
    "Disturbance",
    "EstimatorConfig",
    "FieldConfig",
    "FilterConfig",
    "FormationScaleConfig",
    "GaussianComponent",
    "Mission",
    "ModeConfig",
    "NoiseConfig",
    "Obstacle",
    "Phase",
    "RobotNames",
    "Scenario",
    "UniformSignal",
    "World",
    "apply_changes",
    "load_mission",
    "load_scenario",
    "mission_from_dict",
    "scenario_from_dict",
]
