"""The unit of work of a sweep, a leaf that both executors import (in-process :mod:`.runner`, Dask
:mod:`.distributed`): the :class:`Plan` (everything a chunk needs: job, model factory, fixed values, the sets;
picklable, so that a Dask worker computes a chunk exactly as this process would), the :class:`ModelFactory`, and
:func:`compute_chunk` (one chunk's rows and its log entry).
"""

from __future__ import annotations

import os
import socket
import time
import traceback
from dataclasses import dataclass

import numpy as np

from .devices import Devices
from .jobs import Job, status_info
from .sets import Sets

__all__ = ["Plan", "ModelFactory", "compute_chunk", "columns_of", "worker_name"]


@dataclass(frozen=True)
class ModelFactory:
    """A model constructor with its static (non-numeric) arguments bound; hashable, so that compiled
    programs keyed by it are reused across chunks."""

    constructor: object
    static: tuple = ()

    def __call__(self, **numeric):
        return self.constructor(**dict(self.static), **numeric)

    @property
    def path(self) -> str:
        c = self.constructor
        return f"{c.__module__}:{c.__qualname__}"



@dataclass(frozen=True, eq=False)
class Plan:
    """What every chunk of one sweep needs: ``job``, ``factory`` (None for jobs without a model), ``fixed``
    (numeric values of the parameters not swept), ``sets`` and the ``chunk`` size."""

    job: Job
    factory: ModelFactory | None
    fixed: tuple
    sets: Sets
    chunk: int

    @property
    def n_chunks(self) -> int:
        return -(-len(self.sets) // self.chunk)

    def rows(self, c: int) -> tuple[np.ndarray, dict]:
        """Set indices of chunk ``c`` and its parameters (swept and fixed) as arrays."""
        idx = np.arange(c * self.chunk, min((c + 1) * self.chunk, len(self.sets)))
        rows = {k: self.sets.values[idx, j] for j, k in enumerate(self.sets.names)}
        for k, v in self.fixed:
            rows[k] = np.full(idx.size, float(v))
        return idx, rows

    def model(self, row: dict):
        return self.factory(**row)

    def check(self, row: dict) -> None:
        """Raise ValueError if the set ``row`` is not admissible (the constructor's or the job's validation)."""
        if self.factory is not None:
            self.model(row)
        elif hasattr(self.job, "check"):
            self.job.check(row)



def columns_of(plan: Plan) -> list[str]:
    return (["set", "chunk", *plan.sets.names, *[k for k, _ in plan.fixed], *plan.job.outputs,
             "status", "code", "ok", "message", "seconds", "worker"])



#: programs lowered (traced and compiled, or loaded from the persistent cache) in this process, counted by
#: a :mod:`jax.monitoring` listener: the log's ``programs`` per chunk shows each process compiling once
_PROGRAMS = [0]



def _count_program(event: str, duration: float, **kwargs) -> None:
    if event == "/jax/core/compile/jaxpr_to_mlir_module_duration":
        _PROGRAMS[0] += 1



def _listen() -> None:
    if not getattr(_listen, "done", False):
        import jax

        jax.monitoring.register_event_duration_secs_listener(_count_program)
        _listen.done = True



def worker_name() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"



def compute_chunk(plan: Plan, c: int, devices: Devices) -> tuple[dict, dict]:
    """Rows of chunk ``c`` (columns in table order) and the log entry. Sets that the constructor rejects get
    the status ``invalid``; an exception of the job marks the chunk's rows ``error`` with its message."""
    _listen()
    t0 = time.perf_counter()
    programs0 = _PROGRAMS[0]
    idx, rows = plan.rows(c)
    n = idx.size
    codes = np.zeros(n, dtype=np.int64)
    messages = [""] * n
    models = None
    if plan.factory is not None:
        models = []
        for i in range(n):
            try:
                models.append(plan.model({k: v[i] for k, v in rows.items()}))
            except ValueError as err:
                models.append(None)
                codes[i], messages[i] = -3, str(err)
    good = np.flatnonzero(codes == 0)
    out = plan.job.nan_outputs(n)
    if good.size:
        # fixed shapes: the valid sets padded to the chunk size with the last valid one
        size = -(-plan.chunk // len(devices)) * len(devices)
        src = np.r_[good, np.full(size - good.size, good[-1])]
        sub_rows = {k: v[src] for k, v in rows.items()}
        sub_models = None if models is None else [models[j] for j in src]
        try:
            res, st = plan.job.compute(sub_models, sub_rows, devices, constructor=plan.factory)
            for k in out:
                out[k][good] = np.asarray(res[k], dtype=float)[: good.size]
            codes[good] = np.asarray(st)[: good.size]
        except Exception as err:  # noqa: BLE001 - the chunk's rows carry the failure; the sweep goes on
            codes[good] = -1
            text = f"{type(err).__name__}: {err}"
            for i in good:
                messages[i] = text
            traceback.print_exc()
    ok = np.zeros(n, dtype=bool)
    labels = []
    for i in range(n):
        label, message, good_status = status_info(codes[i])
        nonfinite = [k for k in plan.job.outputs if k not in plan.job.optional and not np.isfinite(out[k][i])]
        if good_status and nonfinite:
            codes[i], (label, message, good_status) = -4, status_info(-4)
            message = f"{message}: {', '.join(nonfinite)}"
        if not good_status:
            for k in plan.job.outputs:
                out[k][i] = np.nan
        ok[i] = good_status
        labels.append(label)
        messages[i] = messages[i] or message
    seconds = time.perf_counter() - t0
    cols = {"set": idx.astype(np.int64), "chunk": np.full(n, c, dtype=np.int32)}
    for k in plan.sets.names:
        cols[k] = rows[k]
    for k, _ in plan.fixed:
        cols[k] = rows[k]
    cols.update(out)
    cols.update(status=labels, code=codes, ok=ok, message=messages, seconds=np.full(n, seconds / n),
                worker=[worker_name()] * n)
    return cols, {"worker": worker_name(), "devices": len(devices), "seconds": seconds, "sets": int(n),
                  "programs": _PROGRAMS[0] - programs0}
