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

import numpy as np

from .devices import Devices
from .jobs import Job
from .sets import Sets
from .store import SCHEMA_VERSION, Store
from ._plan import ModelFactory, Plan, columns_of, compute_chunk

__all__ = ["run", "Plan", "ModelFactory", "compute_chunk"]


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

    from .._config import __version__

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


