r"""The batch axis of a sweep chunk over the local devices of one process (:mod:`jax.sharding`).

A :class:`Devices` holds a one-axis :class:`jax.sharding.Mesh` (axis ``"sets"``) over ``n`` local devices.

- **Compiled stages** of a job (a user function of the model, the peak's extended-system Newton) are one
  ``jax.jit(jax.shard_map(local, mesh, P("sets"), P("sets")))`` call per chunk: each device runs ``local``
  on its block of the sets, ``lax.map`` on a CPU or ``vmap`` on accelerators (:func:`hbjax._continuation._driver.batch_mode`,
  the same choice as :func:`hbjax.frf`). ``lax.map`` inside the shard rather than a sharded ``vmap``:
  on a CPU, a vmapped Newton runs every lane to the slowest lane's iteration count and both sides of every
  select (measured in ``benchmarks/bench_sweep.py``).
- **Continuations** (:func:`hbjax.frf`) are driven from Python by the engine, one batched compiled call
  per PALC chunk, so they cannot sit inside a ``shard_map``; :meth:`Devices.split` runs one batched
  :func:`hbjax.frf` per device on its block of the lanes, each in its own thread under
  :func:`jax.default_device` (XLA releases the GIL while a program runs). Each device compiles the
  program once (the persistent compilation cache shares it between processes).

A chunk's lanes are padded to a multiple of ``n`` (with the last set) by the caller.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from functools import partial

import jax
import numpy as np
from jax.sharding import Mesh, NamedSharding, PartitionSpec

from .._continuation._driver import batch_mode
from .._jit import jit

__all__ = ["Devices"]

#: jitted programs of :meth:`Devices.map`, per (lane function, arity, devices, batching): kept for the process,
#: so every sweep (and every chunk) in it with the same job and shapes reuses one executable
_COMPILED: dict = {}


class Devices:
    """``Devices(n)``: the first ``n`` local devices (None: all of them) as a mesh over the sets axis."""

    def __init__(self, n: int | None = None):
        local = jax.local_devices()
        if n is None:
            n = len(local)
        if not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"devices: must be an integer >= 1, got {n!r}")
        if n > len(local):
            hint = (" (on a CPU, start the process with XLA_FLAGS=--xla_force_host_platform_device_count=N, "
                    "or use `hbjax sweep --devices N`, which sets it)") if local[0].platform == "cpu" else ""
            raise ValueError(f"devices: asked for {n}, this process has {len(local)} {local[0].platform} "
                             f"device(s){hint}")
        self.devices = tuple(local[:n])
        self.mesh = Mesh(np.array(self.devices), ("sets",))
        self.mode = batch_mode()

    def __len__(self) -> int:
        return len(self.devices)

    def describe(self) -> dict:
        return {"n": len(self), "platform": self.devices[0].platform, "batching": self.mode}

    def map(self, fn, *stacked):
        """``fn`` (a pure JAX function of one lane's pytrees) over the leading axis of ``stacked``, one
        compiled call, sharded over the devices. ``fn`` must be hashable (the compiled program is cached
        per ``fn``); the leading axis must be a multiple of ``len(self)``."""
        key = (fn, len(stacked), self.devices, self.mode)
        if key not in _COMPILED:
            _COMPILED[key] = jit(self._sharded(fn))
        if len(self) > 1:
            sharding = NamedSharding(self.mesh, PartitionSpec("sets"))
            stacked = jax.device_put(stacked, sharding)
        return _COMPILED[key](*stacked)

    def _sharded(self, fn):
        if self.mode == "vmap":
            local = jax.vmap(fn)
        else:
            local = partial(_lax_map, fn)
        if len(self) == 1:
            return local
        # check_vma=False: the engine's loops carry values that are device-invariant at the start (a
        # converged flag) and vary per device after a step; the lanes are independent, so nothing to check
        return jax.shard_map(local, mesh=self.mesh, in_specs=PartitionSpec("sets"), out_specs=PartitionSpec("sets"),
                             check_vma=False)

    def split(self, fn, items: list):
        """``fn(block)`` for one block of ``items`` per device, concurrently (each under
        :func:`jax.default_device`), the results concatenated in order: for Python-driven batched calls
        such as :func:`hbjax.frf`."""
        n = len(self)
        if n == 1:
            return list(fn(items))
        size = -(-len(items) // n)
        blocks = [items[i * size:(i + 1) * size] for i in range(n)]

        def on(dev, block):
            if not block:
                return []
            with jax.default_device(dev):
                return list(fn(block))

        with ThreadPoolExecutor(n) as pool:
            parts = list(pool.map(on, self.devices, blocks))
        return [x for p in parts for x in p]


def _lax_map(fn, *stacked):
    return jax.lax.map(lambda a: fn(*a), stacked)
