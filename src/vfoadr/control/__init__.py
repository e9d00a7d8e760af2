"""The VFO-ADR controller: parameters, the pure and stateful faces of the compiled step."""

from ..core.vfo_adr_params import EULER_LIMIT, CommandScaling, DeltaSchedule, eso_gains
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
