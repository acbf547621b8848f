"""Parallel work, once: the worker count rule, one start method, one worker initialiser, one ``map_tasks``.

* :func:`worker_count`: ``None`` -> the cores this process may use; an
  integer >= 1 as given; anything else is an error (``--jobs 0`` does not
  mean "all cores" and ``-2`` does not mean "serial").
* :data:`START_METHOD` = ``"spawn"``: a worker forked from a process whose
  threads (numba, OpenBLAS, Exudyn, a test runner) hold locks can deadlock
  (the validation's video task hung in EGL set-up that way). The one
  exception forks from a fork server, a fresh single-threaded interpreter
  that only imported a given module (:func:`warm_context`).
* :func:`worker_init`: every worker process uses one BLAS thread (the
  matrices are small and every core already runs a worker; OpenBLAS
  threading made the Exudyn eigenvalue solves ~100x slower on 2 cores) and
  ignores SIGINT: Ctrl-C reaches the whole process group, and the parent,
  not each worker, decides what an interrupt means.
* :func:`map_tasks` runs ``fn`` over items in this process, in a process
  pool, or on anything with the ``concurrent.futures.Executor`` interface
  (a Dask cluster through ``Client.get_executor()``). On an interrupt
  (KeyboardInterrupt, or SIGTERM turned into one by the CLI) it cancels the
  queued items, terminates the pool's processes at once and re-raises:
  what finished is kept (tasks write their results atomically), nothing
  waits for a running task.
* :class:`WorkerPool`: workers kept for several rounds of :meth:`WorkerPool.map`
  (the levels of a flood, then its boundaries), local processes or a Dask
  cluster, with read-only objects (a model, a flooded map) sent to each
  worker once (:meth:`WorkerPool.share`, read back in the task by
  :func:`shared`) rather than with every task.
"""

from __future__ import annotations

import itertools
import math
import multiprocessing
import numbers
import os
import pickle
import shutil
import signal
import tempfile
import threading
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from concurrent.futures import Executor, FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

__all__ = ["START_METHOD", "available_cores", "worker_count", "one_blas_thread", "worker_init", "process_pool",
           "terminate_pool",
           "map_tasks", "submit_task", "task_result", "WorkerDied", "SchedulerError", "connect_scheduler", "WorkerPool",
           "shared", "warm_context"]

START_METHOD = "spawn"


class WorkerDied(RuntimeError):
    """A worker process ended without finishing its task (killed, out of memory)."""


_POOL_BROKEN = ("the worker pool is not usable: one of its processes died earlier (killed or out of memory); "
                "finished tasks are kept: rerun to resume")
_START_FAILED = ("the worker processes exited while starting (their error is printed above); in a script, run the "
                 "code that starts workers under `if __name__ == \"__main__\":`, or use one process")
_TASK_LOST = ("a worker process died before finishing its task (killed or out of memory); finished tasks are "
              "kept: rerun to resume")


def submit_task(executor: Executor, fn: Callable[..., Any], *args: Any) -> Future:
    """``executor.submit(fn, *args)``; a pool broken by a dead worker raises a one-line :class:`WorkerDied`."""
    try:
        return executor.submit(fn, *args)
    except BrokenProcessPool:
        raise WorkerDied(_POOL_BROKEN) from None


def task_result(future: Future) -> Any:
    """``future.result()``; a task lost with its worker process raises a one-line :class:`WorkerDied`."""
    try:
        return future.result()
    except BrokenProcessPool:
        raise WorkerDied(_TASK_LOST) from None


class SchedulerError(ConnectionError):
    """The Dask scheduler cannot be reached (or its address is malformed)."""


def available_cores() -> int:
    """Cores this process may run on (its CPU affinity), at least 1."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


def worker_count(jobs: int | None, option: str = "--jobs") -> int:
    """The worker count rule: ``None`` -> :func:`available_cores`; ``jobs >= 1`` -> ``jobs``; else an error."""
    if jobs is None:
        return available_cores()
    if isinstance(jobs, bool) or not isinstance(jobs, numbers.Integral):
        raise ValueError(f"{option} must be a whole number >= 1, got {jobs!r}")
    jobs = int(jobs)
    if jobs < 1:
        raise ValueError(f"{option} must be >= 1 (1 = in this process), got {jobs}; leave it out for all "
                         f"{available_cores()} cores")
    return jobs


_BLAS_LIMIT = None


def one_blas_thread():
    """Limit BLAS/OpenMP pools to one thread (a ``threadpoolctl`` limiter; also usable as a context manager).

    Used by :func:`worker_init` for pool workers and around each task that
    may run where no initialiser ran (a Dask worker, this process).
    """
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=1)


def worker_init(initializer: Callable[..., None] | None = None, *initargs: Any) -> None:
    """Initialiser of every worker process: one BLAS thread, SIGINT ignored, then ``initializer(*initargs)``."""
    global _BLAS_LIMIT
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _BLAS_LIMIT = one_blas_thread()
    if initializer is not None:
        initializer(*initargs)


def process_pool(workers: int, initializer: Callable[..., None] | None = None,
                 initargs: Sequence[Any] = (), *, context=None) -> ProcessPoolExecutor:
    """A process pool with :data:`START_METHOD` (or the multiprocessing ``context`` given) and
    :func:`worker_init` (plus ``initializer``)."""
    ctx = context if context is not None else multiprocessing.get_context(START_METHOD)
    return ProcessPoolExecutor(max_workers=int(workers), mp_context=ctx, initializer=worker_init,
                               initargs=(initializer, *initargs))


def warm_context(module: str):
    """A multiprocessing context whose processes start with ``module`` already imported, or None.

    A fork server (a fresh, single-threaded interpreter: none of the caller's threads or locks) imports
    ``module`` once, e.g. one that loads compiled kernels at import, and forks every worker from itself, so
    the workers start in milliseconds instead of importing and loading for seconds each. None where fork
    servers do not exist (Windows): use :data:`START_METHOD` and warm each worker instead.
    """
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return None
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload([module])
    return ctx


def terminate_pool(pool: Executor) -> None:
    """Stop ``pool`` now: cancel queued work and (process pools) terminate the worker processes."""
    procs = list((pool._processes or {}).values()) if isinstance(pool, ProcessPoolExecutor) else []
    for p in procs:
        try:
            p.terminate()
        except Exception:  # noqa: BLE001 - already gone
            pass
    try:
        pool.shutdown(wait=False, cancel_futures=True)
    except TypeError:    # an executor without cancel_futures
        pool.shutdown(wait=False)
    for p in procs:
        p.join(timeout=2.0)
        if p.is_alive():
            p.kill()


def map_tasks(fn: Callable[..., Any], items: Iterable[Any], executor: Executor | int | str | None = "serial", *,
              on_result: Callable[[int, Any], None] | None = None, star: bool = False,
              initializer: Callable[[], None] | None = None) -> list[Any]:
    """``[fn(item) for item in items]`` in item order, serially or in parallel.

    ``executor``: ``"serial"``/``None``/``1`` (this process), an integer > 1
    (a :func:`process_pool` of that size, created and stopped here), or an
    ``Executor`` the caller owns (a pool, ``dask.distributed.Client.get_executor()``).
    ``on_result(index, result)`` is called as each item finishes (in
    completion order). ``star``: call ``fn(*item)``. ``initializer``: run
    once in each worker of a pool created here, or once in this process
    when serial (not for a caller-owned executor).
    On KeyboardInterrupt the queued items are cancelled; a pool created
    here is terminated at once (a caller-owned one is the caller's to stop,
    see :func:`terminate_pool`).
    """
    items = list(items)
    call = (lambda it: fn(*it)) if star else fn
    results: list[Any] = [None] * len(items)
    if executor in (None, "serial", 1) or len(items) == 0:
        if initializer is not None and items:
            initializer()
        for i, it in enumerate(items):
            results[i] = call(it)
            if on_result is not None:
                on_result(i, results[i])
        return results
    own = None
    if isinstance(executor, int):
        executor = own = process_pool(min(int(executor), len(items)), initializer)
    futs = {}
    try:
        for i, it in enumerate(items):
            futs[submit_task(executor, fn, *it) if star else submit_task(executor, fn, it)] = i
        pending = set(futs)
        while pending:
            # a timeout so that a signal handler runs promptly in this (main) thread
            done, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
            for f in done:
                i = futs[f]
                results[i] = task_result(f)
                if on_result is not None:
                    on_result(i, results[i])
    except BaseException:
        for f in futs:
            f.cancel()
        if own is not None:
            terminate_pool(own)
            own = None
        raise
    finally:
        if own is not None:
            own.shutdown(wait=True)
    return results


def connect_scheduler(scheduler: str, timeout_s: float = 10.0):
    """Connect to the Dask scheduler at ``scheduler`` (``tcp://HOST:PORT``) within ``timeout_s`` seconds.

    Raises a one-line :class:`SchedulerError` (naming the address and what to
    do) if the address is malformed or nothing answers in time.
    """
    if not isinstance(scheduler, str) or "://" not in scheduler or not scheduler.split("://", 1)[1]:
        raise SchedulerError(f"--scheduler {scheduler!r}: expected an address like tcp://HOST:PORT")
    if not (timeout_s > 0 and math.isfinite(timeout_s)):
        raise SchedulerError(f"--scheduler-timeout must be a positive number of seconds, got {timeout_s!r}")
    from dask.distributed import Client

    try:
        return Client(scheduler, timeout=timeout_s, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise SchedulerError(f"cannot reach the Dask scheduler at {scheduler} within {timeout_s:g} s "
                           f"({type(exc).__name__}); start it (dask scheduler) or check --scheduler "
                           "and --scheduler-timeout") from None


# --------------------------------------------------------------------------- #
# Pools kept for several rounds, with objects shared once per worker
# --------------------------------------------------------------------------- #
@dataclass(frozen=True)
class _SharedFile:
    """A shared object pickled to a file: each worker process loads it once (by ``token``)."""

    path: str
    token: str


_SHARED_CACHE: dict[str, Any] = {}
_SHARED_KEEP = 4          # objects kept per worker process (a map needs two: the model and the flooded state)
_SHARED_TOKENS = itertools.count()


def shared(ref: Any) -> Any:
    """Inside a task: the object :meth:`WorkerPool.share` returned ``ref`` for (``ref`` itself otherwise).

    A local pool's objects are read from their file once per process and kept; a Dask cluster has already
    put the scattered object in the argument. The first call in a process that no :func:`worker_init` ran in
    (a Dask worker) also limits BLAS to one thread there, for good.
    """
    global _BLAS_LIMIT
    if _BLAS_LIMIT is None and multiprocessing.parent_process() is not None:
        _BLAS_LIMIT = one_blas_thread()
    if not isinstance(ref, _SharedFile):
        return ref
    if ref.token in _SHARED_CACHE:
        return _SHARED_CACHE[ref.token]
    with open(ref.path, "rb") as f:
        obj = pickle.load(f)
    while len(_SHARED_CACHE) >= _SHARED_KEEP:      # the oldest first (dicts keep insertion order)
        del _SHARED_CACHE[next(iter(_SHARED_CACHE))]
    _SHARED_CACHE[ref.token] = obj
    return obj


def _warm(fn: Callable[[], Any] | None) -> None:
    if fn is not None:
        fn()


class WorkerPool:
    """Workers kept for several rounds of :meth:`map`: local processes, or a Dask cluster.

    ``WorkerPool(n)``: ``n`` local processes (:func:`process_pool`; ``n = 1``: this process, no pool).
    ``WorkerPool(client=c)``: the workers of the ``dask.distributed.Client`` ``c``, each running ``warm`` (a
    picklable function without arguments, e.g. one that loads compiled kernels) at once. Local workers start
    at once, from a thread, so the caller goes on working meanwhile (:meth:`ready` tells when they can take
    tasks): forked from a fork server that imported ``warm_module`` (:func:`warm_context`), or, where there
    is none, spawned and each running ``warm``. :meth:`share` sends a read-only object to every worker once; tasks take the returned
    reference as an argument and read the object with :func:`shared`. A context manager (closes, or on an
    exception terminates, the local processes).
    """

    def __init__(self, workers: int = 1, *, client: Any = None, warm: Callable[[], Any] | None = None,
                 warm_module: str | None = None) -> None:
        self.client = client
        self._dir: str | None = None
        self._warming: list = []
        self._starter: threading.Thread | None = None
        self._local = None
        self._started = int(workers) <= 1 or client is not None     # local workers: once they ran a first task
        if client is not None:
            addresses = list(client.scheduler_info().get("workers", {}))
            self.size = max(1, len(addresses))
            self.executor: Executor | str = client.get_executor(pure=False)
            if warm is not None:      # each worker loads what it needs now, not in the middle of the first round
                self._warming = [client.submit(_warm, warm, pure=False, workers=[a], allow_other_workers=False)
                                 for a in addresses]
        elif int(workers) > 1:
            self.size = int(workers)
            ctx = warm_context(warm_module) if warm_module is not None else None
            self._local = process_pool(self.size, context=ctx)
            self.executor = self._local
            # start every process now (they start on demand otherwise), from a thread: the fork server's first
            # start waits for its import, and spawned workers take seconds each
            task = None if ctx is not None else warm
            self._starter = threading.Thread(target=self._start, args=(task,), daemon=True,
                                             name="cpr_sim-pool-start")
            self._starter.start()
        else:
            self.size = 1
            self.executor = "serial"

    def _start(self, warm: Callable[[], Any] | None) -> None:
        try:
            self._warming = [self._local.submit(_warm, warm) for _ in range(self.size)]
        except RuntimeError:        # shut down before it started (an interrupt)
            self._warming = []

    @property
    def parallel(self) -> bool:
        """True unless the tasks run in this process."""
        return self.executor != "serial"

    def ready(self) -> bool:
        """True once every worker has started (and run ``warm``): until then a caller with small tasks may rather
        do them itself than wait."""
        if self._starter is not None:
            if self._starter.is_alive():
                return False
            self._starter = None
        if self._warming and all(f.done() for f in self._warming):
            if not self._ran_a_task():
                raise WorkerDied(_START_FAILED)
            self._warming = []
        return not self._warming

    def pids(self) -> list[int]:
        """The process ids of the local worker processes running now ([] on a Dask cluster or in this process)."""
        if self._local is None:
            return []
        return [p.pid for p in list((self._local._processes or {}).values()) if p.is_alive()]

    def _ran_a_task(self) -> bool:
        """Has a worker process of this pool finished a task (its start-up one)?"""
        if not self._started:
            self._started = any(f.done() and not f.cancelled() and f.exception() is None for f in self._warming)
        return self._started

    def _broken(self, exc: WorkerDied) -> WorkerDied:
        """The error for a pool that broke: a start-up failure if no worker process ever finished a task."""
        self._join_starter()
        return exc if self._ran_a_task() else WorkerDied(_START_FAILED)

    def map(self, fn: Callable[..., Any], items: Iterable[Any], *, star: bool = False,
            on_result: Callable[[int, Any], None] | None = None) -> list[Any]:
        """``[fn(item) for item in items]`` in item order on this pool's workers (:func:`map_tasks`, so a dead
        worker raises a one-line :class:`WorkerDied`; ``star``: ``fn(*item)``, ``on_result(index, result)`` as
        each finishes)."""
        try:
            return map_tasks(fn, items, self.executor, star=star, on_result=on_result)
        except WorkerDied as exc:
            raise self._broken(exc) from None

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future:
        """``fn(*args)`` on one of this pool's workers, as a ``concurrent.futures.Future`` (read it with
        :meth:`result`: a dead worker raises a one-line :class:`WorkerDied`, here or there)."""
        if not self.parallel:
            raise RuntimeError("WorkerPool.submit needs worker processes or a Dask cluster (this pool has none)")
        try:
            return submit_task(self.executor, fn, *args)
        except WorkerDied as exc:
            raise self._broken(exc) from None

    def result(self, future: Future) -> Any:
        """The result of a task from :meth:`submit` (:func:`task_result`, with the start-up failure told apart)."""
        try:
            return task_result(future)
        except WorkerDied as exc:
            raise self._broken(exc) from None

    def share(self, obj: Any) -> Any:
        """A reference to ``obj`` for the tasks of this pool (:func:`shared` reads it in the task)."""
        if self.client is not None:
            return self.client.scatter(obj, broadcast=True, hash=False)
        if not self.parallel:
            return obj
        if self._dir is None:
            self._dir = tempfile.mkdtemp(prefix="cpr_sim_shared_")
        token = f"{os.getpid()}-{id(self)}-{next(_SHARED_TOKENS)}"
        path = os.path.join(self._dir, token + ".pkl")
        with open(path, "wb") as f:
            pickle.dump(obj, f, protocol=pickle.HIGHEST_PROTOCOL)
        return _SharedFile(path, token)

    def terminate(self) -> None:
        """Stop the local processes now (an interrupt); a Dask cluster is the caller's."""
        self._join_starter()
        if self._local is not None:
            terminate_pool(self._local)
            self._local = None
        self._cleanup()

    def close(self) -> None:
        """Shut the local processes down (waiting for them) and delete the shared files."""
        self._join_starter()
        if self._local is not None:
            self._local.shutdown(wait=True)
            self._local = None
        self._cleanup()

    def _join_starter(self) -> None:
        if self._starter is not None:
            self._starter.join()
            self._starter = None

    def _cleanup(self) -> None:
        if self._dir is not None:
            shutil.rmtree(self._dir, ignore_errors=True)
            self._dir = None

    def __enter__(self) -> "WorkerPool":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is not None:
            self.terminate()
        else:
            self.close()
