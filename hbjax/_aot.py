"""Compiled programs kept on disk across processes (ahead-of-time executable serialisation).

JAX's persistent compilation cache (:func:`hbjax._config.enable_compilation_cache`) skips XLA's
compile in a new process, but every jitted program is still traced to a jaxpr and lowered to
StableHLO before the cache is even asked (0.5-1.5 s for a continuation program on a CPU). This module
skips those too: the first call of a jitted callable with a given argument structure compiles it
(``jitted.lower(...).compile()``), serialises the executable
(:mod:`jax.experimental.serialize_executable`) to ``<cache>/aot/<key>.bin``; a later process with
the same key loads and runs it without tracing.

**Contract** of :func:`persistent` (``jitted`` is a :func:`jax.jit` object):

- ``persistent(jitted)(*args, **kwargs)`` returns what ``jitted(*args, **kwargs)`` returns (bit for bit:
  it is the same XLA program, ``tests/test_aot.py``).
- The key is a SHA-256 of: the JAX/jaxlib versions, backend platform and device kind, the CPU's
  feature flags, float64 mode and the ``XLA_FLAGS``/``JAX_*`` environment; the hbjax sources (any edit
  to any ``hbjax/*.py`` invalidates every entry); the function (module, name, bytecode, defaults and the
  values its closure holds, so a captured constant counts); the jit options (static and donated
  arguments); the static arguments by value; and the dynamic arguments' tree structure (static pytree
  fields by value) with each leaf's shape, dtype and weak type. Module globals a function reads are
  not in the key (as for ``jax.jit``'s own cache); for hbjax's functions the source hash covers them.
- A call falls through to ``jitted`` unchanged (correct, just not persisted) whenever the key cannot
  be formed exactly: inside a trace (tracer leaves); a static value or a closure value without a
  canonical form (e.g. a sentinel ``object()``, as a ``jax.vmap`` wrapper holds); donated arguments; a
  JAX without ``_jit_info``; a backend other than the CPU (the only one verified to load executables in
  a fresh process). A missing or unreadable file is recompiled and rewritten. ``HBJAX_AOT=0`` switches
  the whole mechanism off.
- A miss is compiled by XLA itself, never taken from JAX's persistent cache (:func:`_fresh_compile`:
  jaxlib 0.10.2 serialises a cache-loaded executable without its kernels).

:func:`persisted` applies :func:`persistent` to the module-level jitted programs of the loaded ``hbjax``
modules for the duration of a ``with`` block (the CLI's call sites), so it follows the engine as it
changes: no program is named here. It swaps module attributes, so it is meant for a single-threaded
command; jitted functions created inside functions (closures made per call) are not reached.

Entries are not evicted (like JAX's own cache); delete ``<cache>/aot`` to reclaim the space.
"""

from __future__ import annotations

import contextlib
import dataclasses
import enum
import functools
import hashlib
import inspect
import os
import pickle
import sys
import time
import types
from pathlib import Path

import jax
import numpy as np

from ._config import cache_dir
from ._jit import Jitted

#: seconds spent per phase ("load", "compile", "run") and hit/miss counts, for ``--timings``
STATS: dict[str, float] = {}


class _Uncanonical(Exception):
    """A value has no process-independent canonical form: the call is not persisted."""


def enabled() -> bool:
    return os.environ.get("HBJAX_AOT", "1") not in ("0", "false", "no", "")


def store_dir() -> Path:
    return cache_dir().parent / "aot"


def _add(name: str, value: float) -> None:
    STATS[name] = STATS.get(name, 0.0) + value


# -- canonical encoding of static values --------------------------------------------------------

def _canon(v, depth: int = 0):
    """A nested tuple of str/bytes/numbers equal across processes iff ``v`` is the same static value."""
    if depth > 40:
        raise _Uncanonical("too deep")
    d = depth + 1
    if v is None or isinstance(v, (bool, int, float, complex, str, bytes)):
        return (type(v).__name__, repr(v))
    if isinstance(v, enum.Enum):
        return ("enum", _type_name(type(v)), v.name)
    if isinstance(v, (np.ndarray, np.generic)):
        a = np.asarray(v)
        if a.dtype == object:
            raise _Uncanonical("object array")
        return ("ndarray", str(a.dtype), a.shape, hashlib.sha256(np.ascontiguousarray(a).tobytes()).hexdigest())
    if isinstance(v, jax.tree_util.PyTreeDef):
        return _canon_treedef(v, d)
    if isinstance(v, type):
        return ("type", _type_name(v))
    if isinstance(v, inspect.Signature):
        return ("signature", str(v))
    if isinstance(v, (types.FunctionType, functools.partial)) or _is_jitted(v):
        return _canon_function(v, d)
    if isinstance(v, (tuple, list, frozenset, set)):
        items = [_canon(x, d) for x in v]
        if isinstance(v, (set, frozenset)):
            items.sort(key=repr)
        return ("seq", _type_name(type(v)), tuple(items))
    if isinstance(v, dict):
        return ("dict", _type_name(type(v)), tuple(sorted(((repr(k), _canon(x, d)) for k, x in v.items()))))
    if dataclasses.is_dataclass(v):
        return ("dataclass", _type_name(type(v)),
                tuple((f.name, _canon(getattr(v, f.name), d)) for f in dataclasses.fields(v)))
    raise _Uncanonical(f"no canonical form for {type(v).__name__}")


def _type_name(t: type) -> str:
    if "<locals>" in t.__qualname__:
        raise _Uncanonical(f"local class {t.__qualname__}")
    return f"{t.__module__}.{t.__qualname__}"


def _canon_function(f, depth: int):
    """A function by its module, name, bytecode, defaults and the values its closure holds (each again
    canonical: a vmap wrapper's ``in_axes``, a captured basis); a jit object by the function it wraps."""
    if isinstance(f, functools.partial):
        return ("partial", _canon_function(f.func, depth + 1), _canon(f.args, depth + 1),
                _canon(dict(f.keywords), depth + 1))
    if not isinstance(f, types.FunctionType):
        inner = getattr(f, "__wrapped__", None)
        if inner is None or not _is_jitted(f):
            raise _Uncanonical(f"callable {type(f).__name__}")
        return ("jit", _canon_function(inner, depth + 1))
    name = ("function", f.__module__, f.__qualname__, _code_digest(f.__code__))
    if id(f) in _IN_PROGRESS:  # a closure that refers to itself (a decorator's wrapper): named, not expanded
        return name
    _IN_PROGRESS.add(id(f))
    try:
        cells = tuple(_canon(c.cell_contents, depth + 1) for c in (f.__closure__ or ()))
        return (*name, _canon(f.__defaults__, depth + 1), _canon(f.__kwdefaults__, depth + 1), cells)
    finally:
        _IN_PROGRESS.discard(id(f))


_IN_PROGRESS: set[int] = set()


def _code_digest(code: types.CodeType) -> str:
    h = hashlib.sha256(code.co_code)
    for c in code.co_consts:
        h.update(_code_digest(c).encode() if isinstance(c, types.CodeType) else repr(c).encode())
    h.update(repr(code.co_names).encode())
    return h.hexdigest()


def _canon_treedef(td, depth: int):
    if td.num_nodes == 1 and td.num_leaves == 1 and td.node_data() is None:
        return "*"
    kind, aux = td.node_data()
    return (_type_name(kind), _canon(aux, depth + 1), tuple(_canon_treedef(c, depth + 1) for c in td.children()))


def _leaf_signature(x):
    if isinstance(x, jax.core.Tracer):
        raise _Uncanonical("tracer")
    if isinstance(x, (jax.Array, np.ndarray, np.generic)):
        return (tuple(x.shape), str(x.dtype), bool(getattr(x, "weak_type", False)))
    if isinstance(x, (bool, int, float, complex)):  # a dynamic Python scalar: a weakly typed array
        return ("py", type(x).__name__)
    raise _Uncanonical(f"leaf of type {type(x).__name__}")


#: hbjax's environment variables that change what a program compiles to (kernels traced, XLA's options)
_COMPILE_SWITCHES = ("HBJAX_NATIVE_LU", "HBJAX_NATIVE_SEARCH", "HBJAX_XLA_OPTIONS")


@functools.lru_cache(maxsize=1)
def _environment_digest() -> str:
    """Everything outside the call that decides the executable (computed once per process)."""
    h = hashlib.sha256()
    import jaxlib

    dev = jax.devices()[0]
    h.update(repr((jax.__version__, jaxlib.__version__, dev.platform, dev.device_kind,
                   getattr(dev.client, "platform_version", ""), bool(jax.config.jax_enable_x64),
                   str(jax.config.jax_default_matmul_precision), sys.version_info[:2])).encode())
    h.update(repr(sorted((k, v) for k, v in os.environ.items()
                         if k == "XLA_FLAGS" or k.startswith("JAX_") or k in _COMPILE_SWITCHES)).encode())
    h.update(_cpu_flags().encode())
    root = Path(__file__).resolve().parent
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def _cpu_flags() -> str:
    """The host CPU's feature flags: an executable compiled for one CPU may not run on another."""
    import platform

    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith(("flags", "Features")):
                    return platform.machine() + line
    except OSError:
        pass
    return platform.machine() + platform.processor()


@functools.lru_cache(maxsize=1)
def _prepare_backend() -> None:
    """Register the CPU LAPACK kernels a deserialised executable calls (JAX registers them lazily, on the
    first lowering of a linear-algebra op; running an executable that needs them before would crash), and
    hbjax's own FFI kernels (Newton's LU, :mod:`hbjax._lu`, and the Jenkins loop search,
    :mod:`hbjax.elements.jenkins._loop_ffi`)."""
    from jaxlib import lapack

    from . import _lu
    from .elements.jenkins import native_available, register_native

    lapack.prepare_lapack_call("getrf_ffi", np.dtype(np.float64))
    for available, register in ((_lu.available, _lu.register), (native_available, register_native)):
        if available():
            register()


def _platform_supported() -> bool:
    """Only the CPU backend is verified here (executables loaded and run in a fresh process)."""
    return jax.default_backend() == "cpu"


# -- the persistent wrapper ---------------------------------------------------------------------

class _Persistent:
    """``persistent(jitted)``: see the module docstring for the contract."""

    def __init__(self, jitted):
        self.jitted = jitted
        self._memo: dict[str, object] = {}
        info = getattr(jitted, "_jit_info", None)
        self._ok = info is not None and not info.donate_argnums and not info.donate_argnames
        if self._ok:
            self._static_nums = frozenset(info.static_argnums)
            self._static_names = frozenset(info.static_argnames)
            try:
                self._fun_key = (_canon_function(jitted, 0), info.static_argnums, info.static_argnames,
                                 info.keep_unused, info.compiler_options_kvs)
            except _Uncanonical:
                self._ok = False
        functools.update_wrapper(self, jitted)

    def __call__(self, *args, **kwargs):
        if not (self._ok and enabled() and _platform_supported()):
            return self.jitted(*args, **kwargs)
        dyn_args = tuple(a for i, a in enumerate(args) if i not in self._static_nums)
        dyn_kwargs = {k: v for k, v in kwargs.items() if k not in self._static_names}
        try:
            key = self._key(args, kwargs, dyn_args, dyn_kwargs)
        except _Uncanonical:
            return self.jitted(*args, **kwargs)
        compiled = self._memo.get(key)
        if compiled is None:
            compiled = self._load(key) or self._compile(key, args, kwargs)
            self._memo[key] = compiled
        t0 = time.perf_counter()
        out = compiled(*dyn_args, **dyn_kwargs)
        _add("run_s", time.perf_counter() - t0)
        return out

    def _key(self, args, kwargs, dyn_args, dyn_kwargs) -> str:
        statics = (tuple((i, a) for i, a in enumerate(args) if i in self._static_nums),
                   tuple(sorted((k, v) for k, v in kwargs.items() if k in self._static_names)))
        leaves, treedef = jax.tree_util.tree_flatten((dyn_args, dyn_kwargs))
        parts = (_environment_digest(), self._fun_key, _canon(statics), _canon_treedef(treedef, 0),
                 tuple(_leaf_signature(x) for x in leaves))
        return hashlib.sha256(repr(parts).encode()).hexdigest()

    def _load(self, key: str):
        path = store_dir() / f"{key}.bin"
        if not path.exists():
            return None
        from jax.experimental import serialize_executable

        t0 = time.perf_counter()
        try:
            _prepare_backend()
            payload, in_tree, out_tree = pickle.loads(path.read_bytes())
            compiled = serialize_executable.deserialize_and_load(payload, in_tree, out_tree)
        except Exception:  # a truncated or foreign file: recompile and overwrite
            return None
        _add("load_s", time.perf_counter() - t0)
        _add("hits", 1)
        return compiled

    def _compile(self, key: str, args, kwargs):
        from jax.experimental import serialize_executable

        t0 = time.perf_counter()
        compiled = _fresh_compile(self.jitted.lower(*args, **kwargs))
        _add("compile_s", time.perf_counter() - t0)
        _add("misses", 1)
        try:
            blob = pickle.dumps(serialize_executable.serialize(compiled))
            d = store_dir()
            d.mkdir(parents=True, exist_ok=True)
            tmp = d / f".{key}.{os.getpid()}.tmp"
            tmp.write_bytes(blob)
            os.replace(tmp, d / f"{key}.bin")
        except Exception:  # not serialisable on this backend, or a read-only cache: run it unpersisted
            pass
        return compiled


def _fresh_compile(lowered):
    """Compile ``lowered`` by XLA itself, never from JAX's persistent cache: with jaxlib 0.10.2 an
    executable *loaded* from that cache serialises without its kernels (a later process fails with
    "Function ... not found"). An explicitly set default (``xla_embed_ir_in_executable=False``, no
    effect on the code) gives the compile a cache key of its own, and an infinite minimum compile
    time keeps such entries out of the cache, so that key never hits."""
    if not jax.config.jax_compilation_cache_dir:
        return lowered.compile()
    old = jax.config.jax_persistent_cache_min_compile_time_secs
    jax.config.update("jax_persistent_cache_min_compile_time_secs", float("inf"))
    try:
        return lowered.compile(compiler_options={"xla_embed_ir_in_executable": False})
    finally:
        jax.config.update("jax_persistent_cache_min_compile_time_secs", old)


def persistent(jitted):
    """Wrap a :func:`jax.jit` object so its executables survive the process (module docstring)."""
    return jitted if isinstance(jitted, _Persistent) else _Persistent(jitted)


def _is_jitted(v) -> bool:
    return isinstance(v, Jitted) or (type(v).__name__ == "PjitFunction" and hasattr(v, "lower"))


@contextlib.contextmanager
def persisted(package: str = "hbjax"):
    """Within the block, every module-level jitted program of the loaded ``package.*`` modules runs
    through :func:`persistent`; the original objects are restored on exit. Import what the block
    calls before entering it (modules imported inside are not wrapped)."""
    if not enabled():
        yield
        return
    wrappers: dict[int, _Persistent] = {}
    patched = []
    for name, mod in list(sys.modules.items()):
        if mod is None or not (name == package or name.startswith(package + ".")):
            continue
        for attr, value in list(vars(mod).items()):
            if _is_jitted(value):
                w = wrappers.setdefault(id(value), _Persistent(value))
                if w._ok:
                    patched.append((mod, attr, value))
                    setattr(mod, attr, w)
    try:
        yield
    finally:
        for mod, attr, value in patched:
            setattr(mod, attr, value)
