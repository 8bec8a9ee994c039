"""Branch files others can read: CSV (one row per point), NPZ (all arrays) + JSON (metadata, events)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from ._branch import Branch


def branch_metadata(branch: Branch) -> dict:
    p = branch.problem
    return {
        "kind": type(p).__name__,
        "param": p.param,
        "harmonics": list(p.basis.harmonics),
        "n_dof": p.basis.n_dof,
        "n_time": p.basis.n_time,
        "model_params": {k: np.asarray(v).tolist() for k, v in p.model.params.items()},
        "status": branch.status.name.lower(),
        "status_message": branch.status.message,
        "n_points": branch.n_points,
        "events": [
            {"kind": e.kind, "index": e.index, "omega": e.omega, "param": e.param, "converged": e.converged}
            for e in branch.events
        ],
        "layout": "X rows: [c0 | c1, s1 | c2, s2 ...] (harmonic-major), each block n_dof values",
    }


def save_branch(branch: Branch, directory, name: str = "branch") -> dict[str, Path]:
    """Write ``name.csv``, ``name.npz`` and ``name.json`` into ``directory``; returns the paths."""
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    paths = {"csv": d / f"{name}.csv", "npz": d / f"{name}.npz", "json": d / f"{name}.json"}
    n = branch.basis.n_dof
    amps = np.stack([branch.amplitude(i) for i in range(n)], axis=1)
    stable = branch.stable
    with open(paths["csv"], "w", newline="") as fh:
        w = csv.writer(fh)
        head = ["omega", "param", "amplitude"] + [f"amplitude_dof{i}" for i in range(1, n)] + ["stable"]
        w.writerow(head)
        for k in range(branch.n_points):
            st = "" if stable is None else int(bool(stable[k]))
            w.writerow([f"{branch.omega[k]:.12g}", f"{branch.param[k]:.12g}"]
                       + [f"{a:.12g}" for a in amps[k]] + [st])
    arrays = dict(y=branch.y, X=branch.X, omega=branch.omega, param=branch.param, tangent=branch.tangent,
                  iterations=branch.iterations, det_sign=branch.det_sign, amplitude=amps)
    if stable is not None:
        arrays["stable"] = np.asarray(stable)
    if branch.multipliers is not None:
        arrays["multipliers"] = np.asarray(branch.multipliers)
    np.savez(paths["npz"], **arrays)
    paths["json"].write_text(json.dumps(branch_metadata(branch), indent=2))
    return paths


def load_branch_arrays(path) -> tuple[dict[str, np.ndarray], dict]:
    """Read back what :func:`save_branch` wrote: (arrays, metadata)."""
    p = Path(path)
    stem = p.with_suffix("")
    with np.load(stem.with_suffix(".npz")) as z:
        arrays = {k: z[k] for k in z.files}
    meta = json.loads(stem.with_suffix(".json").read_text())
    return arrays, meta
