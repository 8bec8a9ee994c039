"""Process-wide JAX settings: float64 everywhere, and an optional persistent compilation cache."""

from __future__ import annotations

import os
from pathlib import Path

import jax

#: the package version (also ``hbjax.__version__``; pyproject.toml holds the same string)
__version__ = "0.2.0.dev0"

jax.config.update("jax_enable_x64", True)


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

