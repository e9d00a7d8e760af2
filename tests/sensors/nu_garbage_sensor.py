"""Test-only sensor module: the multi-channel suite handed garbage in place of the true ν.

The loop hands every sensor the true body velocities in ``eta[6:12]`` (the ideal-sensing
default); this module overwrites them with values that are not the truth before the suite
measures. Whatever a controller reads of that garbage (its commands change) is truth that leaked
past the sensors: under a suite with channels on, or a filter, nothing may change.
"""

from vfoadr.core import sensor_suite as _suite
from vfoadr.core._jit import kernel
from vfoadr.core.sensor_suite import ROW, STATE, init, pack
from vfoadr.core.sensor_suite import measure as _suite_measure

__all__ = ["DEPENDS", "ROW", "STATE", "init", "measure", "pack"]

DEPENDS = (*_suite.DEPENDS, "vfoadr.core.sensor_suite")


@kernel
def measure(P, k, t, x, ss, eta):  # type: ignore[no-untyped-def]
    """The suite's measurement of step k, handed garbage for the true ν."""
    for i in range(6):
        eta[6 + i] = 0.5 + 0.25 * i - 3.0 * x[6 + i] + 1e-3 * k  # bounded, and never the truth
    _suite_measure(P, k, t, x, ss, eta)
