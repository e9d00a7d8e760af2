"""Vehicle models: the generic rigid body, ellipsoid builders and the built-in catalogue."""

from .actuated import ActuatedVehicleParams, RemusActuators, b_hat_of
from .catalogue import (
    builtin_vehicles,
    get_vehicle,
    paper_airship,
    paper_ellipsoid,
    remus100,
    remus100_actuated,
)
from .ellipsoid import (
    damping_from_time_constants,
    ellipsoid_added_mass,
    ellipsoid_integrals,
    ellipsoid_vehicle,
    lamb_k_factors,
    solid_ellipsoid_inertia,
)
from .rigid_body import (
    CrossFlowDrag,
    HullLiftDrag,
    SpheroidHull,
    VehicleParams,
    kinetic_energy,
    rigid_body_mass_matrix,
)

__all__ = [
    "ActuatedVehicleParams",
    "CrossFlowDrag",
    "HullLiftDrag",
    "RemusActuators",
    "SpheroidHull",
    "VehicleParams",
    "b_hat_of",
    "builtin_vehicles",
    "damping_from_time_constants",
    "ellipsoid_added_mass",
    "ellipsoid_integrals",
    "ellipsoid_vehicle",
    "get_vehicle",
    "kinetic_energy",
    "lamb_k_factors",
    "paper_airship",
    "paper_ellipsoid",
    "remus100",
    "remus100_actuated",
    "rigid_body_mass_matrix",
    "solid_ellipsoid_inertia",
]
