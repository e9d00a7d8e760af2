"""The VFO-ADR controller: ESO, ADR law, VFO with drift compensation, roll, scaling, schedule."""

from .adr import adr_law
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
from .eso import EULER_LIMIT, eso_derivative, eso_gains
from .roll import roll_command
from .scaling import CommandScaling, scale_command
from .schedule import DeltaSchedule
from .vfo import (
    PathFrame,
    auxiliary_orientation,
    auxiliary_orientation_rates,
    desired_orientation,
    field_derivative,
    path_frame,
)

__all__ = [
    "EULER_LIMIT",
    "CommandScaling",
    "ControllerParams",
    "ControllerState",
    "DeltaSchedule",
    "LevelSurfacePath",
    "PathFrame",
    "StepDiagnostics",
    "StepOutput",
    "VfoAdrController",
    "adr_law",
    "auxiliary_orientation",
    "auxiliary_orientation_rates",
    "controller_step",
    "desired_orientation",
    "eso_derivative",
    "eso_gains",
    "field_derivative",
    "initial_state",
    "path_frame",
    "roll_command",
    "scale_command",
]
