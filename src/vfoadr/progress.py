"""Progress reporting injected into long computations (the library itself never prints)."""

from __future__ import annotations

from typing import Protocol

__all__ = ["NoProgress", "ProgressMeter", "TqdmProgress"]


class ProgressMeter(Protocol):
    """What a long computation reports to: ``start(total)``, ``update(done)``, ``close()``."""

    def start(self, total: int, description: str = "") -> None:
        """Begin a computation of ``total`` units.

        Parameters
        ----------
        total : int
            Number of units the computation will finish (steps, runs).
        description : str
            Short label of the computation (default empty).
        """

    def update(self, done: int) -> None:
        """``done`` units are finished in all (absolute, not an increment).

        Parameters
        ----------
        done : int
            Units finished so far, from 0 to ``total``.
        """

    def close(self) -> None:
        """The computation ended (normally or not)."""


class NoProgress:
    """A progress meter that shows nothing (the default)."""

    def start(self, total: int, description: str = "") -> None:
        """Ignore.

        Parameters
        ----------
        total : int
            Number of units (ignored).
        description : str
            Label (ignored).
        """

    def update(self, done: int) -> None:
        """Ignore.

        Parameters
        ----------
        done : int
            Units finished so far (ignored).
        """

    def close(self) -> None:
        """Ignore."""


class TqdmProgress:
    """A progress bar on the terminal via ``tqdm`` (disabled automatically when not a TTY).

    Parameters
    ----------
    unit : str
        Unit label of the bar.
    disable : bool or None
        ``None`` disables the bar when standard error is not a terminal (CI, pipes).
    """

    def __init__(self, unit: str = "step", disable: bool | None = None) -> None:
        self._unit = unit
        self._disable = disable
        self._bar = None
        self._last = 0

    def start(self, total: int, description: str = "") -> None:
        """Open the bar.

        Parameters
        ----------
        total : int
            Number of units; the length of the bar.
        description : str
            Text shown before the bar (default empty).
        """
        from tqdm.auto import tqdm

        self._bar = tqdm(
            total=total, desc=description, unit=self._unit, disable=self._disable, leave=False
        )
        self._last = 0

    def update(self, done: int) -> None:
        """Advance the bar to ``done``.

        Parameters
        ----------
        done : int
            Units finished so far (absolute); ignored before :meth:`start`.
        """
        if self._bar is not None:
            self._bar.update(done - self._last)
            self._last = done

    def close(self) -> None:
        """Close the bar."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
