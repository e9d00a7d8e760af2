"""Running planned runs: a pure ``run_chunk`` and swappable executors (serial, processes, Dask).

``run_chunk(base, tasks, series_every, trajectories)`` is a plain top-level function of plain
data, so it can be shipped to a process pool or a Dask worker unchanged. Inside, the runs of a
chunk go through one :func:`vfoadr.engine.run_batch` call (compiled loops in parallel; a case
the loop cannot compile runs it in Python around the compiled core). Each run comes back as a
row (inputs, metrics, status) plus its e_p(t) series.
"""

from __future__ import annotations

import concurrent.futures as cf
import math
import multiprocessing
import os
import re
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import numpy as np

from ..errors import ParameterError, ScenarioError, VfoadrError

__all__ = [
    "DaskExecutor",
    "ProcessExecutor",
    "SerialExecutor",
    "check_workers",
    "cores",
    "flatten_metrics",
    "make_executor",
    "run_chunk",
]

Task = tuple[int, int, dict[str, Any], dict[str, Any]]  # index, seed, inputs, overrides


def flatten_metrics(metrics: dict[str, Any] | None) -> dict[str, float]:
    """Metrics as flat columns: ``e_p_40_50``, ..., ``sup_e_p``, ``sup_e_2pi``, freezes.

    Parameters
    ----------
    metrics : dict or None
        As in ``result.attrs["metrics"]``.

    Returns
    -------
    dict of str to float
        One column ``<metric>_<window>`` per metric of each window (the window written as
        ``40_50``, a decimal point as ``p``), then ``sup_e_p``, ``sup_e_2pi`` and
        ``freeze_after_t_off``; empty when ``metrics`` is None or empty.
    """
    out: dict[str, float] = {}
    if not metrics:
        return out
    for win, vals in metrics["window_means"].items():
        tag = win.strip("()[]").replace(", ", "_").replace(".", "p")
        for k, v in vals.items():
            out[f"{k}_{tag}"] = float(v)
    out["sup_e_p"] = float(metrics["sup"]["e_p"])
    out["sup_e_2pi"] = float(metrics["sup"]["e_2pi"])
    out["freeze_after_t_off"] = float(metrics["freeze_after_t_off"])
    return out


def _series(result: Any, every: float) -> dict[str, np.ndarray]:
    t = result.t
    if len(t) == 0:
        return {"t": t, "e_p": t, "x": t, "y": t, "z": t}
    dt = float(t[1] - t[0]) if len(t) > 1 else every
    sel = slice(None, None, max(1, round(every / dt)))
    e_p = np.linalg.norm(result["e_p"], axis=1)
    p = result["eta"][:, :3]
    return {"t": t[sel], "e_p": e_p[sel], "x": p[sel, 0], "y": p[sel, 1], "z": p[sel, 2]}


def _row(
    task: Task,
    status: str,
    reason: str | None,
    stop_time: float | None,
    engine: str,
    metrics: dict[str, Any] | None,
) -> dict[str, Any]:
    index, seed, inputs, _ = task
    row: dict[str, Any] = {
        "index": index,
        "seed": seed,
        "status": status,
        "reason": reason,
        "stop_time": stop_time,
        "engine": engine,
    }
    for k, v in inputs.items():
        row[f"in.{k}"] = v if not isinstance(v, list) else json_list(v)
    row.update(flatten_metrics(metrics))
    return row


def json_list(v: list[Any]) -> str:
    """A list input as a compact JSON string (one table cell)."""
    import json

    return json.dumps(v)


def run_chunk(
    base: dict[str, Any],
    tasks: Sequence[Task],
    series_every: float = 0.1,
    trajectories: bool = False,
) -> list[dict[str, Any]]:
    """Run a chunk of planned runs.

    Parameters
    ----------
    base : dict
        Base scenario tables.
    tasks : sequence of (index, seed, inputs, overrides)
        The planned runs (as :class:`~vfoadr.studies.plan.RunPlan` fields): ``overrides``
        (dotted keys) are applied to ``base``; ``index``, ``seed`` and ``inputs`` are copied
        into the row.
    series_every : float
        Sampling of the returned e_p(t) and position series (s).
    trajectories : bool
        Also return the decimated result (``"_result"``) for NetCDF output.

    Returns
    -------
    list of dict
        One row per task, in task order; ``"_series"`` (and ``"_result"``) hold arrays.
    """
    from ..engine import run_batch
    from ..scenarios.loader import scenario_from_dict

    rows: list[dict[str, Any] | None] = [None] * len(tasks)
    built: list[tuple[int, Any]] = []
    for j, task in enumerate(tasks):
        try:
            sc = scenario_from_dict(base, task[3], source=f"run {task[0]}")
            built.append((j, sc.build()))
        except VfoadrError as exc:
            rows[j] = _row(task, "invalid", str(exc), None, "-", None)
            rows[j]["_series"] = None  # type: ignore[index]
    if built:
        dec = max(1, min(round(series_every / b.params.h) for _, b in built))
        cases = [b.case() for _, b in built]
        br = run_batch(cases, log=True, decimation=dec)
        for k, (j, _b) in enumerate(built):
            st = br.status[k]
            res = (br.results or [])[k]
            rows[j] = _row(
                tasks[j],
                st,
                br.reasons[k],
                None if st == "completed" else float(br.stop_time[k]),
                br.engines[k],
                br.metrics[k],
            )
            rows[j]["_series"] = _series(res, series_every)  # type: ignore[index]
            if trajectories:
                rows[j]["_result"] = res  # type: ignore[index]
    return [r for r in rows if r is not None]


class SerialExecutor:
    """Runs chunks one after the other in this process, on one core."""

    name = "serial"

    def map(self, fn: Callable[..., Any], jobs: Sequence[tuple[Any, ...]]) -> Iterator[Any]:
        """Yield ``fn(*job)`` for each job, in order.

        Parameters
        ----------
        fn : callable
            The function to run, e.g. :func:`run_chunk`; called in this process, numba on
            one thread.
        jobs : sequence of tuple
            The positional arguments of each call.

        Yields
        ------
        object
            ``fn(*job)`` of each job, in the order of ``jobs``.
        """
        import numba

        old = numba.get_num_threads()
        numba.set_num_threads(1)
        try:
            for job in jobs:
                yield fn(*job)
        finally:
            numba.set_num_threads(old)

    def close(self) -> None:
        """Nothing to release."""


def cores() -> int:
    """The cores this process may run on (its CPU affinity where the platform says).

    Returns
    -------
    int
        At least 1: the size of the CPU affinity set, else ``os.cpu_count()``.
    """
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def check_workers(workers: Any) -> int | None:
    """``workers`` if it is None (the default) or an integer >= 1.

    Parameters
    ----------
    workers : object
        The value given (from a call or the command line).

    Returns
    -------
    int or None
        ``workers`` as a Python int, or None.

    Raises
    ------
    ParameterError
        Named ``workers``, for anything else (0, negative, a float, a bool, a string).
    """
    if workers is None:
        return None
    if isinstance(workers, bool) or not isinstance(workers, int | np.integer):
        raise ParameterError(
            "workers", f"must be an integer >= 1 (or left out for one per core), got {workers!r}"
        )
    if workers < 1:
        raise ParameterError(
            "workers", f"must be an integer >= 1 (or left out for one per core), got {workers}"
        )
    return int(workers)


def _set_threads(n: int) -> int:
    """Set numba's thread count to ``n`` (capped at its maximum); return the previous one."""
    import numba

    old = numba.get_num_threads()
    most = int(getattr(numba.config, "NUMBA_NUM_THREADS", n))
    numba.set_num_threads(max(1, min(n, most)))
    return int(old)


#: Seconds between two checks of a worker process's parent.
WATCH_INTERVAL = 0.5


def _watch_parent(parent: int, interval: float = WATCH_INTERVAL) -> threading.Thread:
    """Start a daemon thread that ends this process once its parent ``parent`` is gone.

    An orphan is re-parented (to init or a subreaper), so ``os.getppid()`` changes. This works
    whichever thread of the parent started the process (``prctl(PR_SET_PDEATHSIG)`` would fire
    when that *thread* ends, which can be long before the parent does).
    """

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(interval)
        os._exit(70)  # no cleanup: the parent that would receive the results is gone

    t = threading.Thread(target=watch, name="vfoadr-parent-watch", daemon=True)
    t.start()
    return t


def _init_worker(parent: int | None = None, threads: int = 1) -> None:
    """Initializer of a local worker process: watch the parent, take a share of the threads."""
    if parent is not None:
        _watch_parent(parent)
    _set_threads(threads)  # the processes share the cores: no oversubscription


class ProcessExecutor:
    """Local worker processes (one per core by default), results as they complete.

    Each worker gives numba ``max(1, cores // workers)`` threads and exits when this process
    is gone (killed), within :data:`WATCH_INTERVAL` s.

    Parameters
    ----------
    workers : int, optional
        Number of processes, >= 1 (default: the number of cores).

    Raises
    ------
    ParameterError
        When ``workers`` is not an integer >= 1.
    """

    name = "local"

    def __init__(self, workers: int | None = None) -> None:
        n = check_workers(workers) or cores()
        self.workers = n
        # spawn, not fork: forking after numba's threads started is unsafe
        self._pool = cf.ProcessPoolExecutor(
            max_workers=n,
            mp_context=multiprocessing.get_context("spawn"),
            initializer=_init_worker,
            initargs=(os.getpid(), max(1, cores() // n)),
        )
        self._futures: list[cf.Future[Any]] = []

    def map(self, fn: Callable[..., Any], jobs: Sequence[tuple[Any, ...]]) -> Iterator[Any]:
        """Yield results as the jobs complete (any order).

        Parameters
        ----------
        fn : callable
            The function to run, e.g. :func:`run_chunk`; it must be picklable (a top-level
            function).
        jobs : sequence of tuple
            The positional arguments of each call.

        Yields
        ------
        object
            ``fn(*job)`` of each job, in the order they complete; the jobs
            not yet started are cancelled when the iteration stops.
        """
        futures = [self._pool.submit(fn, *job) for job in jobs]
        self._futures.extend(futures)
        try:
            for fut in cf.as_completed(futures):
                yield fut.result()
        finally:
            for fut in futures:
                fut.cancel()

    def close(self) -> None:
        """Shut the pool down.

        With every job done the idle workers are joined (their queues released: without the
        join the interpreter's resource tracker warns of leaked semaphores at exit); after a
        stop the pool is left to end on its own, as its workers end with this process.
        """
        idle = all(f.done() for f in self._futures)
        self._pool.shutdown(wait=idle, cancel_futures=True)


def _dask_threads(host_threads: dict[str, int]) -> int:
    """The numba threads a Dask task may use: its host's cores over the threads of its workers."""
    try:
        from dask.distributed import get_worker

        w = get_worker()
        sharing = host_threads.get(w.address) or int(w.state.nthreads)
    except (ImportError, ValueError, AttributeError):
        sharing = 1
    return max(1, cores() // max(1, sharing))


def _dask_task(fn: Callable[..., Any], host_threads: dict[str, int], *job: Any) -> Any:
    """Run ``fn(*job)`` on a Dask worker with its share of numba threads, then restore them."""
    old = _set_threads(_dask_threads(host_threads))
    try:
        return fn(*job)
    finally:
        _set_threads(old)


class DaskExecutor:
    """A Dask cluster: an existing scheduler, or a local ``dask.distributed`` cluster.

    Parameters
    ----------
    address : str, optional
        Scheduler address (``tcp://host:8786``); ``None`` starts a local cluster.
    workers : int, optional
        Workers of the local cluster, >= 1 (default: the number of cores).
    timeout : float
        Seconds to wait for the scheduler to answer.

    Notes
    -----
    Each task sets numba's threads to its host's cores divided by the threads of all the
    workers on that host (``threads_per_worker`` summed), and restores them after.
    """

    name = "dask"

    def __init__(
        self, address: str | None = None, workers: int | None = None, timeout: float = 10.0
    ) -> None:
        workers = check_workers(workers)
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:
            raise ScenarioError(
                "the Dask executor needs dask.distributed: pip install 'vfoadr[study]'"
            ) from None
        self._cluster = None
        if address is None:
            self._cluster = LocalCluster(
                n_workers=workers or cores(),
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
            )
            address = self._cluster.scheduler_address
        try:
            self._client = Client(address, timeout=timeout)
        except (OSError, TimeoutError, ValueError, TypeError) as exc:
            if self._cluster is not None:
                self._cluster.close()
            raise ScenarioError(
                f"--scheduler {address}: no Dask scheduler answered within {timeout:g} s ({exc})"
            ) from None
        self.address = address

    def map(self, fn: Callable[..., Any], jobs: Sequence[tuple[Any, ...]]) -> Iterator[Any]:
        """Yield results as the jobs complete (any order).

        Parameters
        ----------
        fn : callable
            The function to run, e.g. :func:`run_chunk`; it must be picklable (a top-level
            function).
        jobs : sequence of tuple
            The positional arguments of each call.

        Yields
        ------
        object
            ``fn(*job)`` of each job, in the order they complete; the tasks
            not yet done are cancelled when the iteration stops.
        """
        from dask.distributed import as_completed

        host_threads = self.host_threads()
        futures = [
            self._client.submit(_dask_task, fn, host_threads, *job, pure=False) for job in jobs
        ]
        try:
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            for fut in futures:
                fut.cancel()

    def host_threads(self) -> dict[str, int]:
        """For each worker (address): the threads of all the workers on its host.

        Returns
        -------
        dict of str to int
            Worker address -> the sum of ``nthreads`` over the workers of the scheduler on
            the same host.
        """
        try:
            info = self._client.scheduler_info(n_workers=-1)
        except TypeError:  # distributed before n_workers (all workers listed then)
            info = self._client.scheduler_info()
        workers = info.get("workers", {})
        per_host: dict[str, int] = {}
        for w in workers.values():
            host = str(w.get("host", ""))
            per_host[host] = per_host.get(host, 0) + int(w.get("nthreads", 1) or 1)
        return {a: per_host[str(w.get("host", ""))] for a, w in workers.items()}

    def close(self) -> None:
        """Close the client (and the local cluster it started)."""
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


_ADDRESS = re.compile(
    r"(?:(?:tcp|tls|ws|wss|ucx)://)?(?:[A-Za-z0-9](?:[A-Za-z0-9.-]{0,252})|\[[0-9A-Fa-f:.]+\])"
    r":(\d{1,5})"
)


def check_scheduler_address(address: str) -> None:
    """Refuse a malformed Dask scheduler address in one line (before Dask is imported).

    Parameters
    ----------
    address : str
        ``[tcp|tls|ws|wss|ucx://]HOST:PORT``, HOST a name, an IPv4 or a bracketed IPv6 address.

    Raises
    ------
    ScenarioError
    """
    m = _ADDRESS.fullmatch(address)
    if m is None or not 1 <= int(m.group(1)) <= 65535:
        shown = address if len(address) <= 60 else address[:57] + "..."
        raise ScenarioError(
            f"--scheduler {shown!r}: not a scheduler address; give [tcp://]HOST:PORT "
            "(PORT 1-65535), e.g. tcp://127.0.0.1:8786"
        )


def make_executor(
    kind: str, *, scheduler: str | None = None, workers: int | None = None, timeout: float = 10.0
) -> Any:
    """An executor by name: ``serial``, ``local`` (processes) or ``dask``.

    Parameters
    ----------
    kind : str
        ``serial``, ``local`` or ``dask`` (ignored when ``scheduler`` is given).
    scheduler : str, optional
        Dask scheduler address (implies ``dask``).
    workers : int, optional
        Processes (``local``) or local Dask workers, an integer >= 1; None (the default): one
        per core.
    timeout : float
        Dask connection timeout (s), > 0 and <= 1e6 (default 10).

    Returns
    -------
    SerialExecutor or ProcessExecutor or DaskExecutor
        A started executor; call its ``close()`` when done.

    Raises
    ------
    ParameterError
        When ``workers`` is not None or an integer >= 1, or ``timeout`` is not in (0, 1e6].
    ScenarioError
        For an unknown ``kind``, a malformed scheduler address, Dask not installed, or when
        the Dask scheduler does not answer.
    """
    workers = check_workers(workers)
    if isinstance(timeout, bool) or not (
        isinstance(timeout, int | float) and math.isfinite(timeout) and 0 < timeout <= 1e6
    ):
        raise ParameterError(
            "timeout", f"must be a number of seconds > 0 and <= 1e6, got {timeout!r}"
        )
    if scheduler is not None:
        check_scheduler_address(scheduler)
        kind = "dask"
    if kind == "serial":
        return SerialExecutor()
    if kind == "local":
        return ProcessExecutor(workers)
    if kind == "dask":
        return DaskExecutor(scheduler, workers, timeout)
    raise ScenarioError(f"executor: unknown executor {kind!r}; choose serial, local or dask")
