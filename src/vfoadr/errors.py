"""Exception types of vfoadr.

Every error a user can provoke with bad input derives from :class:`VfoadrError`, so the CLI can
report it in one line without a traceback. Parameter errors are also ``ValueError``.
"""

from __future__ import annotations

__all__ = [
    "DivergenceError",
    "ParameterError",
    "PathError",
    "ScenarioError",
    "SimulationError",
    "SingularityError",
    "VfoadrError",
]


class VfoadrError(Exception):
    """Base class of the errors vfoadr raises on purpose."""


class ParameterError(VfoadrError, ValueError):
    """A parameter is outside its allowed range.

    Parameters
    ----------
    name : str
        Name of the offending parameter (for example ``"mass"`` or ``"D_l[3]"``).
    problem : str
        What is wrong and what is allowed.
    """

    def __init__(self, name: str, problem: str) -> None:
        self.name = name
        self.problem = problem
        super().__init__(f"{name}: {problem}")


class PathError(VfoadrError, ValueError):
    """A path definition is invalid or violates the paper's assumptions where it is used."""


class ScenarioError(VfoadrError, ValueError):
    """A scenario or study file is invalid."""


class SimulationError(VfoadrError, RuntimeError):
    """A simulation stopped early.

    Parameters
    ----------
    message : str
        What happened, in one line (the exception's text).
    time : float
        Simulation time at which the run stopped (s); stored as a float.
    cause : str
        Short machine-readable cause (see ``cause`` below).
    result : object or None, optional
        What was computed up to the stop, when available (default None).

    Attributes
    ----------
    time : float
        Simulation time at which the run stopped (s).
    cause : str
        Short machine-readable cause (``"pitch-singularity"``, ``"non-finite"``, ...).
    result : object or None
        What was computed up to the stop (a result object), when available.
    """

    def __init__(self, message: str, *, time: float, cause: str, result: object | None = None):
        self.time = float(time)
        self.cause = cause
        self.result = result
        super().__init__(message)


class SingularityError(SimulationError):
    """The pitch angle reached the Euler-angle singularity ``|cos θ| < 1e-6`` (SPEC §1).

    Parameters
    ----------
    message : str
        What happened, in one line (the exception's text).
    time : float
        Simulation time at which the run stopped (s).
    cause : str
        ``"pitch-singularity"`` where vfoadr raises it.
    result : object or None, optional
        The result object up to the stop, when available (default None).
    """


class DivergenceError(SimulationError):
    """The state became non-finite (a blow-up).

    Parameters
    ----------
    message : str
        What happened, in one line (the exception's text).
    time : float
        Simulation time at which the run stopped (s).
    cause : str
        Short machine-readable cause: ``"non-finite"`` (the plant's state) or
        ``"controller-non-finite"`` (the controller's output), where vfoadr raises it.
    result : object or None, optional
        The result object up to the stop, when available (default None).
    """
