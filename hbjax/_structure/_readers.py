"""Reading finite-element matrices from the files people have: MATLAB ``.mat`` (``scipy.io.loadmat``, format 5 up
to v7; v7.3 files are HDF5 and need h5py), Matrix Market ``.mtx`` (``scipy.io.mmread``, one matrix per file) and
NumPy ``.npz`` (``numpy.savez`` arrays, or a sparse matrix written by ``scipy.sparse.save_npz``).

Sparse matrices stay sparse (``scipy.sparse.csr_array``); vectors come back as 1-D arrays and strings (a cell array
or a string array of DOF labels) as a tuple of str.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["read_matrices"]

_SPARSE_NPZ = {"format", "shape", "data"}


def _clean(value):
    import scipy.sparse as sp

    if sp.issparse(value):
        return sp.csr_array(value)
    arr = np.asarray(value)
    if arr.dtype == object:                                   # a MATLAB cell array (of labels)
        return tuple(str(np.asarray(v).ravel()[0]) if np.size(v) else "" for v in arr.ravel())
    if arr.dtype.kind in "US":
        return tuple(str(v).strip() for v in arr.ravel())
    if arr.ndim == 2 and 1 in arr.shape:                      # MATLAB column/row vectors
        return arr.ravel().astype(float)
    if arr.ndim == 0:
        return float(arr)
    return arr.astype(float)


def read_matrices(path, names=None) -> dict:
    """The matrices (and vectors, labels) in ``path`` as ``{name: array}``; ``names`` (optional) keeps those
    names only and raises ValueError naming ``names`` for one that is missing.

    ``.mat``: every variable not starting with ``__``; ``.mtx``: ``{file stem: matrix}``; ``.npz``: every array,
    or ``{file stem: matrix}`` for a file of ``scipy.sparse.save_npz``.
    """
    import scipy.io
    import scipy.sparse as sp

    p = Path(path)
    if not p.is_file():
        raise ValueError(f"path: no such file {str(p)!r}")
    suffix = p.suffix.lower()
    if suffix == ".mat":
        try:
            raw = scipy.io.loadmat(p, squeeze_me=False)
        except NotImplementedError:
            raise ValueError(f"path: {p.name} is a MATLAB v7.3 (HDF5) file; save it with save(..., '-v7') or read "
                             "it with h5py") from None
        out = {k: _clean(v) for k, v in raw.items() if not k.startswith("__")}
    elif suffix == ".mtx":
        out = {p.stem: _clean(scipy.io.mmread(p))}
    elif suffix == ".npz":
        with np.load(p, allow_pickle=False) as z:
            keys = set(z.files)
            if _SPARSE_NPZ <= keys:
                out = {p.stem: sp.csr_array(sp.load_npz(p))}
            else:
                out = {k: _clean(z[k]) for k in z.files}
    else:
        raise ValueError(f"path: unknown format {suffix!r}; expected .mat, .mtx or .npz")
    if names is not None:
        missing = [k for k in names if k not in out]
        if missing:
            raise ValueError(f"names: {missing} not in {p.name} (it holds {sorted(out)})")
        out = {k: out[k] for k in names}
    return out
