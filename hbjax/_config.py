"""Process-wide JAX settings: float64 everywhere, and an optional persistent compilation cache."""

from __future__ import annotations

import ctypes
import os
import sys
from pathlib import Path

import jax

#: the package version (also ``hbjax.__version__``; pyproject.toml holds the same string)
__version__ = "0.2.0.dev0"

jax.config.update("jax_enable_x64", True)


def single_threaded_blas() -> bool:
    """One OpenBLAS thread in the LAPACK that jaxlib's CPU kernels call (scipy's ``libscipy_openblas``) when
    ``OPENBLAS_NUM_THREADS`` is 1 (hbjax's default, ``hbjax/__init__.py``; a user's other choice is left alone).
    Returns whether it set it.

    ``OPENBLAS_NUM_THREADS=1`` (set in ``hbjax/__init__.py``) is read only when the library loads; a program that
    imported ``scipy.linalg`` before hbjax has it loaded with one thread per core already. Its threaded ``getrf``
    (n ≳ 160) then costs 160-240 ms per LU on a busy 2-core machine instead of 0.3-0.5 ms (issue 29: the
    condensed chain's per point jumped 20 → 772 ms from 8 to 16 contacts, 88 → 176 unknowns;
    ``benchmarks/README.md``, "Structures at scale"), so it is set at run time through the library's own
    ``scipy_openblas_set_num_threads``. Linux only (``/proc/self/maps`` names the loaded library); elsewhere a
    no-op.
    """
    if os.environ.get("OPENBLAS_NUM_THREADS") != "1" or "scipy.linalg" not in sys.modules or \
            not os.path.exists("/proc/self/maps"):
        return False
    try:
        with open("/proc/self/maps") as f:
            paths = {line.split()[-1] for line in f if "scipy_openblas" in line and line.rstrip().endswith(".so")}
        done = False
        for path in paths:
            lib = ctypes.CDLL(path)
            fn = getattr(lib, "scipy_openblas_set_num_threads", None) or getattr(lib, "openblas_set_num_threads",
                                                                               None)
            if fn is not None:
                fn(1)
                done = True
        return done
    except OSError:
        return False


single_threaded_blas()


def cache_dir() -> Path:
    """User cache folder for compiled XLA executables (``$HBJAX_CACHE_DIR`` or ``~/.cache/hbjax/jax``)."""
    root = os.environ.get("HBJAX_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "hbjax", "jax"
    )
    return Path(root)


def enable_compilation_cache() -> Path:
    """Turn on JAX's persistent compilation cache so a second process skips compilation.

    Every compiled executable is kept (no minimum compile time), which is what makes a second CLI run fast.
    """
    path = cache_dir()
    path.mkdir(parents=True, exist_ok=True)
    jax.config.update("jax_compilation_cache_dir", str(path))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", -1)
    return path

