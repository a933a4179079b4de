"""Running many trials at once: in this process, in a process pool, or on a Dask cluster (§4.1.4).

Every engine takes the same two things: the series (a JSON-able dict, see
:meth:`somass.trials.spec.TrialSpec.as_dict`) and a *trial function*
``trial(spec_dict, seed) -> dict`` that runs one trial and returns the run's
JSON summary.  The function comes from the composition root
(``somass/cli.py``), which alone may build a simulated cell; it is a
module-level function, so a process pool or a Dask worker gets it by
reference.  Workers only compute: results come back to the parent, which
alone writes the database (:class:`somass.trials.db.ResultsDB`), through
``on_result``.

The process pool is the default: for trials of a second or two it costs
nothing but the fork, where Dask adds a scheduler round trip per task.  Dask
is for more than one machine (``--dask tcp://host:8786``), or to check that
the results do not depend on the engine (``--dask local``).
"""
from __future__ import annotations

import os
import threading
import time
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Callable, Iterable

TrialFn = Callable[[dict, int], dict]
OnResult = Callable[[int, dict], None]

#: Trials queued per worker beyond the one it runs: enough to keep it busy,
#: few enough that a killed parent loses little and the parent's memory stays flat.
QUEUE_PER_WORKER = 2
#: Times a pool whose worker died (killed, out of memory) is rebuilt before the run gives up.
MAX_POOL_RESTARTS = 3
#: How often (s) a pool worker checks that its parent is still alive.
ORPHAN_POLL_S = 0.5


class TrialCrash(RuntimeError):
    """A trial raised instead of returning a result (a bug, not a failed assembly); names the seed."""

    def __init__(self, seed: int, exc: BaseException):
        super().__init__(f"seed {seed}: {type(exc).__name__}: {exc}")
        self.seed = seed
        self.original = exc


class EngineError(RuntimeError):
    """An engine that cannot run (Dask missing, a scheduler that does not answer, a pool that keeps dying)."""


def default_workers() -> int:
    """The cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def _raise(seed: int, exc: BaseException) -> None:
    if isinstance(exc, ValueError):      # bad input (the run's RunError): the same for every seed
        raise exc
    raise TrialCrash(seed, exc) from exc


def run_serial(spec: dict, seeds: Iterable[int], trial: TrialFn, on_result: OnResult) -> None:
    """One trial after another in this process (``--workers 1``; what the benchmark compares against)."""
    for s in seeds:
        try:
            result = trial(spec, s)
        except Exception as exc:
            _raise(s, exc)
        on_result(s, result)


def _orphan_watch(parent: int) -> None:
    while True:
        time.sleep(ORPHAN_POLL_S)
        if os.getppid() != parent:
            os._exit(1)


def _worker_init(parent: int) -> None:
    """A pool worker ends itself when its parent dies (``kill -9``), rather than wait forever for work."""
    threading.Thread(target=_orphan_watch, args=(parent,), daemon=True).start()


def _context():
    import multiprocessing as mp

    methods = mp.get_all_start_methods()
    return mp.get_context("fork" if "fork" in methods else "spawn")


def run_pool(spec: dict, seeds: Iterable[int], trial: TrialFn, on_result: OnResult, workers: int,
             warn: Callable[[str], None] | None = None) -> None:
    """Trials in a pool of *workers* processes; a dead worker's trials are run again in a new pool (said to *warn*)."""
    todo = list(seeds)
    restarts = 0
    while todo:
        pending: dict[Future, int] = {}
        lost: list[int] = []
        with ProcessPoolExecutor(max_workers=workers, mp_context=_context(), initializer=_worker_init,
                                 initargs=(os.getpid(),)) as pool:
            it = iter(todo)
            todo = []

            def fill() -> None:
                while len(pending) < workers * (1 + QUEUE_PER_WORKER):
                    s = next(it, None)
                    if s is None:
                        return
                    pending[pool.submit(trial, spec, s)] = s

            try:
                fill()
                while pending:
                    done, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in sorted(done, key=lambda f: pending[f]):
                        s = pending.pop(fut)
                        try:
                            result = fut.result()
                        except BrokenProcessPool:
                            lost.append(s)
                            continue
                        except Exception as exc:
                            for f in pending:
                                f.cancel()
                            _raise(s, exc)
                        on_result(s, result)
                    if lost:
                        break
                    fill()
            except BrokenProcessPool:
                pass
            if lost or pending:
                lost += list(pending.values())
                todo = sorted(set(lost)) + list(it)
                restarts += 1
                if restarts > MAX_POOL_RESTARTS:
                    raise EngineError(f"a pool worker died {restarts} times (seeds in flight: "
                                      f"{', '.join(map(str, sorted(set(lost))))}); the stored trials are kept")
                if warn is not None:
                    warn(f"a pool worker died; seeds {', '.join(map(str, sorted(set(lost))))} run again in a new pool")


def dask_missing_message() -> str | None:
    """None if ``dask.distributed`` can be imported, else how to install it."""
    try:
        import dask.distributed  # noqa: F401
    except ImportError:
        return "--dask needs dask.distributed: pip install 'somass[dask]'  (or: pip install 'dask[distributed]')"
    return None


def run_dask(spec: dict, seeds: Iterable[int], trial: TrialFn, on_result: OnResult, address: str,
             workers: int) -> None:
    """Trials on Dask: ``address`` ``local`` starts a LocalCluster of *workers* processes, else it is a scheduler."""
    import logging

    missing = dask_missing_message()
    if missing:
        raise EngineError(missing)
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    try:
        if address == "local":
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=logging.ERROR)
            client = Client(cluster)
        else:
            client = Client(address, timeout=10)
    except (OSError, TimeoutError) as exc:
        if cluster is not None:
            cluster.close()
        raise EngineError(f"--dask {address}: error: cannot reach the scheduler ({exc})") from None
    try:
        seeds = list(seeds)
        futures = client.map(trial, [spec] * len(seeds), seeds, pure=False)
        which = {f.key: s for f, s in zip(futures, seeds)}
        for fut in as_completed(futures):
            s = which[fut.key]
            try:
                result = fut.result()
            except Exception as exc:
                client.cancel(futures)
                _raise(s, exc)
            on_result(s, result)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def run(spec: dict, seeds: Iterable[int], trial: TrialFn, on_result: OnResult, *, workers: int | None = None,
        dask: str | None = None, warn: Callable[[str], None] | None = None) -> None:
    """Run *trial* on every seed with the chosen engine; ``on_result(seed, result)`` in the parent, per trial."""
    n = workers or default_workers()
    if dask is not None:
        run_dask(spec, seeds, trial, on_result, dask, n)
    elif n == 1:
        run_serial(spec, seeds, trial, on_result)
    else:
        run_pool(spec, seeds, trial, on_result, n, warn)
