"""hbjax's native CPU kernels: Numba ``cfunc`` handlers that XLA calls through the typed FFI
(``jax.ffi.ffi_call``), one kernel where a few hundred small XLA kernels would spend their time being launched.
Two kinds: the Jenkins element's loop search (:mod:`hbjax.elements.jenkins._loop_ffi`) and Newton's small dense LU
(:mod:`._lu`). Each runs on the CPU backend with Numba installed unless its switch is ``0``; elsewhere (GPU)
hbjax traces JAX's own operations. The call frame as Numba reads it: :mod:`._ffi`.

**Version gate.** :mod:`._ffi` reads XLA's C call frame at fixed offsets (``xla/ffi/api/c_api.h``, FFI API 0.3),
which no API guarantees: a jaxlib with another layout would hand the kernels wrong pointers. The kernels are
therefore used only on the jaxlib versions whose header was checked against those offsets
(:data:`VERIFIED_JAXLIB`); on any other jaxlib the JAX path is traced instead, with one warning per process
(``HBJAX_NATIVE_UNVERIFIED=1`` forces the kernels, at the user's risk)."""

from __future__ import annotations

import functools
import importlib.util
import os
import warnings

import jax

__all__ = ["Kernels", "VERIFIED_JAXLIB", "available", "jaxlib_verified", "register"]

#: (lowest, first unverified) jaxlib (major, minor) whose call-frame layout :mod:`._ffi` was checked against
VERIFIED_JAXLIB = ((0, 10), (0, 11))

_registered: set[str] = set()


def _jaxlib_version() -> tuple[int, int] | None:
    try:
        from jaxlib import version

        return tuple(int(p) for p in version.__version__.split(".")[:2])
    except (ImportError, ValueError):
        return None


@functools.lru_cache(maxsize=1)
def jaxlib_verified() -> bool:
    """Whether this jaxlib is in :data:`VERIFIED_JAXLIB` (or ``HBJAX_NATIVE_UNVERIFIED=1``); if not, warns once
    that the native kernels are off."""
    found = _jaxlib_version()
    lo, hi = VERIFIED_JAXLIB
    if found is not None and lo <= found < hi or os.environ.get("HBJAX_NATIVE_UNVERIFIED", "0") == "1":
        return True
    warnings.warn(f"hbjax's native CPU kernels are off: jaxlib {found} is outside the versions whose XLA call-frame "
                  f"layout they were verified against ({lo} <= version < {hi}); JAX's own operations are used "
                  "(same results, slower). HBJAX_NATIVE_UNVERIFIED=1 forces the kernels.", RuntimeWarning,
                  stacklevel=3)
    return False


def available(switch: str) -> bool:
    """Whether a native kernel is used: Numba installed, the CPU backend, the environment variable ``switch``
    not ``0``, and a verified jaxlib (:func:`jaxlib_verified`)."""
    return (os.environ.get(switch, "1") != "0" and importlib.util.find_spec("numba") is not None
            and jax.default_backend() == "cpu" and jaxlib_verified())


def register(handlers: dict) -> None:
    """Register with XLA the handlers ({target name: Numba cfunc}) not registered yet in this process."""
    for name, handler in handlers.items():
        if name not in _registered:
            jax.ffi.register_ffi_target(name, jax.ffi.pycapsule(handler.address), platform="cpu")
            _registered.add(name)


class Kernels:
    """One family of native kernels: the environment variable that switches it off, and the module (imported,
    with Numba, on first registration) whose handlers (attribute names) XLA calls by target name."""

    def __init__(self, switch: str, module: str, handlers: dict[str, str]):
        self.switch, self.module, self.handlers = switch, module, handlers

    def available(self) -> bool:
        """Whether these kernels are used (:func:`available`)."""
        return available(self.switch)

    def register(self) -> None:
        """Register them with XLA (once per process; also before AOT executables load)."""
        if _registered.issuperset(self.handlers):
            return
        mod = importlib.import_module(self.module)
        register({target: getattr(mod, name) for target, name in self.handlers.items()})
