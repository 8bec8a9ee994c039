"""Branch files that last: CSV (one row per point), NPZ (all arrays) and JSON (metadata, events, versions).

:func:`save_branch` writes ``name.csv``, ``name.npz`` and ``name.json`` into a folder; :func:`load_branch`
takes that folder (or either file) and rebuilds the :class:`hbjax.Branch` from the NPZ and the JSON (model,
basis, status, events, stability), so the loaded branch can be plotted, re-saved, continued or switched like
the original::

    paths = hb.io.save_branch(branch, "out")   # out/branch.csv, out/branch.npz, out/branch.json
    again = hb.io.load_branch("out")           # = load_branch(paths["npz"]) = load_branch(paths["json"])

**Format (schema version 2).** The JSON carries ``schema_version`` and the ``hbjax_version`` that wrote it
(the NPZ carries the same ``schema_version`` as a 0-d array, so each file says what it is; the CSV is a plain
table for spreadsheets, not read back),
the problem (``kind``, ``param``, ``omega``; the harmonic basis; the model as the import path of its
``@model_constructor`` plus its numeric parameters and static arguments), the status, the events and the
scalar entries of ``branch.info``. The NPZ holds plain numeric arrays only and is read with
``allow_pickle=False``: a file with an object array is refused. Files are byte-for-byte reproducible:
save → load → save writes identical files (fixed ZIP timestamps, sorted keys).

Version 1 files (hbjax 0.1.0: no ``schema_version``) lack the model's constructor; their arrays and
metadata still load with :func:`load_branch_arrays`, and :func:`load_branch` rebuilds them when given the
model (``load_branch(path, model=m)``). A file from a newer schema is refused with a message naming both
versions (upgrade hbjax to read it).
"""

from __future__ import annotations

import csv
import importlib
import io as _bytes_io
import json
import zipfile
from pathlib import Path
from typing import Any

import jax.numpy as jnp
import numpy as np

from ._continuation._branch import Branch, Event
from ._problem import AbstractProblem, Autonomous, ForcedFRF, ForcedInParam, problem_for
from ._results import RESULTS
from ._validate import format_version
from .fourier import HarmonicBasis
from .model import Model
from ._structure import read_matrices as read_matrices  # finite-element matrices from .mat/.mtx/.npz

_PROBLEMS = {cls.__name__: cls for cls in (ForcedFRF, ForcedInParam, Autonomous)}

__all__ = ["SCHEMA_VERSION", "save_branch", "load_branch", "load_branch_arrays", "branch_metadata", "read_matrices"]

#: version of the JSON/NPZ layout written by :func:`save_branch`
SCHEMA_VERSION = 2

_LAYOUT = "X rows: [c0 | c1, s1 | c2, s2 ...] (harmonic-major), each block n_dof values"
_ZIP_DATE = (1980, 1, 1, 0, 0, 0)


# ---------------------------------------------------------------------------------------------
# the one place that knows how a problem (model + basis + continuation parameter) is written
# ---------------------------------------------------------------------------------------------
def problem_to_dict(problem: AbstractProblem) -> dict[str, Any]:
    """JSON description of a problem: ``kind`` (its type: ForcedFRF, ForcedInParam, Autonomous), ``param``,
    ``omega`` (the fixed frequency of ForcedInParam, else None), the basis and the model (constructor
    import path, numeric params, static arguments; ``constructor`` is None for a model built directly)."""
    model, basis = problem.model, problem.basis
    builder = model.builder
    constructor = None if builder is None else f"{builder.fn.__module__}:{builder.fn.__qualname__}"
    omega = getattr(problem, "omega", None) if isinstance(problem, ForcedInParam) else None
    return {
        "kind": type(problem).__name__,
        "param": problem.param,
        "omega": None if omega is None else float(np.asarray(omega)),
        "basis": {"harmonics": [int(h) for h in basis.harmonics], "n_dof": int(basis.n_dof),
                  "n_time": int(basis.n_time)},
        "model": {"constructor": constructor,
                  "params": {k: np.asarray(v).tolist() for k, v in model.params.items()},
                  "static": {} if builder is None else {k: v for k, v in builder.static_items}},
    }


def problem_from_dict(d: dict[str, Any], model: Model | None = None) -> AbstractProblem:
    """Inverse of :func:`problem_to_dict`; ``model`` replaces the stored one (needed when it was built
    directly with ``hb.Model``, or to load a file whose constructor cannot be imported). Version-1 kinds
    (``"forced"``, ``"autonomous"``) map to the problem type of their parameter."""
    basis = HarmonicBasis(tuple(d["basis"]["harmonics"]), d["basis"]["n_dof"], d["basis"]["n_time"])
    if model is None:
        model = _rebuild_model(d["model"])
    kind = d["kind"]
    if kind == "ForcedFRF":
        return ForcedFRF(model, basis)
    if kind == "ForcedInParam":
        return ForcedInParam(model, basis, d["param"], d["omega"])
    if kind == "Autonomous":
        return Autonomous(model, basis, d["param"])
    if kind in ("forced", "autonomous"):
        return problem_for(model, basis, d["param"], d.get("omega"))
    raise ValueError(f"kind: unknown problem type {kind!r} in the file; this hbjax knows {sorted(_PROBLEMS)}")


def _rebuild_model(m: dict[str, Any]) -> Model:
    path = m.get("constructor")
    if path is None:
        raise ValueError("model: the branch's model was built directly with hb.Model (no constructor to "
                         "rebuild it from); pass it: load_branch(path, model=...)")
    module, _, name = path.partition(":")
    try:
        fn = importlib.import_module(module)
        for part in name.split("."):
            fn = getattr(fn, part)
    except (ImportError, AttributeError) as err:
        raise ValueError(f"model: cannot import the constructor {path!r} ({err}); pass the model: "
                         "load_branch(path, model=...)") from None
    from .models import duffing

    # only a @model_constructor is called (they all share the wrapper's code object): a file cannot name
    # an arbitrary callable
    if getattr(fn, "__code__", None) is not duffing.__code__:
        raise ValueError(f"model: {path!r} is not an hbjax @model_constructor")
    params = {k: jnp.asarray(v, dtype=float) for k, v in m["params"].items()}
    return fn(**m["static"], **params)


# ---------------------------------------------------------------------------------------------
# writing
# ---------------------------------------------------------------------------------------------
def _numeric(v) -> bool:
    try:
        a = np.asarray(v)
    except Exception:  # noqa: BLE001  (anything numpy cannot take is simply not numeric)
        return False
    return a.dtype.kind in "biufc"


def _json_scalar(v) -> bool:
    return isinstance(v, (bool, int, float, str)) and not isinstance(v, np.generic) or v is None


def _split_extras(extras: dict, prefix: str) -> tuple[dict, dict]:
    """``(json part, npz part)`` of an info/event-data dict: plain scalars and strings to JSON, numeric
    arrays to the NPZ under ``prefix + key``; other values (objects) are not written."""
    js, arrays = {}, {}
    for k, v in sorted(extras.items()):
        if _json_scalar(v):
            js[k] = v
        elif _numeric(v):
            arrays[f"{prefix}{k}"] = np.asarray(v)
    return js, arrays


def branch_metadata(branch: Branch) -> dict[str, Any]:
    """The JSON document :func:`save_branch` writes (schema version :data:`SCHEMA_VERSION`)."""
    from ._config import __version__

    p = branch.problem
    info_json, _ = _split_extras(branch.info, "info.")
    events = []
    for i, e in enumerate(branch.events):
        data_json, _ = _split_extras(e.data, f"event{i}.")
        events.append({"kind": e.kind, "index": int(e.index), "omega": float(e.omega), "param": float(e.param),
                       "converged": bool(e.converged), "data": data_json})
    return {
        "schema_version": SCHEMA_VERSION,
        "hbjax_version": __version__,
        "problem": problem_to_dict(p),
        # the version-1 keys, kept for readers of the flat layout
        "kind": type(p).__name__,
        "param": p.param,
        "harmonics": [int(h) for h in p.basis.harmonics],
        "n_dof": int(p.basis.n_dof),
        "n_time": int(p.basis.n_time),
        "model_params": {k: np.asarray(v).tolist() for k, v in p.model.params.items()},
        "status": branch.status.name.lower(),
        "status_message": branch.status.message,
        "n_points": int(branch.n_points),
        "events": events,
        "info": info_json,
        "layout": _LAYOUT,
    }


def _branch_arrays(branch: Branch) -> dict[str, np.ndarray]:
    n = branch.basis.n_dof
    arrays = dict(y=branch.y, X=branch.X, omega=branch.omega, param=branch.param, tangent=branch.tangent,
                  iterations=branch.iterations, det_sign=branch.det_sign,
                  amplitude=np.stack([branch.amplitude(i) for i in range(n)], axis=1))
    if branch.stable is not None:
        arrays["stable"] = np.asarray(branch.stable)
    if branch.multipliers is not None:
        arrays["multipliers"] = np.asarray(branch.multipliers)
    if branch.events:
        arrays["event_y"] = np.stack([np.asarray(e.y, dtype=float) for e in branch.events])
    arrays.update(_split_extras(branch.info, "info.")[1])
    for i, e in enumerate(branch.events):
        arrays.update(_split_extras(e.data, f"event{i}.")[1])
    return {k: np.ascontiguousarray(np.asarray(v)) for k, v in arrays.items()}


def _write_npz(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """Like ``np.savez`` but reproducible: sorted entries, fixed timestamps, no pickled objects."""
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_STORED) as zf:
        for k in sorted(arrays):
            buf = _bytes_io.BytesIO()
            np.lib.format.write_array(buf, arrays[k], allow_pickle=False)
            zf.writestr(zipfile.ZipInfo(f"{k}.npy", date_time=_ZIP_DATE), buf.getvalue())


def _write_csv(path: Path, branch: Branch, amps: np.ndarray) -> None:
    n, stable = branch.basis.n_dof, branch.stable
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["omega", "param", "amplitude"] + [f"amplitude_dof{i}" for i in range(1, n)] + ["stable"])
        for k in range(branch.n_points):
            st = "" if stable is None else int(bool(stable[k]))
            w.writerow([f"{branch.omega[k]:.12g}", f"{branch.param[k]:.12g}"] + [f"{a:.12g}" for a in amps[k]] + [st])


def save_branch(branch: Branch, directory: str | Path, name: str = "branch") -> dict[str, Path]:
    """Write ``name.csv``, ``name.npz`` and ``name.json`` into ``directory``; returns the paths by suffix."""
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    paths = {"csv": d / f"{name}.csv", "npz": d / f"{name}.npz", "json": d / f"{name}.json"}
    arrays = _branch_arrays(branch)
    _write_csv(paths["csv"], branch, arrays["amplitude"])
    _write_npz(paths["npz"], {**arrays, "schema_version": np.asarray(SCHEMA_VERSION, dtype=np.int64)})
    paths["json"].write_text(json.dumps(branch_metadata(branch), indent=2) + "\n")
    return paths


# ---------------------------------------------------------------------------------------------
# reading
# ---------------------------------------------------------------------------------------------
def _files(path: str | Path, name: str | None) -> tuple[Path, Path]:
    """``(npz, json)`` of one saved branch. ``path``: the folder :func:`save_branch` wrote (``name``: which branch
    in it; None: its only one), the ``.npz``, the ``.json``, the ``.csv`` or their common stem."""
    p = Path(path)
    if p.is_dir():
        if name is None:
            names = sorted(f.name[:-5] for f in p.glob("*.json") if (p / (f.name[:-5] + ".npz")).is_file())
            if len(names) != 1:
                raise FileNotFoundError(
                    f"path: the folder {p} holds no saved branch (no NAME.npz beside a NAME.json)" if not names else
                    f"path: the folder {p} holds {len(names)} saved branches {names}: load_branch(path, name=...)")
            name = names[0]
        stem = p / name
    elif name is not None:
        raise ValueError(f"name: only with a folder as path (save_branch's directory), got the file {p}")
    else:
        stem = p.parent / p.stem if p.suffix in (".npz", ".json", ".csv") else p
    npz, js = stem.parent / (stem.name + ".npz"), stem.parent / (stem.name + ".json")
    missing = [f.name for f in (npz, js) if not f.is_file()]
    if missing:
        raise FileNotFoundError(f"path: no saved branch at {path}: {' and '.join(missing)} missing in {stem.parent} "
                                "(save_branch writes NAME.npz and NAME.json into a folder)")
    return npz, js


def load_branch_arrays(path: str | Path, *, name: str | None = None) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Read back the arrays and the metadata :func:`save_branch` wrote (any schema version):
    ``(arrays, metadata)``. ``path``: the folder it wrote (``name`` as given to it when the folder holds several
    branches), the ``.npz``, the ``.json`` or their common stem."""
    npz, js = _files(path, name)
    try:
        with np.load(npz, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except ValueError as err:
        raise ValueError(f"path: {npz} holds a non-numeric (object) array, which hbjax "
                         f"never writes; refusing to unpickle it ({err})") from None
    meta = json.loads(js.read_text())
    return arrays, meta


def _schema_version(meta: dict, arrays: dict) -> int:
    v = format_version(meta, SCHEMA_VERSION, what="a saved branch", path="the file")
    if "schema_version" in arrays and int(arrays["schema_version"]) != v:
        raise ValueError(f"schema_version: the .npz has schema version {int(arrays['schema_version'])} but the "
                         f".json {v}: they are not the two files of one save_branch")
    return v


def _problem_v1(meta: dict, model: Model | None) -> AbstractProblem:
    if model is None:
        raise ValueError("schema_version: the file has schema version 1 (hbjax 0.1.0), which does not record "
                         "the model's constructor; pass the model: load_branch(path, model=...), or read "
                         "its arrays with hb.io.load_branch_arrays")
    d = {"kind": meta["kind"], "param": meta["param"], "omega": 1.0,
         "basis": {k: meta[k] for k in ("harmonics", "n_dof", "n_time")}}
    return problem_from_dict(d, model)


def _extras(arrays: dict, js: dict, prefix: str) -> dict:
    out = dict(js)
    out.update({k[len(prefix):]: v for k, v in arrays.items() if k.startswith(prefix)})
    return out


def load_branch(path: str | Path, model: Model | None = None, *, name: str | None = None) -> Branch:
    """Rebuild the :class:`hbjax.Branch` that :func:`save_branch` wrote.

    ``path``: the folder it wrote (``name``: the ``name`` given to it, needed only when the folder holds several
    branches), the ``.npz``, the ``.json`` or their common stem. ``model``: use this model instead of the
    stored one (required for a model built directly with ``hb.Model`` and for schema-version-1 files).
    Raises ``ValueError`` naming the schema version when the file cannot be read by this hbjax, and
    ``FileNotFoundError`` naming what is missing when ``path`` holds no saved branch.
    """
    arrays, meta = load_branch_arrays(path, name=name)
    version = _schema_version(meta, arrays)
    problem = problem_from_dict(meta["problem"], model) if version >= 2 else _problem_v1(meta, model)
    nc = problem.basis.n_coef
    events = tuple(
        Event(kind=e["kind"], index=e["index"], omega=e["omega"], param=e["param"],
              X=arrays["event_y"][i][:nc], y=arrays["event_y"][i], converged=e["converged"],
              data=_extras(arrays, e.get("data", {}), f"event{i}."))
        for i, e in enumerate(meta["events"])) if "event_y" in arrays else ()
    return Branch(problem=problem, y=arrays["y"], tangent=arrays["tangent"], iterations=arrays["iterations"],
                  det_sign=arrays["det_sign"], status=RESULTS[meta["status"].upper()], events=events,
                  stable=arrays.get("stable"), multipliers=arrays.get("multipliers"),
                  info=_extras(arrays, meta.get("info", {}), "info."))
