"""hbjax._jit: the XLA compile options change how hbjax's programs compile, not what they compute; they are
set only where this jaxlib is verified to have them, and can be switched off."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import hbjax as hb
from hbjax._continuation import _driver as _continuation
from hbjax import _jit
from hbjax._continuation._palc import run_chunk


@pytest.fixture
def fresh_options():
    _jit.compile_options.cache_clear()
    yield
    _jit.compile_options.cache_clear()


def test_options_only_on_verified_jaxlib_and_switchable(monkeypatch, fresh_options):
    from jaxlib import version

    monkeypatch.delenv("HBJAX_XLA_OPTIONS", raising=False)
    lo, hi = _jit.VERIFIED_JAXLIB
    here = tuple(int(p) for p in version.__version__.split(".")[:2])
    assert _jit.compile_options() == (_jit.COMPILE_OPTIONS if lo <= here < hi else {})
    _jit.compile_options.cache_clear()
    monkeypatch.setattr(version, "__version__", f"{hi[0]}.{hi[1]}.0")
    assert _jit.compile_options() == {}
    _jit.compile_options.cache_clear()
    monkeypatch.setattr(version, "__version__", f"{lo[0]}.{lo[1]}.3")
    assert _jit.compile_options() == _jit.COMPILE_OPTIONS
    _jit.compile_options.cache_clear()
    monkeypatch.setenv("HBJAX_XLA_OPTIONS", "0")
    assert _jit.compile_options() == {}
    # what a caller passes is kept, and overrides
    f = _jit.jit(lambda x: x + 1.0, compiler_options={"xla_embed_ir_in_executable": False})
    assert dict(f._jit_info.compiler_options_kvs) == {"xla_embed_ir_in_executable": False}


def test_branch_program_with_options_equals_xla_defaults(monkeypatch):
    """The Griffin damper's FRF (exact element through the native kernel, H = 5) traced by the branch program as
    hbjax compiles it and as XLA compiles it by default: the same points, to 1e-12."""
    if not _jit.compile_options():
        pytest.skip("XLA's defaults here (another jaxlib, or HBJAX_XLA_OPTIONS=0): nothing to compare")
    model = hb.models.griffin(kd_over_k=1.0, zeta=0.01, beta=1.0, eta=0.9, delta=np.pi / 2)
    ours = hb.frf(model, omega=(0.8, 1.6), harmonics=5, warn=False)
    monkeypatch.setattr(_continuation, "_chunk_one", jax.jit(run_chunk, static_argnames=("config",)))
    default = hb.frf(model, omega=(0.8, 1.6), harmonics=5, warn=False)
    assert ours.ok and default.ok
    assert ours.y.shape == default.y.shape
    np.testing.assert_allclose(ours.y, default.y, rtol=0, atol=1e-12)


def test_nested_calls_compile_inside_the_outer_program():
    """JAX refuses compile options on a jit inside another trace: hbjax's programs then run as plain jits inside
    the caller's jit, vmap and grad, with the closed-form values."""
    f = _jit.jit(lambda x: jnp.sin(x) * x)
    x = np.array([0.3, 1.1, -2.0])
    exact = np.sin(x) * x
    np.testing.assert_allclose(f(x), exact, rtol=1e-15)
    np.testing.assert_allclose(jax.jit(lambda v: f(v) + 1.0)(x), exact + 1.0, rtol=1e-15)
    np.testing.assert_allclose(jax.vmap(f)(x), exact, rtol=1e-15)
    np.testing.assert_allclose(jax.vmap(jax.grad(f))(x), np.cos(x) * x + np.sin(x), rtol=1e-14)
    sol = jax.jit(lambda force: hb.solve(hb.models.duffing(0.05, 0.5, force), 1.2, 3).X)(0.1)
    np.testing.assert_allclose(sol, hb.solve(hb.models.duffing(0.05, 0.5, 0.1), 1.2, 3).X, rtol=0, atol=1e-12)
