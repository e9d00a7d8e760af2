"""A study's folder: its definition, one durable record per finished run, and the reductions.

Layout::

    study.json              the spec, the resolved base scenario and the fingerprint
    runs/run_000012.npz     e_p(t) and position series of run 12 (written first)
    runs/run_000012.json    the row of run 12: inputs, metrics, status (written last: the
                            marker that the run is done)
    trajectories/run_000012.nc   optional decimated trajectories
    runs.parquet, runs.csv, summary.json, summary.txt, fig_*.png   the reduction

Every file is written to a temporary name and renamed into place, so a killed process leaves
either a whole record or none.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from .._json import finite_or_none
from ..errors import ScenarioError
from .plan import StudyPlan

__all__ = ["StudyStore"]

FORMAT = 1


def _atomic_bytes(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


class StudyStore:
    """The folder of one study.

    Parameters
    ----------
    root : path-like
        The folder.
    """

    def __init__(self, root: str | os.PathLike[str]) -> None:
        self.root = Path(root)
        self.runs_dir = self.root / "runs"

    # -- definition -------------------------------------------------------------------------
    def initialise(self, plan: StudyPlan) -> bool:
        """Create the folder for ``plan``, or check that it already holds the same study.

        Parameters
        ----------
        plan : StudyPlan

        Returns
        -------
        bool
            True when the folder already held this study (a resume).

        Raises
        ------
        ScenarioError
            When the folder holds something else: another study, or files vfoadr did not
            write. Nothing in it is touched then.
        """
        meta = self.root / "study.json"
        if meta.is_file():
            old = json.loads(meta.read_text("utf-8"))
            if old.get("fingerprint") != plan.fingerprint:
                raise ScenarioError(
                    f"{self.root}: holds a different study ({old.get('name')!r}, fingerprint "
                    f"{old.get('fingerprint')}); choose another --out or resume that one with "
                    f"`vfoadr study resume {self.root}`"
                )
            return True
        if self.root.exists() and any(self.root.iterdir()):
            raise ScenarioError(
                f"{self.root}: exists and is not a vfoadr study folder; refusing to write into it"
            )
        self.runs_dir.mkdir(parents=True, exist_ok=True)
        doc = {
            "format": FORMAT,
            "name": plan.spec.study.name,
            "fingerprint": plan.fingerprint,
            "spec": plan.spec.model_dump(mode="json"),
            "base": plan.base,
        }
        _atomic_bytes(meta, (json.dumps(finite_or_none(doc), indent=2) + "\n").encode())
        return False

    def load_definition(self) -> dict[str, Any]:
        """The ``study.json`` of an existing study folder."""
        meta = self.root / "study.json"
        if not meta.is_file():
            raise ScenarioError(f"{self.root}: not a study folder (no study.json)")
        return json.loads(meta.read_text("utf-8"))

    # -- runs -------------------------------------------------------------------------------
    def _stem(self, index: int) -> Path:
        return self.runs_dir / f"run_{index:06d}"

    def done(self) -> set[int]:
        """Indices of the runs whose record is complete."""
        if not self.runs_dir.is_dir():
            return set()
        return {int(p.stem[4:]) for p in self.runs_dir.glob("run_*.json")}

    def write_run(self, row: dict[str, Any]) -> None:
        """Persist one finished run (series first, then the row that marks it done)."""
        stem = self._stem(int(row["index"]))
        series = row.pop("_series", None)
        result = row.pop("_result", None)
        if series is not None:
            import io

            buf = io.BytesIO()
            np.savez(buf, **series)
            _atomic_bytes(stem.with_suffix(".npz"), buf.getvalue())
        if result is not None:
            traj = self.root / "trajectories"
            traj.mkdir(exist_ok=True)
            result.to_netcdf(traj / f"{stem.name}.nc")
        _atomic_bytes(stem.with_suffix(".json"), json.dumps(finite_or_none(row)).encode())

    def rows(self) -> list[dict[str, Any]]:
        """All finished rows, sorted by index."""
        out = [json.loads(p.read_text("utf-8")) for p in sorted(self.runs_dir.glob("run_*.json"))]
        return sorted(out, key=lambda r: r["index"])

    def series(self, index: int) -> dict[str, np.ndarray] | None:
        """The saved series of run ``index``, if any."""
        f = self._stem(index).with_suffix(".npz")
        if not f.is_file():
            return None
        with np.load(f) as z:
            return {k: z[k] for k in z.files}
