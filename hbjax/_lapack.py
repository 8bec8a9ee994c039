"""Ordering of LAPACK calls inside one compiled program."""

from __future__ import annotations

import jax


def after(x, *deps):
    """``x``, made to wait for ``deps``.

    jaxlib 0.10.2 can deadlock when two batched LAPACK calls (LU, eig, SVD) of one program run at
    the same time: each splits its batch over XLA's CPU thread pool and waits for it, and the pool
    wedges (futex waits, no CPU). Chaining the independent calls keeps one in flight at a time.
    """
    return jax.lax.optimization_barrier((x, deps))[0]
