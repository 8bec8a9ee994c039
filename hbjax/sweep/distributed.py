r"""Chunks of a sweep scheduled by Dask distributed: a ``LocalCluster`` on this machine or a running cluster.

Install the extra: ``pip install 'hbjax[distributed]'``. ``scheduler``:

- ``"local:N"``: a :class:`distributed.LocalCluster` of N worker processes with one thread each (each XLA
  program already uses the cores it needs), closed at the end;
- ``"tcp://host:8786"`` (any scheduler address): an existing cluster, e.g. started on SLURM with
  dask-jobqueue (see the docs' sweeps page); the client connects and leaves the cluster running;
- a :class:`distributed.Client`.

The :class:`~hbjax.sweep._plan.Plan` goes to every worker once (``Client.scatter(broadcast=True)``), then one
task per unfinished chunk. A worker process keeps its :class:`~hbjax.sweep.devices.Devices` and JAX's
in-memory executables between tasks, and uses the persistent compilation cache, so it compiles each program
once (the log's ``programs`` column counts them). Results come back to this process, which writes the part
files: the store needs no shared file system and has one writer. A worker that dies loses its running task;
the scheduler reruns it on another worker (Dask's own bookkeeping: ``distributed.scheduler.allowed-failures``
deaths per task before it gives up).
"""

from __future__ import annotations

import logging

from .devices import Devices
from ._plan import compute_chunk

__all__ = ["run_chunks", "connect"]

_WORKER: dict = {}


def _import():
    try:
        import distributed
    except ImportError:
        raise ImportError("scheduler: Dask distributed is not installed: pip install 'hbjax[distributed]' "
                          "(or run without a scheduler, in this process)") from None
    return distributed


def connect(scheduler):
    """``(client, close)`` for a scheduler spec (see the module docstring)."""
    distributed = _import()
    if isinstance(scheduler, distributed.Client):
        return scheduler, lambda: None
    if not isinstance(scheduler, str) or not scheduler:
        raise ValueError(f"scheduler: expected 'local:N', a scheduler address or a distributed.Client, got {scheduler!r}")
    if scheduler.startswith("local:"):
        try:
            n = int(scheduler.split(":", 1)[1])
            if n < 1:
                raise ValueError
        except ValueError:
            raise ValueError(f"scheduler: 'local:N' needs N >= 1 workers, got {scheduler!r}") from None
        cluster = distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                           dashboard_address=None, silence_logs=logging.ERROR)
        client = distributed.Client(cluster)

        def close():
            client.close()
            cluster.close()

        return client, close
    client = distributed.Client(scheduler)
    return client, client.close


def _task(plan, c: int, devices):
    """One chunk on a worker (its Devices and the compilation cache made on the first task)."""
    if "devices" not in _WORKER:
        from .._config import enable_compilation_cache

        enable_compilation_cache()
        _WORKER["devices"] = Devices(devices)
    return compute_chunk(plan, c, _WORKER["devices"])


def run_chunks(plan, pending, store, scheduler, devices, bar) -> None:
    """Compute the ``pending`` chunks on the cluster and write each to ``store`` as it arrives."""
    distributed = _import()
    client, close = connect(scheduler)
    try:
        shared = client.scatter(plan, broadcast=True)
        tag = store.meta["identity"][:16]
        futures = {client.submit(_task, shared, c, devices, key=f"hbjax-sweep-{tag}-{c}", pure=False): c
                   for c in pending}
        for fut in distributed.as_completed(futures):
            c = futures[fut]
            cols, info = fut.result()
            store.write(c, cols, info)
            if bar is not None:
                bar.update(len(cols["set"]))
    finally:
        close()
