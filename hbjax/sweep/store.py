r"""The on-disk result table of a sweep: a folder of Parquet files, one per finished chunk.

Layout of ``DIR``::

    DIR/sweep.json              the spec and metadata (schema version, hbjax version, model, job, sets, chunk)
    DIR/parts/part-00007.parquet   the rows of chunk 7, written once, atomically (temporary file + rename)
    DIR/log.jsonl               one line per chunk computed: chunk, worker (host:pid), devices, seconds, programs, time
                                (appended after the part lands: a crash in between leaves a part unlogged)

A chunk is finished exactly when its part file exists, so a rerun with the same spec skips it (resume), and
several processes (Dask workers, via the client) never write the same file. ``DIR/parts`` is a Parquet
*dataset* that other tools read as one table: ``pyarrow.dataset.dataset("DIR/parts")``,
``pandas.read_parquet("DIR/parts")``, ``polars.scan_parquet("DIR/parts/*.parquet")``, DuckDB's
``read_parquet('DIR/parts/*.parquet')``. Each file also carries the spec in its schema metadata (key
``hbjax.sweep``), so a part file copied elsewhere still says what made it.

**Why Parquet (pyarrow) rather than Zarr.** The result is a table of mixed columns (float parameters and
outputs, integer codes, string statuses and messages), appended a chunk at a time by independent
writers; Parquet stores exactly that (typed columns, strings, one self-describing file per chunk, no
shared index to update, no lock), and every dataframe tool reads it. Zarr's model is N-d arrays of one
dtype: strings and a growing, resumable set of rows need extra conventions there.
"""

from __future__ import annotations

import json
import os
import re
import time
from pathlib import Path

import numpy as np

from .._validate import format_version

__all__ = ["SCHEMA_VERSION", "Store", "Table", "load"]

#: version of the store's layout (sweep.json, the part files' columns)
SCHEMA_VERSION = 1

_PART = re.compile(r"^part-(\d{5,})\.parquet$")


def _pa():
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:  # pragma: no cover - exercised only without the extra
        raise ImportError("hb.sweep writes Parquet through pyarrow: pip install 'hbjax[sweep]'") from None
    return pa, pq


class Store:
    """The folder of one sweep (see the module docstring). :meth:`open` checks that an existing folder
    holds the same sweep before anything is computed."""

    def __init__(self, path, meta: dict):
        self.path = Path(path)
        self.meta = meta
        self.parts = self.path / "parts"

    @classmethod
    def open(cls, path, meta: dict, *, resume: bool = True) -> "Store":
        """Create ``path`` for the sweep described by ``meta`` (its ``"identity"`` names the sweep), or reopen
        it: same identity -> resume (``resume=False`` refuses a folder with finished chunks); another
        identity -> ValueError."""
        path = Path(path)
        spec_file = path / "sweep.json"
        if spec_file.exists():
            old = _checked(json.loads(spec_file.read_text()), path)
            if old.get("identity") != meta["identity"]:
                raise ValueError(
                    f"out: {path} holds another sweep (its spec differs: {_diff(old, meta)}); "
                    "choose another folder, or delete that one")
            store = cls(path, old)
            if not resume and store.done():
                raise ValueError(f"out: {path} already holds {len(store.done())} finished chunks of this sweep; "
                                 "resume it (resume=True, --resume) or choose another folder")
            return store
        (path / "parts").mkdir(parents=True, exist_ok=True)
        tmp = spec_file.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(meta, indent=1, sort_keys=True, default=_json_default))
        os.replace(tmp, spec_file)
        return cls(path, meta)

    def done(self) -> set[int]:
        """Indices of the finished chunks (their part files exist)."""
        if not self.parts.is_dir():
            return set()
        return {int(m.group(1)) for f in os.listdir(self.parts) if (m := _PART.match(f))}

    def write(self, chunk: int, columns: dict, info: dict) -> None:
        """Write chunk ``chunk``'s rows (``columns``: name -> array/list, in table order) atomically, then log it."""
        pa, pq = _pa()
        table = pa.table(columns)
        schema_meta = {b"hbjax.sweep": json.dumps(self.meta, sort_keys=True, default=_json_default).encode()}
        table = table.replace_schema_metadata(schema_meta)
        final = self.parts / f"part-{chunk:05d}.parquet"
        tmp = self.parts / f".part-{chunk:05d}.{os.getpid()}.tmp"
        pq.write_table(table, tmp, compression="zstd")
        os.replace(tmp, final)
        with open(self.path / "log.jsonl", "a") as fh:
            fh.write(json.dumps({"chunk": chunk, **info, "time": time.time()}, default=_json_default) + "\n")

    def log(self) -> list[dict]:
        f = self.path / "log.jsonl"
        return [json.loads(line) for line in f.read_text().splitlines() if line.strip()] if f.exists() else []

    def load(self) -> "Table":
        return load(self.path)


class Table:
    """A sweep's rows, sorted by set index: ``table["beta"]`` is a NumPy column, ``table.arrow`` the
    :class:`pyarrow.Table`, ``table.meta`` the spec (sweep.json), ``table.to_pandas()`` with pandas."""

    def __init__(self, arrow, meta: dict):
        self.arrow = arrow
        self.meta = meta

    def __len__(self) -> int:
        return self.arrow.num_rows

    @property
    def columns(self) -> list[str]:
        return list(self.arrow.column_names)

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in self.arrow.column_names:
            raise KeyError(f"{name!r}: the table's columns are {self.columns}")
        return self.arrow.column(name).to_numpy(zero_copy_only=False)

    @property
    def ok(self) -> np.ndarray:
        return self["ok"]

    @property
    def complete(self) -> bool:
        return len(self) == int(self.meta["sets"]["n_sets"])

    def to_pandas(self):
        return self.arrow.to_pandas()

    def quantiles(self, column: str, q=(0.05, 0.5, 0.95)) -> dict[float, float]:
        """Quantiles of ``column`` over the ok rows."""
        v = self[column][self.ok]
        return {float(p): float(np.quantile(v, p)) for p in np.atleast_1d(q)}

    def __repr__(self) -> str:
        return f"<hb.sweep table: {len(self)} of {self.meta['sets']['n_sets']} sets, job {self.meta['job']['kind']}>"


def load(path) -> Table:
    """The table of the sweep in folder ``path`` (finished chunks only; ``table.complete`` says if all are)."""
    pa, pq = _pa()
    path = Path(path)
    spec = path / "sweep.json"
    if not spec.exists():
        raise ValueError(f"path: {path} holds no sweep (no sweep.json)")
    meta = _checked(json.loads(spec.read_text()), path)
    files = sorted(f for f in (path / "parts").iterdir() if _PART.match(f.name)) if (path / "parts").is_dir() else []
    if not files:
        return Table(pa.table({}), meta)
    table = pa.concat_tables([pq.read_table(f) for f in files])
    table = table.sort_by("set")
    return Table(table, meta)


def _checked(meta: dict, path) -> dict:
    """``meta`` (a sweep.json) if this hbjax reads its schema version; a newer one is refused (resuming or reading
    it could misread its columns)."""
    format_version(meta, SCHEMA_VERSION, what="a sweep", path=path, first=0, name="store schema version")
    return meta


def _diff(old: dict, new: dict) -> str:
    keys = [k for k in ("model", "fixed", "job", "sets", "chunk") if old.get(k) != new.get(k)]
    return ", ".join(keys) if keys else "identity"


def _json_default(v):
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    return repr(v)
