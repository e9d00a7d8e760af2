"""The VFO-ADR controller: parameters, the pure and stateful faces of the compiled step."""

from .controller import (
    ControllerParams,
    ControllerState,
    LevelSurfacePath,
    StepDiagnostics,
    StepOutput,
    VfoAdrController,
    controller_step,
    initial_state,
)
from .eso import EULER_LIMIT, eso_gains
from .scaling import CommandScaling
from .schedule import DeltaSchedule

__all__ = [
    "EULER_LIMIT",
    "CommandScaling",
    "ControllerParams",
    "ControllerState",
    "DeltaSchedule",
    "LevelSurfacePath",
    "StepDiagnostics",
    "StepOutput",
    "VfoAdrController",
    "controller_step",
    "eso_gains",
    "initial_state",
]
