"""Where the episodes run: in this process, in a local process pool, or on Dask.

All three executors take the same module-level runner (``engine.run_spec``) and the
same picklable specs, and yield one ``EpisodeRecord`` per spec in completion order;
``map_episodes`` is the single entry point. None of them changes what an episode
computes (each episode carries its own seed and builds its own world, lidar and
controller), so the results are identical whichever executor ran them once sorted by
``spec.index``.

* ``SerialExecutor``: a plain loop, for ``--jobs 1`` and for debugging.
* ``ProcessPoolEpisodeExecutor``: the standard library's
  ``concurrent.futures.ProcessPoolExecutor`` (``--jobs J``, default all cores), kept
  between calls until ``close``.
* ``DaskEpisodeExecutor``: a ``distributed.Client`` on an existing scheduler
  (``--scheduler tcp://host:8786``), or on a ``LocalCluster`` bound to 127.0.0.1
  (``--scheduler local``). Workers of a remote cluster need wallfollow installed, and
  a world given as a path must exist at that path on the workers.

Pool workers die with the process that started them: each one asks the kernel for
SIGKILL when its parent dies (Linux ``prctl(PR_SET_PDEATHSIG)``) and checks at start
that its parent is still the one that made the pool, so a ``kill -9`` of the bench
leaves no worker running. They ignore SIGINT: a Ctrl-C reaches the whole process group,
and only the parent handles it (it ends the workers and keeps the finished episodes).

A runner that raises inside a worker (it should not: ``run_spec`` catches episode
errors), a worker process that dies, or a task the scheduler gives up on becomes a
failure record for the affected specs; the other specs still complete.
"""

from __future__ import annotations

import concurrent.futures as cf
import ctypes
import heapq
import logging
import multiprocessing
import os
import re
import signal
import sys
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures.process import BrokenProcessPool
from types import TracebackType
from typing import Any

from ..errors import ConfigError
from .engine import EpisodeRecord, run_spec, warm_up, warmed_up
from .grid import EpisodeSpec

__all__ = [
    "DASK_TASKS_PER_THREAD",
    "DaskEpisodeExecutor",
    "EpisodeExecutor",
    "PLAIN_LOOP_COST",
    "ProcessPoolEpisodeExecutor",
    "ProgressCallback",
    "Runner",
    "SerialExecutor",
    "default_jobs",
    "dask_batches",
    "die_with_parent",
    "expected_cost",
    "longest_first",
    "make_executor",
    "map_episodes",
    "run_batch",
]

Runner = Callable[[EpisodeSpec], EpisodeRecord]
ProgressCallback = Callable[[EpisodeRecord], None]

_TCP_ADDRESS = re.compile(r"^tcp://[^\s/:]+:\d{1,5}$")
_DASK_CONNECT_TIMEOUT_S = 10


def default_jobs() -> int:
    """Number of worker processes when ``--jobs`` is not given: all cores."""
    return os.cpu_count() or 1


class EpisodeExecutor(ABC):
    """Runs a runner over specs; use as a context manager so workers are released."""

    #: a short description for messages, e.g. ``"process pool, 2 workers"``.
    description: str = ""
    #: whether ``map_episodes`` compiles the numba code here first (``engine.warm_up``)
    #: so that the workers on this machine share one compilation.
    warm_up_here: bool = False

    @abstractmethod
    def imap_unordered(self, runner: Runner, specs: Sequence[EpisodeSpec]) -> Iterator[EpisodeRecord]:
        """Yield one record per spec, in completion order."""

    def close(self) -> None:  # noqa: B027 - most executors hold nothing between runs
        """Release workers and connections (idempotent)."""

    def __enter__(self) -> EpisodeExecutor:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


class SerialExecutor(EpisodeExecutor):
    """Runs every episode in this process, one after the other."""

    description = "serial, in this process"

    def imap_unordered(self, runner: Runner, specs: Sequence[EpisodeSpec]) -> Iterator[EpisodeRecord]:
        for spec in specs:
            try:
                yield runner(spec)
            except Exception as exc:  # noqa: BLE001 - only a broken runner gets here
                yield EpisodeRecord.failure(spec, exc)


def _check_jobs(jobs: int) -> int:
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ConfigError(f"must be an integer >= 1, got {jobs!r}", field="jobs")
    return jobs


_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def die_with_parent(parent_pid: int) -> None:
    """Pool worker initializer: SIGKILL this process when its parent dies, and exit now
    when the parent ``parent_pid`` is gone already; ignore SIGINT (the parent handles it).

    The death signal is Linux's; elsewhere only the start-up check applies.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent_pid:  # the parent died before the death signal was set
        os._exit(1)


def _pool_context() -> Any:
    """Fork where the platform can: the workers then inherit the numba code that
    ``warm_up`` loaded here, instead of each loading it again (about a second per
    worker); Python 3.14 no longer forks by default."""
    if "fork" in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context()


#: A Python-loop episode (``dvw-plus``, a fault, any controller without a compiled
#: episode) costs about this many compiled episodes of the same length: in the default
#: bench grid dvw-plus takes ~250 ms for 200 steps, a compiled one 8-50 ms.
PLAIN_LOOP_COST = 20.0


def expected_cost(spec: EpisodeSpec) -> float:
    """A rough relative cost of ``spec``, to order the pool's queue (never its results):
    simulated seconds, times ``PLAIN_LOOP_COST`` for a controller the Python loop runs."""
    from ..runs.spec import COMPILED_CONTROLLERS

    return spec.duration_s * (1.0 if spec.controller in COMPILED_CONTROLLERS else PLAIN_LOOP_COST)


def longest_first(specs: Sequence[EpisodeSpec]) -> list[EpisodeSpec]:
    """``specs`` by ``expected_cost``, the most expensive first (ties in grid order).

    Workers take the queue in this order, so the long episodes start early and the short
    ones fill the gaps at the end (longest processing time first): in grid order, a
    long episode near the end of the grid runs on one worker while the others are idle.
    """
    return sorted(specs, key=expected_cost, reverse=True)


class ProcessPoolEpisodeExecutor(EpisodeExecutor):
    """``concurrent.futures.ProcessPoolExecutor`` with ``jobs`` worker processes.

    The pool starts on the first ``imap_unordered`` call and serves the later ones (a
    study's trials, a repeated benchmark) until ``close``: starting and ending workers
    costs the parent tens of milliseconds per sweep, as much as a few episodes. A call
    that needs code ``warm_up`` loaded after the pool forked (another controller)
    starts a new pool, whose workers inherit it; so does a call after a worker died.
    The episodes go to the workers longest first (``longest_first``).

    When an iteration is abandoned or interrupted the workers are ended (pending
    episodes are cancelled, running ones stopped), so an interrupted benchmark leaves no
    workers behind and does not wait for the episodes that were running. Workers die
    with this process (``die_with_parent``).
    """

    warm_up_here = True

    def __init__(self, jobs: int | None = None) -> None:
        self.jobs = _check_jobs(default_jobs() if jobs is None else jobs)
        self.description = f"process pool, {self.jobs} worker{'s' if self.jobs != 1 else ''}"
        self._pool: cf.ProcessPoolExecutor | None = None
        self._pool_size = 0
        self._pool_warmed = -1  # ``warmed_up()`` when the pool forked
        self._workers: set[Any] = set()

    def _pool_for(self, n_specs: int) -> cf.ProcessPoolExecutor:
        """The running pool, or a new one when there is none, when it lacks code loaded
        since it forked, or when it has fewer workers than ``n_specs`` could use."""
        size = min(self.jobs, n_specs)
        if self._pool is not None and (self._pool_warmed != warmed_up() or self._pool_size < size):
            self.close()
        if self._pool is None:
            before = set(multiprocessing.active_children())
            self._pool = cf.ProcessPoolExecutor(
                max_workers=size,
                mp_context=_pool_context(),
                initializer=die_with_parent,
                initargs=(os.getpid(),),
            )
            self._pool.submit(int).result()  # forks the workers now, to know which they are
            self._workers = set(multiprocessing.active_children()) - before
            self._pool_size, self._pool_warmed = size, warmed_up()
        return self._pool

    def imap_unordered(self, runner: Runner, specs: Sequence[EpisodeSpec]) -> Iterator[EpisodeRecord]:
        if not specs:
            return
        pool = self._pool_for(len(specs))
        broken = False
        try:
            futures = {pool.submit(runner, spec): spec for spec in longest_first(specs)}
            for fut in cf.as_completed(futures):
                try:
                    yield fut.result()
                except Exception as exc:  # noqa: BLE001 - e.g. BrokenProcessPool
                    broken = broken or isinstance(exc, BrokenProcessPool)
                    yield EpisodeRecord.failure(futures[fut], exc)
        except BaseException:
            # Interrupted or abandoned: stop the running episodes instead of waiting.
            for worker in self._workers:
                worker.terminate()
            self.close()
            raise
        if broken:
            self.close()

    def close(self) -> None:
        if self._pool is not None:
            pool, self._pool, self._workers = self._pool, None, set()
            pool.shutdown(wait=True, cancel_futures=True)


def _import_distributed() -> Any:
    try:
        import distributed
    except ImportError:
        raise ConfigError(
            "needs Dask: pip install 'wallfollow[dask]' (dask[distributed])", field="scheduler"
        ) from None
    return distributed


#: Each Dask worker thread gets about this many tasks of several episodes each: a task
#: costs the scheduler, the client and the worker about a millisecond, as much as a
#: short episode, and a few tasks per thread still let the threads finish together.
DASK_TASKS_PER_THREAD = 4


def dask_batches(specs: Sequence[EpisodeSpec], threads: int) -> list[tuple[EpisodeSpec, ...]]:
    """``specs`` in ``DASK_TASKS_PER_THREAD`` batches per worker thread (``threads``;
    fewer when there are fewer specs), one Dask task each, of about equal
    ``expected_cost``: each spec, longest first, joins the batch with the least cost so
    far (fewest specs on a tie). Consecutive runs of the grid would put its long
    episodes (one controller's, next to each other) into a few batches, which then end
    last; within a batch the specs keep grid order."""
    n = min(len(specs), DASK_TASKS_PER_THREAD * max(1, threads))
    batches: list[list[EpisodeSpec]] = [[] for _ in range(n)]
    heap = [(0.0, 0, j) for j in range(n)]  # (cost, specs, batch)
    for spec in longest_first(specs):
        cost, count, j = heapq.heappop(heap)
        batches[j].append(spec)
        heapq.heappush(heap, (cost + expected_cost(spec), count + 1, j))
    order = {id(spec): k for k, spec in enumerate(specs)}
    return [tuple(sorted(b, key=lambda spec: order[id(spec)])) for b in batches]


def run_batch(runner: Runner, specs: Sequence[EpisodeSpec]) -> list[EpisodeRecord]:
    """One Dask task: ``runner`` over ``specs`` in turn; a runner that raises fails only
    its own spec, as it would as a task of its own."""
    records = []
    for spec in specs:
        try:
            records.append(runner(spec))
        except Exception as exc:  # noqa: BLE001 - only a broken runner gets here
            records.append(EpisodeRecord.failure(spec, exc))
    return records


class DaskEpisodeExecutor(EpisodeExecutor):
    """Episodes as Dask tasks on a ``distributed.Client``.

    Build it with ``DaskEpisodeExecutor.connect("tcp://host:8786")`` for an existing
    cluster or ``DaskEpisodeExecutor.local(n_workers)`` for a ``LocalCluster`` on the
    loopback interface; or pass a ``Client`` you manage yourself (it is then left open
    by ``close``). Each worker runs one episode at a time (one thread per worker
    process), because the episodes are CPU-bound Python and numba code; a task is a
    batch of episodes of about equal cost (``dask_batches``, ``run_batch``), and its
    records arrive together.
    """

    def __init__(
        self,
        client: Any,
        *,
        owned: Sequence[Any] = (),
        description: str | None = None,
        warm_up_here: bool = False,
    ) -> None:
        self.client = client
        self._owned = list(owned)
        self.description = description or "Dask client"
        self.warm_up_here = warm_up_here

    @classmethod
    def local(cls, n_workers: int | None = None) -> DaskEpisodeExecutor:
        """Start a ``LocalCluster`` of ``n_workers`` single-threaded processes on
        127.0.0.1 (no dashboard, nothing listening beyond loopback)."""
        distributed = _import_distributed()
        n = _check_jobs(default_jobs() if n_workers is None else n_workers)
        cluster = distributed.LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            # The scheduler serves a small HTTP API (health, metrics) even without the
            # dashboard; keep it on loopback too, on a free port instead of 8787.
            scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
            silence_logs=logging.ERROR,
        )
        try:
            client = distributed.Client(cluster)
        except BaseException:
            cluster.close()
            raise
        return cls(
            client,
            owned=(client, cluster),
            description=f"Dask LocalCluster on 127.0.0.1, {n} worker{'s' if n != 1 else ''}",
            warm_up_here=True,  # same machine: the workers load numba's on-disk cache
        )

    @classmethod
    def connect(cls, address: str, *, timeout_s: float = _DASK_CONNECT_TIMEOUT_S) -> DaskEpisodeExecutor:
        """Connect to the Dask scheduler at ``tcp://host:port``.

        Raises:
            ConfigError: ``field="scheduler"`` for an address of another form or a
                scheduler that does not answer within ``timeout_s`` seconds.
        """
        if not _TCP_ADDRESS.match(address):
            raise ConfigError(
                f"expected 'local' or a Dask scheduler address tcp://HOST:PORT, got {address!r}",
                field="scheduler",
            )
        distributed = _import_distributed()
        try:
            client = distributed.Client(address, timeout=timeout_s)
        except (OSError, TimeoutError) as exc:
            raise ConfigError(
                f"could not reach the Dask scheduler at {address} within {timeout_s:g} s ({' '.join(str(exc).split())})",
                field="scheduler",
            ) from None
        n = len(client.scheduler_info().get("workers", {}))
        return cls(client, owned=(client,), description=f"Dask scheduler {address}, {n} workers")

    def imap_unordered(self, runner: Runner, specs: Sequence[EpisodeSpec]) -> Iterator[EpisodeRecord]:
        if not specs:
            return
        distributed = _import_distributed()
        batches = dask_batches(specs, sum(self.client.nthreads().values()))
        # pure=False: two runs of the same grid must not be served from a cache.
        futures = self.client.map(run_batch, [runner] * len(batches), batches, pure=False)
        by_key = {fut.key: batch for fut, batch in zip(futures, batches, strict=True)}
        try:
            for fut in distributed.as_completed(futures):
                try:
                    records = fut.result()
                except Exception as exc:  # noqa: BLE001 - e.g. KilledWorker
                    records = [EpisodeRecord.failure(spec, exc) for spec in by_key[fut.key]]
                yield from records
        finally:
            self.client.cancel([f for f in futures if not f.done()])

    def close(self) -> None:
        while self._owned:
            self._owned.pop(0).close()


def make_executor(*, jobs: int | None = None, scheduler: str | None = None) -> EpisodeExecutor:
    """The executor for the CLI's ``--jobs`` and ``--scheduler``.

    ``scheduler="local"`` starts a Dask LocalCluster with ``jobs`` workers; a
    ``tcp://host:port`` address connects to that scheduler (``jobs`` is then ignored:
    the cluster has its own workers); otherwise ``jobs == 1`` runs serially in this
    process and ``jobs > 1`` (default: all cores) uses a process pool.

    Raises:
        ConfigError: ``field="jobs"`` or ``field="scheduler"``.
    """
    if jobs is not None:
        _check_jobs(jobs)
    if scheduler is not None:
        if scheduler == "local":
            return DaskEpisodeExecutor.local(jobs)
        return DaskEpisodeExecutor.connect(scheduler)
    n = default_jobs() if jobs is None else jobs
    return SerialExecutor() if n == 1 else ProcessPoolEpisodeExecutor(n)


def map_episodes(
    specs: Iterable[EpisodeSpec],
    executor: EpisodeExecutor,
    *,
    progress: ProgressCallback | None = None,
    runner: Runner = run_spec,
) -> Iterator[EpisodeRecord]:
    """Run every spec on ``executor``; yield the records in completion order.

    ``progress`` is called with each record as it arrives (before it is yielded).
    ``runner`` must be a module-level function for the process and Dask executors
    (they pickle it by reference). Executors whose workers share this machine's numba
    cache get ``engine.warm_up`` first when ``runner`` is ``run_spec``.
    """
    specs = tuple(specs)
    if executor.warm_up_here and runner is run_spec:
        warm_up(specs)
    for record in executor.imap_unordered(runner, specs):
        if progress is not None:
            progress(record)
        yield record
