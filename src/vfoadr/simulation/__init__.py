"""Integration of the plant, closed-loop simulation, results and metrics."""

from .integrators import (
    COS_THETA_MIN,
    check_state,
    plant_rhs,
    rk4_step,
    simulate,
    simulate_adaptive,
)
from .results import ETA, NU, TAU, Recorder, Signal, SimulationResult

__all__ = [
    "COS_THETA_MIN",
    "ETA",
    "NU",
    "TAU",
    "Recorder",
    "Signal",
    "SimulationResult",
    "check_state",
    "plant_rhs",
    "rk4_step",
    "simulate",
    "simulate_adaptive",
]
