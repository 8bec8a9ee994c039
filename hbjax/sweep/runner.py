r"""Running a sweep: validate every set, then compute the unfinished chunks in-process or on Dask, writing each
finished chunk to the store as it comes.

A chunk is ``chunk`` consecutive sets, always computed at that size (the last one padded with its last set,
padding rows dropped), so every chunk reuses one compiled program; on ``n`` devices the size is rounded
up to a multiple of ``n``. The :class:`Plan` is everything a chunk needs (job, model factory, fixed values,
the sets), picklable, so that a Dask worker computes a chunk exactly as this process would
(:mod:`hbjax.sweep.distributed`).
"""

from __future__ import annotations

import hashlib
import inspect
import json
import os
import socket
import time
import traceback
from dataclasses import dataclass

import numpy as np

from .devices import Devices
from .jobs import Job, status_info
from .sets import Sets
from .store import SCHEMA_VERSION, Store

__all__ = ["run", "Plan", "ModelFactory", "compute_chunk"]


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


def _identity(meta: dict) -> str:
    core = {k: meta[k] for k in ("model", "static", "fixed", "job", "sets", "chunk")}
    return hashlib.sha256(json.dumps(core, sort_keys=True, default=repr).encode()).hexdigest()


def _split_fixed(job: Job, constructor, names, fixed: dict):
    allowed = job.parameters(constructor)
    statics = {}
    if constructor is not None:
        statics = {k: p.default for k, p in inspect.signature(constructor).parameters.items() if k not in allowed}
    for k in names:
        if k not in allowed:
            raise ValueError(f"sets: {k!r} is not a numeric parameter of {_what(job, constructor)}; "
                             f"choose among {sorted(allowed)}")
    numeric, static = {}, {}
    for k, v in fixed.items():
        if k in names:
            raise ValueError(f"fixed: {k!r} is swept; give it either in the sets or in fixed")
        if k in allowed:
            numeric[k] = float(v)
        elif k in statics:
            static[k] = v
        else:
            raise ValueError(f"fixed: {k!r} is not a parameter of {_what(job, constructor)}; "
                             f"choose among {sorted(set(allowed) | set(statics))}")
    missing = [k for k, v in allowed.items() if v is None and k not in names and k not in numeric]
    if missing:
        raise ValueError(f"sets: {_what(job, constructor)} needs {missing} (sweep them or give them in fixed)")
    return tuple(sorted(numeric.items())), tuple(sorted(static.items()))


def _what(job, constructor) -> str:
    return f"the model {constructor.__name__}" if constructor is not None else f"the {job.kind} job"


def validate_sets(plan: Plan) -> None:
    """Reject an inadmissible set before anything runs, naming it. Each parameter's admissible values are
    assumed to be an interval (true of every check in hbjax's constructors), so the sets holding each
    parameter's smallest and largest value (and set 0) are built first; only when one fails are the sets
    scanned in order for the first failing one (a chunk also marks a set that fails later ``invalid``)."""
    V = plan.sets.values
    probe = sorted({0, *np.argmin(V, axis=0).tolist(), *np.argmax(V, axis=0).tolist()})
    fixed = dict(plan.fixed)

    def error(i):
        try:
            plan.check({**fixed, **plan.sets.row(i)})
        except ValueError as err:
            return err
        return None

    if all(error(i) is None for i in probe):
        return
    for i in range(len(plan.sets)):
        err = error(i)
        if err is not None:
            raise ValueError(f"set {i} ({plan.sets.label(i)}): {err}") from None


def run(sets: Sets, job: Job, *, model=None, fixed: dict | None = None, out, chunk: int = 32,
        devices: int | None = None, scheduler=None, resume: bool = True, progress: bool = False):
    """Run ``job`` for every parameter set of ``sets`` and write the table to the folder ``out``.

    ``model``: the model constructor (e.g. ``hb.models.griffin``; None for the Coulomb job); ``fixed``: values
    of the parameters that are not swept (numeric ones, and static ones such as ``method``). ``chunk``: sets
    per compiled batch (and per part file). ``devices``: local devices to shard each chunk over (None: all).
    ``scheduler``: None (this process), ``"local:N"`` (a Dask ``LocalCluster`` of N one-thread worker
    processes), a scheduler address (``"tcp://host:8786"``) or a ``distributed.Client``. ``resume``: skip
    the finished chunks of a folder that holds the same sweep (``False`` refuses such a folder).
    ``progress``: a bar with sets done, sets per second and the time left.

    Every set is validated first (ValueError naming the first bad set, nothing computed). Returns the
    :class:`hbjax.sweep.Table` (also ``hb.sweep.load(out)``). The rows of a set whose solve failed carry its
    status and message, and NaN outputs.
    """
    if not isinstance(sets, Sets):
        raise ValueError(f"sets: expected hb.sweep.grid(...) or hb.sweep.sample(...), got {type(sets).__name__}")
    if not isinstance(job, Job):
        raise ValueError(f"job: expected an hb.sweep job (FRFSummary, Peak, Coulomb, Function), got {job!r}")
    if job.needs_model and model is None:
        raise ValueError(f"model: the {job.kind} job needs a model constructor, e.g. model=hb.models.griffin")
    if not job.needs_model and model is not None:
        raise ValueError(f"model: the {job.kind} job takes no model constructor")
    if model is not None and getattr(model, "__code__", None) is None:
        raise ValueError(f"model: expected a model constructor (a function such as hb.models.griffin), got {model!r}")
    if not isinstance(chunk, (int, np.integer)) or chunk < 1:
        raise ValueError(f"chunk: must be an integer >= 1, got {chunk!r}")
    fixed_numeric, static = _split_fixed(job, model, sets.names, dict(fixed or {}))
    n_dev = None if scheduler is not None else Devices(devices)
    size = int(chunk)
    if n_dev is not None and size % len(n_dev):
        size += len(n_dev) - size % len(n_dev)
    factory = ModelFactory(model, static) if model is not None else None
    plan = Plan(job, factory, fixed_numeric, sets, size)
    validate_sets(plan)

    from .. import __version__

    meta = {"schema_version": SCHEMA_VERSION, "hbjax_version": __version__,
            "model": factory.path if factory else None, "static": dict(static), "fixed": dict(fixed_numeric),
            "job": job.describe(), "sets": {**sets.describe(), "sha256": sets.digest()}, "chunk": size,
            "n_chunks": plan.n_chunks, "columns": columns_of(plan)}
    meta["identity"] = _identity(meta)
    store = Store.open(out, meta, resume=resume)
    pending = [c for c in range(plan.n_chunks) if c not in store.done()]
    bar = _bar(progress, len(sets), len(sets) - sum(plan.rows(c)[0].size for c in pending))
    try:
        if scheduler is None:
            for c in pending:
                store.write(c, *compute_chunk(plan, c, n_dev))
                if bar is not None:
                    bar.update(plan.rows(c)[0].size)
        else:
            from .distributed import run_chunks

            run_chunks(plan, pending, store, scheduler, devices, bar)
    finally:
        if bar is not None:
            bar.close()
    return store.load()


def _bar(progress, total, initial):
    if not progress:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, initial=initial, unit="set", desc="sweep", smoothing=0.1)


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
