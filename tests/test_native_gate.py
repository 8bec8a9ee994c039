"""The native kernels' jaxlib gate (hbjax._native): on the verified jaxlib they are used; on any other the JAX
path is traced, with one RuntimeWarning per process, and gives the same solutions (against numpy.linalg.solve)."""

import warnings

import numpy as np
import pytest

from hbjax import _lu, _native


@pytest.fixture
def gate(monkeypatch):
    def set_version(v):
        monkeypatch.setattr(_native, "_jaxlib_version", lambda: v)
        _native.jaxlib_verified.cache_clear()
    yield set_version
    _native.jaxlib_verified.cache_clear()


def test_this_jaxlib_is_verified(gate):
    lo, hi = _native.VERIFIED_JAXLIB
    assert lo <= _native._jaxlib_version() < hi
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert _native.jaxlib_verified()


def test_an_unverified_jaxlib_falls_back_with_one_warning(gate, monkeypatch):
    monkeypatch.delenv("HBJAX_NATIVE_UNVERIFIED", raising=False)
    gate((0, 99))
    with pytest.warns(RuntimeWarning, match=r"jaxlib \(0, 99\) is outside the versions"):
        assert not _native.available("HBJAX_NATIVE_LU")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert not _lu.available() and not _native.available("HBJAX_NATIVE_SEARCH")  # warned once only
    rng = np.random.default_rng(3)
    J, b = rng.normal(size=(12, 12)) + 4 * np.eye(12), rng.normal(size=12)
    lu, piv, x = _lu.factor_solve(J, b)
    assert np.max(np.abs(np.asarray(x) - np.linalg.solve(J, b))) < 1e-12
    assert np.max(np.abs(np.asarray(_lu.solve(lu, piv, 2 * b)) - np.linalg.solve(J, 2 * b))) < 1e-12
    gate(None)  # no jaxlib version readable: off as well
    with pytest.warns(RuntimeWarning, match="native CPU kernels are off"):
        assert not _native.jaxlib_verified()
    monkeypatch.setenv("HBJAX_NATIVE_UNVERIFIED", "1")
    gate((0, 99))
    assert _native.jaxlib_verified()
