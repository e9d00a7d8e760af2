"""Integration of the plant, closed-loop simulation, results and metrics."""

from .integrators import (
    COS_THETA_MIN,
    Plant,
    check_state,
    plant_rhs,
    simulate,
    simulate_adaptive,
)
from .results import ETA, NU, TAU, Recorder, Signal, SimulationResult

__all__ = [
    "COS_THETA_MIN",
    "ETA",
    "NU",
    "TAU",
    "Plant",
    "Recorder",
    "Signal",
    "SimulationResult",
    "check_state",
    "plant_rhs",
    "simulate",
    "simulate_adaptive",
]
