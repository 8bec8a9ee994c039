"""Input checks run in Python before compiling; each message names the parameter and its admissible range.

Checks are skipped for traced values (inside jit/vmap/grad), where they cannot be evaluated.
"""

from __future__ import annotations

import numpy as np

from ._pytree import is_concrete


def finite(name: str, value) -> None:
    if is_concrete(value) and not np.all(np.isfinite(np.asarray(value, dtype=float))):
        raise ValueError(f"{name}: must be finite, got {value!r}")


def positive(name: str, value, *, strict: bool = True) -> None:
    finite(name, value)
    if not is_concrete(value):
        return
    v = np.asarray(value, dtype=float)
    bad = np.any(v <= 0) if strict else np.any(v < 0)
    if bad:
        rng = "> 0" if strict else ">= 0"
        raise ValueError(f"{name}: must be {rng}, got {value!r}")


def in_range(name: str, value, lo: float, hi: float, *, lo_open=False, hi_open=False) -> None:
    finite(name, value)
    if not is_concrete(value):
        return
    v = np.asarray(value, dtype=float)
    ok_lo = np.all(v > lo) if lo_open else np.all(v >= lo)
    ok_hi = np.all(v < hi) if hi_open else np.all(v <= hi)
    if not (ok_lo and ok_hi):
        lb = "(" if lo_open else "["
        rb = ")" if hi_open else "]"
        raise ValueError(f"{name}: must lie in {lb}{lo}, {hi}{rb}, got {value!r}")


def interval(name: str, bounds) -> tuple[float, float]:
    try:
        a, b = (float(x) for x in bounds)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a pair (min, max), got {bounds!r}") from None
    if not (np.isfinite(a) and np.isfinite(b)):
        raise ValueError(f"{name}: bounds must be finite, got {bounds!r}")
    if not a < b:
        raise ValueError(f"{name}: empty range, need min < max, got {bounds!r}")
    return a, b


def format_version(meta: dict, current: int, *, what: str, path, first: int = 1, key: str = "schema_version",
                   name: str = "schema version", hint: str = "upgrade hbjax") -> int:
    """The format version ``meta[key]`` of a file hbjax wrote (``first``, the oldest layout, where the file records
    none), checked: it must be an integer ≥ ``first``, and one above ``current`` (a newer hbjax's file) is refused
    with a message naming ``path``, ``what`` it is and the hbjax that wrote it, and ``hint``, so that a newer file is
    never misread, or overwritten by a resume."""
    v = meta.get(key, first)
    if not isinstance(v, int) or isinstance(v, bool) or v < first:
        raise ValueError(f"{key}: {path} records {name} {v!r}; expected an integer ≥ {first}")
    if v > current:
        raise ValueError(f"{key}: {path} is {what} of {name} {v} (written by hbjax {meta.get('hbjax_version', '?')}); "
                         f"this hbjax reads up to version {current}: {hint}")
    return v
