"""The typed-FFI call frame as Numba sees it: what every native kernel of hbjax (a Numba ``cfunc`` that XLA
calls, :mod:`hbjax._native`) needs to read its buffers. Imported only where a kernel is compiled or loaded.

A handler is a C function ``XLA_FFI_Error* f(XLA_FFI_CallFrame*)`` (``xla/ffi/api/c_api.h`` of jaxlib's
``include`` directory). It reads the call frame's argument and result buffers at their C-struct offsets
(x86-64/aarch64 LP64 layout), answers XLA's metadata query with the header's API version, and runs only in
the execute stage. The offsets hold for the jaxlib versions of :data:`hbjax._native.VERIFIED_JAXLIB`; the
kernels are not used on others (:func:`hbjax._native.available`)."""

from __future__ import annotations

import numpy as np
from numba import carray, njit, types
from numba.extending import intrinsic

__all__ = ["buffer", "frame", "ptr"]


@intrinsic
def ptr(typingctx, addr):
    """The address ``addr`` (int64) as a ``void*``."""
    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], context.get_value_type(types.voidptr))
    return types.voidptr(types.int64), codegen


@njit(cache=True)
def frame(call_frame, n_args, n_rets):
    """(run, argument addresses, result addresses) of a call frame; ``run`` is False for XLA's metadata query
    (answered here) and the stages other than execute."""
    cf = carray(call_frame, (15,), np.int64)             # XLA_FFI_CallFrame as 8-byte words
    if cf[1] != 0:                                   # extension_start: XLA's metadata query
        ext = carray(ptr(cf[1]), (4,), np.int64)
        if (ext[1] & 0xFFFFFFFF) == 1:               # XLA_FFI_Extension_Metadata
            md = carray(ptr(ext[3]), (6,), np.int64)
            md[1], md[2] = 32, 0                     # XLA_FFI_Api_Version: struct_size, extension_start
            md[3] = 0 | (3 << 32)                    # major 0, minor 3 (XLA_FFI_API_MAJOR/MINOR)
            md[4], md[5] = 0, 0                      # traits, state type id
        return False, cf, cf
    if (cf[4] & 0xFFFFFFFF) != 3:                    # only XLA_FFI_ExecutionStage_EXECUTE
        return False, cf, cf
    return True, carray(ptr(cf[9]), (n_args,), np.int64), carray(ptr(cf[14]), (n_rets,), np.int64)


@njit(cache=True)
def buffer(address):
    """(data address, dims) of an XLA_FFI_Buffer (fields: size, ext, dtype, data, rank, dims)."""
    b = carray(ptr(address), (6,), np.int64)
    return b[3], carray(ptr(b[5]), (b[4],), np.int64)
