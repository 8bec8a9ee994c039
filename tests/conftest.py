import os
from pathlib import Path

os.environ.setdefault("HBJAX_SMALL", "1")  # notebooks and studies use their small CI settings

# One persistent compilation cache for the whole run, set before jax is imported: both xdist workers, the
# notebook kernels and the CLI subprocesses inherit it, so a program that several tests (or a test and a
# notebook) compile with the same shapes goes through XLA once. Tests of cold starts set their own folder.
_CACHE = Path(__file__).resolve().parent.parent / ".pytest_cache" / "jax-compilation"
os.environ.setdefault("HBJAX_CACHE_DIR", str(_CACHE))
os.environ.setdefault("JAX_COMPILATION_CACHE_DIR", os.environ["HBJAX_CACHE_DIR"])
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "0")
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_ENTRY_SIZE_BYTES", "-1")

import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)


import pytest  # noqa: E402


@pytest.fixture(autouse=True, scope="module")
def _release_compiled_programs():
    """Drop every in-memory executable after each test module: a worker otherwise holds all the programs of
    every module it ran (GBs of JIT code by the end of the run); later modules that need one again load it
    from the run's persistent cache above."""
    yield
    jax.clear_caches()
