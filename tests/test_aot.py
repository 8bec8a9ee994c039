"""hbjax._aot: executables kept across processes give bit-identical results to a plain jitted call, and
every case whose key cannot be formed exactly falls through to the jitted function."""

import functools
import json
import os
import subprocess
import sys
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from hbjax import _aot

ROOT = Path(__file__).resolve().parent.parent

# a forced Duffing solve: LAPACK (the Newton's linear solves), a while_loop, static options, hbjax pytrees
SCRIPT = r"""
import json, sys
import hbjax as hb
from hbjax import _aot
from hbjax._config import enable_compilation_cache
enable_compilation_cache()
model = hb.models.duffing(zeta=0.05, gamma=0.5, force=float(sys.argv[1]))
if sys.argv[2] == "aot":
    with _aot.persisted():
        sol = hb.solve(model, omega=1.2, harmonics=5)
else:
    sol = hb.solve(model, omega=1.2, harmonics=5)
print(json.dumps({"X": [float(x).hex() for x in sol.X], "status": int(sol.status), "stats": _aot.STATS}))
"""


def _run(tmp_path, force, mode, **switches):
    env = {**os.environ, "HBJAX_CACHE_DIR": str(tmp_path / "jax"), "PYTHONPATH": str(ROOT), **switches}
    env.pop("HBJAX_AOT", None)
    out = subprocess.run([sys.executable, "-c", SCRIPT, str(force), mode], env=env, capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.slow  # five CLI-like subprocesses
def test_executables_across_processes_match_plain_jit(tmp_path):
    # 1. plain jit fills JAX's persistent cache (the state of every machine that ran the CLI before)
    ref = _run(tmp_path, 0.1, "jit")
    # 2. first AOT process: a miss, compiled by XLA itself (an executable loaded from JAX's cache would
    #    serialise without its kernels), written; 3. second: loaded, nothing compiled; same bits as plain jit
    first = _run(tmp_path, 0.1, "aot")
    second = _run(tmp_path, 0.1, "aot")
    assert ref["status"] == first["status"] == second["status"] == 0
    assert first["X"] == ref["X"] and second["X"] == ref["X"]
    assert first["stats"]["misses"] >= 2 and "hits" not in first["stats"]
    assert second["stats"]["hits"] == first["stats"]["misses"] and "misses" not in second["stats"]
    # another parameter value is a dynamic leaf: the same executables, and the plain-jit answer for it
    other = _run(tmp_path, 0.12, "aot")
    assert other["stats"]["hits"] == first["stats"]["misses"] and "misses" not in other["stats"]
    assert other["X"] == _run(tmp_path, 0.12, "jit")["X"]


def test_a_compile_switch_keys_other_executables(tmp_path):
    """An executable stored with the native LU kernel is not loaded by a process with ``HBJAX_NATIVE_LU=0``
    (it compiles its own, JAX's LAPACK path: nothing to register), and the two give the same solution to 1e-13."""
    native = _run(tmp_path, 0.1, "aot")
    lapack = _run(tmp_path, 0.1, "aot", HBJAX_NATIVE_LU="0")
    assert native["status"] == lapack["status"] == 0
    assert lapack["stats"]["misses"] >= 2 and "hits" not in lapack["stats"]
    x, y = (np.array([float.fromhex(v) for v in r["X"]]) for r in (native, lapack))
    assert np.max(np.abs(x - y)) <= 1e-13 * np.max(np.abs(x))


@functools.partial(jax.jit, static_argnames=("n",))
def _power_solve(A, b, n):
    x = jnp.linalg.solve(A, b)
    return x ** n


def test_static_arguments_shapes_and_tracers(tmp_path, monkeypatch):
    monkeypatch.setenv("HBJAX_CACHE_DIR", str(tmp_path / "jax"))
    f = _aot.persistent(_power_solve)
    A = np.array([[3.0, 1.0], [1.0, 2.0]])
    b = np.array([1.0, 0.5])
    x = np.linalg.solve(A, b)
    before = dict(_aot.STATS)
    np.testing.assert_allclose(f(A, b, n=2), x ** 2, rtol=1e-14)
    np.testing.assert_allclose(f(A, b, n=3), x ** 3, rtol=1e-14)  # a static value is part of the key
    A3 = np.diag([2.0, 4.0, 5.0])
    np.testing.assert_allclose(f(A3, np.ones(3), n=2), (1 / np.diag(A3)) ** 2, rtol=1e-14)  # a new shape
    assert _aot.STATS.get("misses", 0) - before.get("misses", 0) == 3
    assert len(list((tmp_path / "aot").glob("*.bin"))) == 3
    # inside a trace the wrapper is the jitted function itself (tracer leaves are never keyed)
    g = jax.jit(lambda A, b: f(A, b, n=2).sum())
    np.testing.assert_allclose(g(A, b), (x ** 2).sum(), rtol=1e-14)
    assert _aot.STATS.get("misses", 0) - before.get("misses", 0) == 3


def test_closures_are_keyed_by_what_they_capture(tmp_path, monkeypatch):
    monkeypatch.setenv("HBJAX_CACHE_DIR", str(tmp_path / "jax"))

    def scaled(scale):
        return jax.jit(lambda v: scale * jnp.sin(v))

    v = np.linspace(0.0, 1.0, 4)
    f2, f3 = _aot.persistent(scaled(2.0)), _aot.persistent(scaled(3.0))
    assert f2._ok and f3._ok
    np.testing.assert_allclose(f2(v), 2.0 * np.sin(v), rtol=1e-15)
    np.testing.assert_allclose(f3(v), 3.0 * np.sin(v), rtol=1e-15)  # same code, another captured value
    assert len(list((tmp_path / "aot").glob("*.bin"))) == 2
    sentinel = object()  # no canonical form: not persisted, still correct
    opaque = jax.jit(lambda v: v + (1.0 if sentinel is not None else 0.0))
    assert not _aot.persistent(opaque)._ok
    np.testing.assert_allclose(_aot.persistent(opaque)(v), v + 1.0)
    # a vmap wrapper holds a sentinel axis name: falls through instead of conflating in_axes
    assert not _aot.persistent(jax.jit(jax.vmap(jnp.sin)))._ok
