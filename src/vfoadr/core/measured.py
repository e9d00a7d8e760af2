"""The measured vector: what the sensor hands the navigation, and the navigation the controller.

One float array per loop, written by the sensor (:mod:`vfoadr.core.sensor` contract), then
rewritten in place by the navigation (:mod:`vfoadr.core.nav_none` contract), then read by the
controller:

``[0, 6)``
    η = (x, y, z, φ, θ, ψ): measured (or, with a navigation filter, estimated) pose
``[6, 12)``
    ν = (u, v, w, p, q, r): measured (or estimated) body velocities; the true ones only under
    ideal sensing; under a sensor suite with a channel on, 0 where no DVL or gyro measures
    them (SPEC §19.1)
``12``
    1 when a new η sample arrived at this step (0: the last one is held)
``13``
    age (s) of the oldest η value given
``14``
    1 when a new ν sample arrived at this step
``15``
    spare
``[16, 16 + N_RAW · RAW_SIZE)``
    one block per raw sensor channel (:data:`RAW_CHANNELS`), each of :data:`RAW_SIZE`
    entries: ``ON`` (1 when the suite has this channel, else 0: the block is unused),
    ``FRESH`` (1 when the channel delivered a sample at this step), ``AGE`` (s since the
    true state its held sample carries: latency plus the steps since it arrived),
    ``Y`` (6: the held sample; a channel with fewer axes leaves the rest 0).
``[DELIVERED, DELIVERED + 7)``
    the generalised force the plant reports as delivered over the previous step
    (written by the loop after the plant's ``command``, see the plant contract's
    ``DELIVERED``): ``ON`` (1 once a step has been delivered), then τ (6, {B}, N and
    N m). Read only by a controller option (``eso_delivered`` of VFO-ADR, SPEC §14.7);
    a sensor or navigation leaves it alone.
``[REACH, REACH + 13)``
    the box of generalised forces the plant's allocation can deliver at the measured (or
    estimated) body velocity ν above (written by the loop before the controller's step, from
    the plant contract's ``reach``): ``ON`` (1), then the lower bounds (6) and the upper
    bounds (6) of Γτ per body axis (±inf where unbounded). Read only by a controller option
    (``command_limit`` of VFO-ADR, SPEC §14.8).
``[ACCEL, ACCEL + 4)``
    the acceleration of the body origin relative to {n}, in {n} (NED, m/s²): ``ON`` (1 when
    given), then a (3). Under ideal sensing the loop writes the true mean acceleration over
    the previous step (the IMU's measurand, §15.2); a sensor suite with a channel on clears it
    (``ON`` = 0: no truth reaches a controller); a navigation filter writes its estimate
    R̂ (f − b̂_a) + g from the latest IMU sample. Read only by a controller option (the
    velocity-aided observer of VFO-ADR, SPEC §21).
``[SEA, SEA + 2)``
    the sea at the body origin (written by the loop before the sensor measures, from the
    plant contract's ``environment``): ``ON`` (1 when a sea is on), then the incident wave's
    pressure head (m), which a sensor suite's depth channel adds to the depth (a pressure
    sensor under a wave; SPEC §22.3). Read by no controller.

The first 16 entries are what a controller reads (its faces pass a 16-vector); the raw blocks
are for a navigation filter, which fuses channels that sample at different rates. A sensor that
has no channels (the default white-noise sensor) leaves every block's ``ON`` at 0.

Channel axes, in the block's ``Y``:

============  ================================================================================
``position``  x, y, z (m, NED)
``attitude``  φ, θ, ψ (rad, ZYX)
``depth``     z (m)
``dvl``       u, v, w (m/s, body)
``gyro``      p, q, r (rad/s, body)
``imu``       ω_x, ω_y, ω_z (rad/s), f_x, f_y, f_z (m/s², specific force in body axes:
              the acceleration of the body origin relative to {n} minus gravity, so a vehicle
              at rest and level reads f = (0, 0, −g))
============  ================================================================================
"""

from __future__ import annotations

import math

from ._jit import kernel
from .layout import Layout

__all__ = [
    "ACCEL",
    "AGE",
    "DELIVERED",
    "FRESH",
    "N_MEASURED",
    "N_RAW",
    "ON",
    "RAW",
    "RAW_CHANNELS",
    "RAW_SIZE",
    "REACH",
    "SEA",
    "Y",
    "raw_block",
    "world_velocity",
]

#: Raw channels, in block order.
RAW_CHANNELS = ("position", "attitude", "depth", "dvl", "gyro", "imu")
N_RAW = len(RAW_CHANNELS)
#: Offsets inside one raw block.
BLOCK = Layout("RawBlock", [("ON", 1), ("FRESH", 1), ("AGE", 1), ("Y", 6)])
ON, FRESH, AGE, Y = BLOCK.at.ON, BLOCK.at.FRESH, BLOCK.at.AGE, BLOCK.at.Y
RAW_SIZE = BLOCK.size
#: Start of the first raw block.
RAW = 16
#: Start of the delivered-force block: ON, then τ (6).
DELIVERED = RAW + N_RAW * RAW_SIZE
#: Start of the reachable-box block: ON, then the lower (6) and upper (6) bounds of Γτ.
REACH = DELIVERED + 7
#: Start of the acceleration block: ON, then a (3) in {n}.
ACCEL = REACH + 13
#: Start of the sea block: ON (a sea is on), then the incident wave's pressure head at the body
#: origin (m; what a pressure depth sensor adds to the depth), set by the loop from the plant.
SEA = ACCEL + 4
#: Length of the measured vector.
N_MEASURED = SEA + 2


def raw_block(channel: str) -> int:
    """Offset in the measured vector of a raw channel's block.

    Parameters
    ----------
    channel : str
        One of :data:`RAW_CHANNELS`.

    Returns
    -------
    int
        ``RAW + i RAW_SIZE`` for the i-th entry of :data:`RAW_CHANNELS`.

    Raises
    ------
    ValueError
        For a name not in :data:`RAW_CHANNELS`.
    """
    return RAW + RAW_CHANNELS.index(channel) * RAW_SIZE


@kernel
def world_velocity(x):  # type: ignore[no-untyped-def]
    """The velocity of the body origin in {n}, R(Θ) v, from the state x (three floats).

    x = (η, ν) with Θ = x[3:6] (ZYX) and v = x[6:9]; the loop differences it over a step for
    the ``ACCEL`` block under ideal sensing.
    """
    cphi, sphi = math.cos(x[3]), math.sin(x[3])
    cth, sth = math.cos(x[4]), math.sin(x[4])
    cpsi, spsi = math.cos(x[5]), math.sin(x[5])
    u, v, w = x[6], x[7], x[8]
    vx = (
        cpsi * cth * u
        + (cpsi * sth * sphi - spsi * cphi) * v
        + (cpsi * sth * cphi + spsi * sphi) * w
    )
    vy = (
        spsi * cth * u
        + (spsi * sth * sphi + cpsi * cphi) * v
        + (spsi * sth * cphi - cpsi * sphi) * w
    )
    vz = -sth * u + cth * sphi * v + cth * cphi * w
    return vx, vy, vz
