"""Simulation results with labelled, unit-documented signals.

A :class:`SimulationResult` holds a time vector and named signals, each an (N, k) array with
component labels, a unit per component and a description. It converts to ``xarray.Dataset`` and
``pandas.DataFrame`` and saves to NetCDF and CSV. :class:`Recorder` fills one from a loop without
per-step allocation.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    import pandas as pd
    import xarray as xr

__all__ = ["ETA", "NU", "TAU", "Recorder", "Signal", "SimulationResult", "atomic_write"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Signal:
    """Description of one logged signal.

    Parameters
    ----------
    name : str
        Signal name (``"eta"``, ``"nu"``, ...).
    components : tuple of str
        Component labels.
    units : tuple of str
        Unit of each component (same length as ``components``).
    description : str
        What the signal is.
    """

    name: str
    components: tuple[str, ...]
    units: tuple[str, ...]
    description: str

    def __post_init__(self) -> None:
        if len(self.components) != len(self.units):
            raise ValueError(
                f"signal {self.name}: {len(self.components)} components, {len(self.units)} units"
            )

    @property
    def size(self) -> int:
        """Number of components."""
        return len(self.components)


ETA = Signal(
    "eta",
    ("x", "y", "z", "phi", "theta", "psi"),
    ("m",) * 3 + ("rad",) * 3,
    "configuration η in {G} (NED position, ZYX Euler angles)",
)
NU = Signal(
    "nu", ("u", "v", "w", "p", "q", "r"), ("m/s",) * 3 + ("rad/s",) * 3, "body velocity ν in {B}"
)
TAU = Signal(
    "tau",
    ("X", "Y", "Z", "K", "M", "N"),
    ("N",) * 3 + ("N m",) * 3,
    "applied generalised force Γτ in {B}",
)


@dataclass
class SimulationResult:
    """Time series of a simulation.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Sample times (s).
    signals : dict of str to ndarray
        Each signal as an (N, k) array.
    specs : dict of str to Signal
        Labels and units of each signal.
    attrs : dict
        Metadata (vehicle, step, engine, status, ...); JSON-serialisable values.

    Notes
    -----
    ``result["eta"]`` returns the (N, 6) array, ``result.signal("eta", "z")`` one component.
    ``status`` is ``"completed"`` or ``"stopped"``, with ``stop_reason`` set in the latter case.
    """

    t: Array
    signals: dict[str, Array]
    specs: dict[str, Signal]
    attrs: dict[str, Any] = field(default_factory=dict)

    def __getitem__(self, name: str) -> Array:
        try:
            return self.signals[name]
        except KeyError:
            raise KeyError(f"no signal {name!r}; available: {', '.join(self.signals)}") from None

    def __contains__(self, name: object) -> bool:
        return name in self.signals

    @property
    def status(self) -> str:
        """``"completed"`` or ``"stopped"``."""
        return str(self.attrs.get("status", "completed"))

    def signal(self, name: str, component: str) -> Array:
        """One component of a signal, by label.

        Parameters
        ----------
        name : str
            Signal name.
        component : str
            Component label.

        Returns
        -------
        ndarray, shape (N,)
        """
        spec = self.specs[name]
        return self.signals[name][:, spec.components.index(component)]

    def to_xarray(self) -> xr.Dataset:
        """The result as an ``xarray.Dataset`` (dimension ``time``, one component dimension each).

        Returns
        -------
        xarray.Dataset
        """
        import xarray as xr

        data_vars = {}
        coords: dict[str, Any] = {"time": ("time", self.t, {"units": "s"})}
        for name, arr in self.signals.items():
            spec = self.specs[name]
            dim = f"{name}_component"
            coords[dim] = (dim, list(spec.components))
            data_vars[name] = (
                ("time", dim),
                arr,
                {"units": ", ".join(spec.units), "description": spec.description},
            )
        attrs = {
            k: (json.dumps(v) if not isinstance(v, str | int | float) else v)
            for k, v in self.attrs.items()
        }
        return xr.Dataset(data_vars, coords=coords, attrs=attrs)

    def to_pandas(self) -> pd.DataFrame:
        """The result as a ``pandas.DataFrame``, one column ``"signal.component"`` per component.

        Returns
        -------
        pandas.DataFrame
            Indexed by time (s).
        """
        import pandas as pd

        cols: dict[str, Array] = {}
        for name, arr in self.signals.items():
            for i, comp in enumerate(self.specs[name].components):
                cols[f"{name}.{comp}"] = arr[:, i]
        return pd.DataFrame(cols, index=pd.Index(self.t, name="time"))

    def to_netcdf(self, path: str | os.PathLike[str]) -> None:
        """Write the result to a NetCDF file (atomically: a temporary file renamed into place).

        Parameters
        ----------
        path : path-like
            Output file.
        """
        ds = self.to_xarray()
        with atomic_write(path) as tmp:
            ds.to_netcdf(tmp, engine="scipy")

    def to_csv(self, path: str | os.PathLike[str]) -> None:
        """Write the result to a CSV file (atomically).

        Parameters
        ----------
        path : path-like
            Output file.
        """
        df = self.to_pandas()
        with atomic_write(path) as tmp:
            df.to_csv(tmp)

    @classmethod
    def from_xarray(cls, ds: xr.Dataset) -> SimulationResult:
        """Rebuild a result from :meth:`to_xarray` output (for example a NetCDF file read back).

        Parameters
        ----------
        ds : xarray.Dataset

        Returns
        -------
        SimulationResult
        """
        signals: dict[str, Array] = {}
        specs: dict[str, Signal] = {}
        for name in ds.data_vars:
            var = ds[name]
            dim = var.dims[1]
            comps = tuple(str(c) for c in ds[dim].values)
            units = tuple(u.strip() for u in str(var.attrs.get("units", "")).split(","))
            if len(units) != len(comps):
                units = ("",) * len(comps)
            specs[str(name)] = Signal(
                str(name), comps, units, str(var.attrs.get("description", ""))
            )
            signals[str(name)] = np.asarray(var.values, dtype=float)
        return cls(np.asarray(ds["time"].values, dtype=float), signals, specs, dict(ds.attrs))

    @classmethod
    def from_netcdf(cls, path: str | os.PathLike[str]) -> SimulationResult:
        """Read a result written by :meth:`to_netcdf`.

        Parameters
        ----------
        path : path-like

        Returns
        -------
        SimulationResult
        """
        import xarray as xr

        with xr.open_dataset(path, engine="scipy") as ds:
            return cls.from_xarray(ds.load())


class Recorder:
    """Preallocated log for a fixed-step loop, with decimation.

    Parameters
    ----------
    specs : sequence of Signal
        Signals to log.
    n_steps : int
        Number of loop samples that may be offered (k = 0 … n_steps − 1).
    decimation : int
        Keep every ``decimation``-th sample (k % decimation == 0).
    """

    def __init__(self, specs: Sequence[Signal], n_steps: int, decimation: int = 1) -> None:
        if decimation < 1:
            raise ValueError(f"decimation must be >= 1, got {decimation}")
        self.decimation = decimation
        n = (n_steps - 1) // decimation + 1 if n_steps > 0 else 0
        self.specs = {s.name: s for s in specs}
        self.t = np.full(n, np.nan)
        self.data = {s.name: np.full((n, s.size), np.nan) for s in specs}
        self.count = 0

    def wants(self, k: int) -> bool:
        """Whether sample ``k`` is kept."""
        return k % self.decimation == 0

    def record(self, t: float, values: Mapping[str, Any]) -> None:
        """Store one sample (call only when :meth:`wants` is true).

        Parameters
        ----------
        t : float
            Time (s).
        values : mapping
            One value per logged signal.
        """
        i = self.count
        self.t[i] = t
        for name, arr in self.data.items():
            arr[i] = values[name]
        self.count = i + 1

    def result(self, attrs: Mapping[str, Any] | None = None) -> SimulationResult:
        """The samples recorded so far as a :class:`SimulationResult`.

        Parameters
        ----------
        attrs : mapping, optional
            Metadata to attach.

        Returns
        -------
        SimulationResult
        """
        n = self.count
        return SimulationResult(
            self.t[:n].copy(),
            {k: v[:n].copy() for k, v in self.data.items()},
            dict(self.specs),
            dict(attrs or {}),
        )


class atomic_write:
    """Context manager yielding a temporary path beside ``path``, renamed onto it on success.

    A failure leaves no partial file at ``path``.

    Parameters
    ----------
    path : path-like
        Final file name.
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)

    def __enter__(self) -> str:
        fd, tmp = tempfile.mkstemp(
            prefix=f".{self.path.name}.", suffix=".tmp", dir=self.path.parent
        )
        os.close(fd)
        self.tmp = tmp
        return tmp

    def __exit__(self, exc_type: object, exc: object, tb: object) -> None:
        if exc_type is None:
            os.replace(self.tmp, self.path)
        elif os.path.exists(self.tmp):
            os.unlink(self.tmp)
