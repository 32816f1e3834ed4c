"""Executors for many independent runs: local processes, or a Dask distributed cluster.

Both speak the ``concurrent.futures`` protocol (``submit`` returning futures
with ``result()``); :func:`spread` gathers results in submission order, so
anything summed from them is summed in the same order whatever the number
of workers.
"""
from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor

#: local worker processes at most (this machine's cores are shared)
MAX_LOCAL_WORKERS = 2


def _context():
    """Worker processes start from a fork server, not by forking this process:
    a fork copies its threads' locks (a JVM, an event loop, a Dask client of
    the same process) in whatever state they are, and a child can then wait
    forever.  The fork server is a clean single-threaded process."""
    import multiprocessing

    return multiprocessing.get_context("forkserver")


def executor(scheduler: str | None = None, workers: int | None = None):
    """A ProcessPoolExecutor of ``workers`` processes (default: at most
    MAX_LOCAL_WORKERS) when ``scheduler`` is None, else a
    ``dask.distributed.Client`` connected to ``scheduler`` (``tcp://host:port``).
    Use it as a context manager (both close on exit)."""
    if scheduler is None:
        n = workers or max(1, min(MAX_LOCAL_WORKERS, os.cpu_count() or 1))
        return ProcessPoolExecutor(max_workers=n, mp_context=_context())
    try:
        from distributed import Client
    except ImportError as exc:  # the optional 'studies' extra
        raise RuntimeError("a Dask scheduler address needs dask.distributed: pip install 'lincov[studies]'") from exc
    return Client(scheduler, timeout="20s")


#: what ``spread`` gave the worker processes it started (sent once to each by its initializer)
_SHARED: object = None


def _install(shared) -> None:
    global _SHARED
    _SHARED = shared


def _call_shared(fn, *args):
    return fn(_SHARED, *args)


def _is_dask(ex) -> bool:
    return type(ex).__module__.startswith("distributed")


def spread(fn: Callable, args: Iterable[Sequence], scheduler: str | None = None, executor_=None,
           shared: object = None) -> list:
    """``[fn(shared, *a) for a in args]`` (``fn(*a)`` when ``shared`` is None),
    computed on ``executor_`` (an open executor or Client), else on a new
    ``executor(scheduler)`` closed afterwards.  ``shared`` is sent to each
    worker once on Dask (``Client.scatter``), with each call otherwise.
    Results come back in the order of ``args``."""
    args = [tuple(a) for a in args]
    own = executor_ is None
    if own and scheduler is None and shared is not None:
        # local processes: hand ``shared`` over once per worker, not once per call
        n = max(1, min(MAX_LOCAL_WORKERS, os.cpu_count() or 1, len(args)))
        with ProcessPoolExecutor(max_workers=n, initializer=_install, initargs=(shared,), mp_context=_context()) as ex:
            futures = [ex.submit(_call_shared, fn, *a) for a in args]
            return [f.result() for f in futures]
    ex = executor(scheduler) if own else executor_
    try:
        if _is_dask(ex):
            if shared is not None:
                handle = ex.scatter(shared, broadcast=True)
                futures = [ex.submit(fn, handle, *a, pure=False) for a in args]
            else:
                futures = [ex.submit(fn, *a, pure=False) for a in args]
            return ex.gather(futures)
        pre = () if shared is None else (shared,)
        futures = [ex.submit(fn, *pre, *a) for a in args]
        return [f.result() for f in futures]
    finally:
        if own:
            ex.close() if _is_dask(ex) else ex.shutdown()
