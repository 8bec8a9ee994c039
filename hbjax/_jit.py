"""``jit``: :func:`jax.jit` with hbjax's XLA compile options; every compiled program of hbjax goes through it.

**Why.** On the CPU, XLA's MLIR fusion emitters (the default in jaxlib 0.10) spend most of the compile of
hbjax's programs, which are many small fusions inside ``while`` loops. XLA's older LLVM fusion emitter
generates their code about twice as fast with the same run time (the timings: ``benchmarks/README.md``,
"Measurements moved out of docstrings"). The option is an XLA debug option, so it is passed per program (``compiler_options``),
never through ``XLA_FLAGS``: an unknown flag there aborts the process, and later XLA versions removed this
one. It is therefore set only on the jaxlib versions verified here (:data:`VERIFIED_JAXLIB`); other
versions compile with XLA's defaults, as does ``HBJAX_XLA_OPTIONS=0``. JAX accepts compile options only on a
top-level jit, so a program called inside another trace (a user's ``jax.jit``, ``vmap`` or ``grad`` over
``hb.solve``, say) is a plain jit there and compiles as part of the caller's program (:class:`Jitted`).
"""

from __future__ import annotations

import functools
import os

import jax

try:  # private; needed only on the verified jaxlib, where compile_options() is not empty
    from jax._src.core import trace_state_clean
except ImportError:
    trace_state_clean = None

__all__ = ["COMPILE_OPTIONS", "Jitted", "compile_options", "jit"]

#: the options, where they apply (an XLA CPU debug option: other backends ignore it)
COMPILE_OPTIONS = {"xla_cpu_use_fusion_emitters": False}
#: (lowest, first unverified) jaxlib (major, minor) with the option
VERIFIED_JAXLIB = ((0, 10), (0, 11))


@functools.lru_cache(maxsize=1)
def compile_options() -> dict:
    """The compile options of this process: :data:`COMPILE_OPTIONS` on a verified jaxlib unless
    ``HBJAX_XLA_OPTIONS=0``, else none."""
    if os.environ.get("HBJAX_XLA_OPTIONS", "1") == "0" or trace_state_clean is None:
        return {}
    try:
        from jaxlib import version

        major_minor = tuple(int(p) for p in version.__version__.split(".")[:2])
    except (ImportError, ValueError):
        return {}
    lo, hi = VERIFIED_JAXLIB
    return dict(COMPILE_OPTIONS) if lo <= major_minor < hi else {}


def jit(fun=None, **kwargs):
    """:func:`jax.jit` (same arguments) with :func:`compile_options`; ``@jit``, ``jit(f, ...)`` and
    ``functools.partial(jit, ...)`` all work. With options it is a :class:`Jitted`, else the plain jit object."""
    if fun is None:
        return functools.partial(jit, **kwargs)
    if not compile_options():
        return jax.jit(fun, **kwargs)
    return Jitted(fun, **kwargs)


class Jitted:
    """Two jit objects of one function: with the options for a call at the top level, without them for a call
    inside another trace (JAX refuses compile options on a nested jit: the outer program is what compiles).
    Attributes (``lower``, ``_jit_info``, ...) are those of the top-level one."""

    def __init__(self, fun, **kwargs):
        options = {**compile_options(), **(kwargs.pop("compiler_options", None) or {})}
        self._top = jax.jit(fun, compiler_options=options, **kwargs)
        self._nested = jax.jit(fun, **kwargs)
        functools.update_wrapper(self, fun)

    def __call__(self, *args, **kwargs):
        return (self._top if trace_state_clean() else self._nested)(*args, **kwargs)

    def __getattr__(self, name):
        if name in ("_top", "_nested"):  # not set yet (copy, unpickling): no recursion
            raise AttributeError(name)
        return getattr(self._top, name)
