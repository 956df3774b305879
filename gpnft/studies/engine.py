"""Where study tasks run: in this process, on a local Dask cluster, or on an existing scheduler.

A task is a module-level gpnft function of plain values (config text, overrides, a seed)
returning plain values, so Dask can ship it to any worker with gpnft installed, and its
result does not depend on where it ran: every task runs with single-threaded BLAS (as Dask's
nannies set it anyway), so a sum is added up in the same order in this process and on a worker.

- ``Engine(jobs=1)``: one task after the other in this process.
- ``Engine(jobs=J)``, J > 1: a ``distributed.LocalCluster`` of J worker processes with one
  thread each (MuJoCo and scikit-learn hold the GIL for most of a task).
- ``Engine(scheduler="tcp://host:8786")``: an existing Dask scheduler and whatever workers
  joined it (``dask scheduler``, ``dask worker ADDRESS``, or dask-jobqueue on a cluster).

Results come back as tasks complete. A task that the engine could not run (its worker died
three times, gpnft missing on a worker) comes back as a :class:`TaskFailure` with the reason.
"""

from __future__ import annotations

import logging
import signal
import threading
import uuid
from collections.abc import Callable, Hashable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from ..errors import GpnftError, describe_exception

CONNECT_TIMEOUT = "20s"


@dataclass(frozen=True)
class TaskFailure:
    """A task the engine could not run to its end, with the reason (one line)."""

    reason: str


def call_single_threaded(fn: Callable, *args: Any) -> Any:
    """``fn(*args)`` with BLAS/OpenMP pools limited to one thread (the same arithmetic everywhere)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        return fn(*args)


def worker_info() -> dict:
    """Versions a worker runs (its results are comparable with ours only if they match)."""
    import mujoco
    import numpy
    import sklearn

    from ..versions import __version__

    return {"gpnft": __version__, "mujoco": mujoco.__version__, "numpy": numpy.__version__, "scikit-learn": sklearn.__version__}


@contextmanager
def _sigint_deferred() -> Iterator[list]:
    """Hold Ctrl-C back while a cluster starts (a half-started one cannot be shut down cleanly);
    the caller checks the yielded list and raises KeyboardInterrupt itself."""
    hits: list = []
    if threading.current_thread() is not threading.main_thread():
        yield hits
        return
    previous = signal.signal(signal.SIGINT, lambda signum, frame: hits.append(signum))
    try:
        yield hits
    finally:
        signal.signal(signal.SIGINT, previous)


class Engine:
    """Run tasks serially, on a local Dask cluster or on a Dask scheduler; a context manager."""

    def __init__(
        self,
        jobs: int = 1,
        scheduler: str | None = None,
        log: Callable[[str], None] = print,
        connect_timeout: str = CONNECT_TIMEOUT,
    ):
        if jobs < 1:
            raise GpnftError(f"-j/--jobs: must be >= 1, got {jobs}")
        self.jobs = jobs
        self.scheduler = scheduler
        self.log = log
        self.connect_timeout = connect_timeout
        self.client = None
        self.cluster = None
        self._pending: list = []
        self._log_levels: dict[str, int] = {}
        self._tag = uuid.uuid4().hex[:8]

    # ---- lifetime

    def __enter__(self) -> Engine:
        if self.scheduler is None and self.jobs == 1:
            return self
        import dask
        from distributed import Client, LocalCluster

        self._quiet_dask()
        try:
            with _sigint_deferred() as interrupted:
                self._start(Client, LocalCluster, dask)
            if interrupted:
                raise KeyboardInterrupt
        except BaseException:
            self.close()
            raise
        return self

    def _start(self, Client, LocalCluster, dask) -> None:
        if self.scheduler is not None:
            from distributed.comm.addressing import get_address_host_port

            try:  # before Client(): one that fails on a malformed address hangs for 40 s at exit
                get_address_host_port(self.scheduler)
            except ValueError as exc:
                raise GpnftError(f"--scheduler {self.scheduler}: not an address like tcp://host:8786 ({exc})") from None
            try:
                self.client = Client(self.scheduler, timeout=self.connect_timeout, set_as_default=False)
            except (OSError, TimeoutError, ValueError) as exc:
                raise GpnftError(f"--scheduler {self.scheduler}: cannot connect ({describe_exception(exc)})") from None
            self._check_workers()
            return
        # one task per worker at a time: tasks are long, and a worker that dies takes only its own
        with dask.config.set({"distributed.scheduler.worker-saturation": 1.0}):
            self.cluster = LocalCluster(
                n_workers=self.jobs,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",  # the HTTP server always starts; any free port
                silence_logs=logging.ERROR,
            )
        self.client = Client(self.cluster, set_as_default=False)

    def __exit__(self, *exc_info) -> None:
        self.close()

    def close(self) -> None:
        """Cancel what is still queued and shut down the client and a local cluster (a Ctrl-C
        meanwhile is ignored: the shutdown is bounded by its timeouts)."""
        with _sigint_deferred():
            self._close()

    def _close(self) -> None:
        try:
            if self.client is not None:
                if self._pending:
                    try:
                        self.client.cancel(self._pending, force=True)
                    except Exception:  # the scheduler may already be gone
                        pass
                self.client.close(timeout=10)
            if self.cluster is not None:
                self.cluster.close(timeout=20)
        finally:
            self._pending = []
            self.client = self.cluster = None
            for name, level in self._log_levels.items():
                logging.getLogger(name).setLevel(level)
            self._log_levels = {}

    def _quiet_dask(self) -> None:
        for name in ("distributed", "tornado"):
            logger = logging.getLogger(name)
            self._log_levels[name] = logger.level
            logger.setLevel(logging.CRITICAL)  # failures come back as TaskFailure results

    def _check_workers(self) -> None:
        import importlib.util

        workers = self.client.scheduler_info(n_workers=-1).get("workers", {})
        if not workers:
            self.log(f"{self.scheduler}: no workers yet; tasks wait until one joins")
            return
        try:
            found = self.client.run(importlib.util.find_spec, "gpnft")
            missing = [w for w, spec in found.items() if spec is None]
            if missing:
                raise GpnftError(f"worker {missing[0]} cannot import gpnft: install gpnft where the workers run")
            theirs = self.client.run(worker_info)
        except GpnftError:
            raise
        except Exception as exc:  # whatever a remote worker raised
            raise GpnftError(f"--scheduler {self.scheduler}: the workers cannot run gpnft ({describe_exception(exc)})") from None
        ours = worker_info()
        for addr, info in theirs.items():
            if info != ours:
                diff = ", ".join(f"{k} {info.get(k)} (here {v})" for k, v in ours.items() if info.get(k) != v)
                self.log(f"warning: worker {addr} runs {diff}; its numbers may differ from a local run")

    @property
    def description(self) -> str:
        if self.client is None:
            return "in this process"
        n = len(self.client.scheduler_info(n_workers=-1).get("workers", {}))
        if self.cluster is not None:
            return f"on a local Dask cluster of {n} worker processes"
        return f"on the Dask scheduler {self.scheduler} ({n} workers now)"

    # ---- running

    def map_unordered(self, fn: Callable, tasks: dict[Hashable, tuple]) -> Iterator[tuple[Hashable, Any]]:
        """Run ``fn(*args)`` for every ``key: args``; yield ``(key, result)`` as each one completes.

        ``result`` is a :class:`TaskFailure` when the engine could not run the task.
        """
        if self.client is None:
            for key, args in tasks.items():
                yield key, call_single_threaded(fn, *args)
            return
        from distributed import as_completed

        names = {f"gpnft-{fn.__name__}-{self._tag}-{i}": key for i, key in enumerate(tasks)}
        columns = list(zip(*tasks.values(), strict=True)) if tasks else []
        # one submission, so the scheduler sees the whole group and queues it (one task per worker thread)
        futures = self.client.map(call_single_threaded, [fn] * len(tasks), *columns, key=list(names), pure=False)
        keys = {f.key: names[f.key] for f in futures}
        self._pending.extend(futures)
        for fut in as_completed(list(self._pending), loop=self.client.loop):
            try:
                result = fut.result()
            except Exception as exc:  # a worker died, or an import failed there
                result = TaskFailure(describe_exception(exc))
            self._pending.remove(fut)
            fut.release()
            yield keys[fut.key], result
