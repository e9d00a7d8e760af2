"""The simulated vehicle of software-in-the-loop runs, free of any transport.

:class:`SimVehicle` is the plant of a scenario stepped one command at a time: it measures
sample k (the scenario's sensor model on the true state, stamped ``t_k = k h``), takes the
command answering it, and advances the plant from t_k to t_k + h with the project's RK4 step
(:class:`vfoadr.simulation.integrators.Plant`), the command held. In lock-step (one command per
sample, matched by timestamp) this is the step order of the in-process loop
(:mod:`vfoadr.core.loop`), so a software-in-the-loop run reproduces the in-process run up to the
rounding of the frame conversions and of the timestamps.

A vehicle with a ``plant_module`` (``remus100-actuated``) is stepped with that plant, as the
in-process run steps it: at t_k its ``command`` allocates the received Γτ to actuator set-points
(at the true state), then RK4 with the set-points held, the same arithmetic as
:func:`vfoadr.core.loop.rk4_step`.

A scenario with a ``[navigation]`` filter is a vehicle with its own navigation: the simulated
vehicle runs the filter on its sensors' raw channels and sends its estimate, as a robot sends its
navigation's output, so the node (which never filters) receives what the in-process controller
reads.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import rigid_body, sensor
from ..core.measured import N_MEASURED, SEA
from ..core.status import STATUS_NAMES, STATUS_OK, state_status, stop_message
from ..simulation.integrators import Plant, module_rk4_step
from ..simulation.results import ETA, NU, TAU, SimulationResult
from .node import Sample

__all__ = ["SimVehicle"]

Array = NDArray[np.float64]


class SimVehicle:
    """A scenario's plant and sensor, stepped one command at a time.

    Parameters
    ----------
    built : BuiltScenario
        The scenario (vehicle, environment, initial state, h, horizon, sensor, decimation).
    """

    def __init__(self, built: Any) -> None:
        self.built = built
        self.h = float(built.params.h)
        self.n = round(built.t_final / self.h)
        self.plant = Plant(built.vehicle, built.env, self.h, float(built.t_final))
        module = getattr(built.vehicle, "plant_module", None)
        self._actuated: Any = None
        if module is not None:
            import importlib

            mod = importlib.import_module(module)
            P, grid = mod.pack(built.vehicle, built.env, self.h, float(built.t_final))
            self._actuated = (mod, P, grid, np.zeros(mod.NA), np.zeros(mod.LOGGED))
        self.x = np.zeros(rigid_body.NX if module is None else self._actuated[0].NX)
        self.x[:6] = built.eta0
        self.x[6:12] = built.nu0
        if self._actuated is not None:
            mod, P, grid, _, _ = self._actuated
            mod.init(P, grid, self.x)
        # the scenario's sensor module (the default one, or the [sensors] suite's)
        comp = getattr(built, "components", None)
        self._sensor = sensor if comp is None else comp.module("sensor")
        self._Ps = self._sensor.pack(built.measurement_model())
        self._ss = np.zeros(self._sensor.STATE.size)
        self._sensor.init(self._Ps, self.x, self._ss)
        # the vehicle's own navigation (nav_none when the scenario has none)
        self._nav = sensor if comp is None else comp.module("navigation")
        nav_settings = getattr(built, "navigation", None)
        self._nav_on = comp is not None and nav_settings is not None
        if self._nav_on:
            self._Pn = self._nav.pack(nav_settings)
            self._ns = np.zeros(self._nav.STATE.size)
        self.k = 0
        self.error: str | None = None
        self._rows: list[Array] = []
        self._dec = max(1, int(built.decimation))

    @property
    def done(self) -> bool:
        """Whether the horizon is reached (the last sample answered) or the run stopped."""
        return self.k > self.n or self.error is not None

    def stamp_ns(self, k: int | None = None) -> int:
        """Timestamp (ns) of sample k (default the current one): round(k h 10⁹).

        Parameters
        ----------
        k : int, optional
            Sample index, from 0 (default: the current sample).

        Returns
        -------
        int
            The sample's time t_k = k h, in ns, rounded to an integer.
        """
        return round((self.k if k is None else k) * self.h * 1e9)

    def measure(self) -> Sample:
        """Sample k: the measured η (scenario's sensor), ν (true unless measured), stamped k h.

        Returns
        -------
        Sample
            Stamp :meth:`stamp_ns`, ``eta`` (6,) as the loop's measurement vector holds it
            after the scenario's sensor model (and navigation filter, when there is one), and
            ``nu`` (6,) the body velocity in the same vector.
        """
        # the loop's measured vector (sensor contract): η, ν (true unless measured), flags, and
        # the raw channel blocks a navigation filter reads
        sea = self.built.env is not None and self.built.env.waves is not None
        eta = np.zeros(N_MEASURED if self._nav_on or sea else 16)
        eta[6:12] = self.x[6:12]
        eta[12] = eta[14] = 1.0
        t = self.k * self.h
        if sea:
            # the sea at t_k, and what a pressure depth sensor adds under it (SPEC §22.3)
            if self._actuated is None:
                on, head = self.plant.environment(t, self.x)
            else:
                mod, P, grid, _, _ = self._actuated
                on, head = mod.environment(P, grid, t, self.x)
            eta[SEA], eta[SEA + 1] = on, head
        self._sensor.measure(self._Ps, self.k, t, self.x, self._ss, eta)
        if self._nav_on:
            if self.k == 0:
                self._nav.init(self._Pn, eta, self._ns)
            self._nav.step(self._Pn, self.k, t, eta, self._ns)
        return Sample(self.stamp_ns(), eta[:6].copy(), eta[6:12].copy())

    def apply(self, tau: ArrayLike) -> None:
        """Log sample k with the command answering it, then advance the plant to t_{k+1}.

        Parameters
        ----------
        tau : array_like, shape (6,)
            Γτ (FRD), held over the step.
        """
        u = np.asarray(tau, dtype=float).reshape(6)
        k, t = self.k, self.k * self.h
        if k % self._dec == 0 or k == self.n:
            self._rows.append(np.concatenate([self.x[:12], u, [t]]))
        self.k += 1
        if k == self.n:
            return
        if self._actuated is None:
            self.plant.hold(t, self.x)
            self.plant.step(t, self.x, u, self.h)
        else:
            self._step_actuated(t, u)
        status = state_status(self.x)
        if status != STATUS_OK:
            self.error = stop_message(STATUS_NAMES[status], t + self.h)

    def _step_actuated(self, t: float, u: Array) -> None:
        mod, P, grid, ua, lg = self._actuated
        mod.environment(P, grid, t, self.x)  # a sea at t_k (done when this sample was measured)
        mod.command(P, grid, t, self.x, u, ua, lg)  # allocation at t_k, as the loop's
        self.plant.hold(t, self.x)  # a user wrench, into this plant's row (the same slice)
        P[rigid_body.ROW.slice("WRENCH")] = self.plant.row[rigid_body.ROW.slice("WRENCH")]
        module_rk4_step(mod, P, grid, t, self.h, self.x, ua)

    def result(self, attrs: dict[str, Any] | None = None) -> SimulationResult:
        """The logged samples (every ``decimation``-th and the last) as a result.

        Parameters
        ----------
        attrs : dict, optional
            Extra metadata.

        Returns
        -------
        SimulationResult
            Signals ``eta``, ``nu`` (true state) and ``tau`` (the commands received).
        """
        data = np.array(self._rows) if self._rows else np.zeros((0, 19))
        b = self.built
        meta: dict[str, Any] = {
            "vehicle": b.vehicle.name,
            "path": getattr(b.path, "name", type(b.path).__name__),
            "h": self.h,
            "t_final": float(b.t_final),
            "integrator": "rk4",
            "engine": "sil",
            "status": "completed" if self.error is None and self.k > self.n else "stopped",
            "scenario": b.scenario.name,
        }
        if self.error is not None:
            meta["stop_reason"] = self.error
        meta.update(attrs or {})
        return SimulationResult(
            data[:, 18],
            {"eta": data[:, :6], "nu": data[:, 6:12], "tau": data[:, 12:18]},
            {"eta": ETA, "nu": NU, "tau": TAU},
            meta,
        )
