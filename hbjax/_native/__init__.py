"""hbjax's native CPU kernels: Numba ``cfunc`` handlers that XLA calls through the typed FFI
(``jax.ffi.ffi_call``), one kernel where a few hundred small XLA kernels would spend their time being launched.
Two kinds: the Jenkins element's loop search (:mod:`hbjax.elements.jenkins._loop_ffi`) and Newton's small dense LU
(:mod:`._lu`). Each runs on the CPU backend with Numba installed unless its switch is ``0``; elsewhere (GPU)
hbjax traces JAX's own operations. The call frame as Numba reads it: :mod:`._ffi`."""

from __future__ import annotations

import ctypes
import importlib.util
import os

import jax

__all__ = ["Kernels", "available", "register"]

_registered: set[str] = set()


def available(switch: str) -> bool:
    """Whether a native kernel is used: Numba installed, the CPU backend, and the environment variable
    ``switch`` not ``0``."""
    return (os.environ.get(switch, "1") != "0" and importlib.util.find_spec("numba") is not None
            and jax.default_backend() == "cpu")


def register(handlers: dict) -> None:
    """Register with XLA the handlers ({target name: Numba cfunc}) not registered yet in this process."""
    new = ctypes.pythonapi.PyCapsule_New
    new.restype, new.argtypes = ctypes.py_object, [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_void_p]
    for name, handler in handlers.items():
        if name not in _registered:
            jax.ffi.register_ffi_target(name, new(handler.address, b"xla._CUSTOM_CALL_TARGET", None), platform="cpu")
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
