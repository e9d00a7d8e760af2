"""Test-only sensor module: the paper's η-noise model handed garbage in place of the true ν.

As ``nu_garbage_sensor`` for the suite: the loop hands the sensor the true body velocities in
``eta[6:12]``; this module overwrites them with values that are not the truth before the noise
model (:mod:`vfoadr.core.sensor`, which measures η only) runs. A controller whose commands
change read that block: under ``[disturbances.noise]`` such a controller is refused before the
run (SPEC §19.1), and one that reads η only must not change at all.
"""

from vfoadr.core._jit import kernel
from vfoadr.core.sensor import ROW, STATE, init, pack
from vfoadr.core.sensor import measure as _noise_measure

__all__ = ["DEPENDS", "ROW", "STATE", "init", "measure", "pack"]

DEPENDS = ("vfoadr.core.sensor",)


@kernel
def measure(P, k, t, x, ss, eta):  # type: ignore[no-untyped-def]
    """The noise model's measurement of step k, handed garbage for the true ν."""
    for i in range(6):
        eta[6 + i] = 0.5 + 0.25 * i - 3.0 * x[6 + i] + 1e-3 * k  # bounded, and never the truth
    _noise_measure(P, k, t, x, ss, eta)
