"""The fastest desired speed each built-in vehicle is asked to follow a path at.

A desired speed far beyond what a vehicle can reach gives a run whose commands are orders of
magnitude above its actuators' reach (``u_d = 100`` m/s on REMUS: ‖Γτ‖ ≈ 10⁴); such a scenario is
refused before it runs.

- REMUS 100 (``remus100``, ``remus100-actuated``): 2.6 m/s, the vehicle's "up to 5 knots"
  (Kongsberg, REMUS 100 data sheet).
- The paper's vehicles and any other: :data:`DEFAULT_MAX_SPEED`, a guard of 10 m/s (no published
  top speed; the paper runs them at 0.1 m/s).
"""

from __future__ import annotations

from ..errors import ScenarioError

__all__ = ["DEFAULT_MAX_SPEED", "DEFAULT_WATCH", "MAX_SPEED", "WATCH", "check_speed", "watch_of"]

#: Largest desired speed per vehicle (m/s).
MAX_SPEED = {"remus100": 2.6, "remus100-actuated": 2.6}
#: Largest desired speed of a vehicle without its own entry (m/s).
DEFAULT_MAX_SPEED = 10.0

#: When a run of each built-in vehicle has lost its path or is crawling (SPEC §6.2):
#: (lost distance in m, lost time in s, crawl time in s, shortest settling time in s). REMUS
#: 100: more than 2 m off (about a hull length and a quarter; the actuator-aware runs stay
#: within 0.3 m under auv-nav) for 10 s (15 m of travel at 1.5 m/s), blocks of 20 s for the
#: crawl, nothing judged in the first 60 s (its helix starts 3 m off). The paper's vehicles
#: (indoor, 0.1 m/s, a helix of radius 1 m): more than 1 m off (on the helix's axis) for 10 s
#: (1 m of travel), blocks of 10 s, nothing judged in the first 20 s. Under ±50 % of the
#: airship's model some runs are still 0.5-0.76 m off at 45-55 s, before the drift
#: compensation (from 50 s) brings them within 4 cm by 90 s: late, not lost.
WATCH = {
    "remus100": (2.0, 10.0, 20.0, 60.0),
    "remus100-actuated": (2.0, 10.0, 20.0, 60.0),
    "paper-airship": (1.0, 10.0, 10.0, 20.0),
    "paper-ellipsoid": (1.0, 10.0, 10.0, 20.0),
}
#: The same for a vehicle without its own entry.
DEFAULT_WATCH = (1.0, 10.0, 20.0, 20.0)


def watch_of(vehicle: str) -> tuple[float, float, float, float]:
    """The lost distance, lost time, crawl time and shortest settling time of a vehicle.

    Parameters
    ----------
    vehicle : str
        Vehicle name.

    Returns
    -------
    tuple of float
        Its entry of :data:`WATCH` (m, s, s, s), else :data:`DEFAULT_WATCH`.
    """
    return WATCH.get(vehicle, DEFAULT_WATCH)


def check_speed(vehicle: str, u_d: float, what: str = "controller.u_d") -> None:
    """Refuse a desired speed above what the vehicle can reach.

    Parameters
    ----------
    vehicle : str
        Built-in vehicle name.
    u_d : float
        Desired speed (m/s).
    what : str
        The field, for the message.

    Raises
    ------
    ScenarioError
    """
    top = MAX_SPEED.get(vehicle, DEFAULT_MAX_SPEED)
    if abs(u_d) > top:
        raise ScenarioError(
            f"{what}: {u_d:g} m/s is faster than {vehicle} goes (at most {top:g} m/s)"
        )
