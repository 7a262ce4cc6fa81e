"""The agent models a scenario can name (``agents.model``) and the registry that maps a name to its Model.

Adding a model: one module here with a ``Model`` subclass (base.py says what
it provides), one line in ``REGISTRY``, and its messages at the ROS edge
(swarm_agent.model_messages). docs/design.md walks through it.
"""

from __future__ import annotations

from swarm_agent.core.models.base import ControlStep, Dynamics, Model, ModelRangeError, Neighbourhood, Sensing, TruthState
from swarm_agent.core.models.double_integrator import DoubleIntegrator
from swarm_agent.core.models.quadrotor import Quadrotor
from swarm_agent.core.models.single_integrator import SingleIntegrator
from swarm_agent.core.models.unicycle import Unicycle

REGISTRY: dict[str, Model] = {model.name: model for model in (SingleIntegrator(), DoubleIntegrator(), Unicycle(), Quadrotor())}

__all__ = ["REGISTRY", "ControlStep", "Dynamics", "Model", "ModelRangeError", "Neighbourhood", "Sensing", "TruthState"]
