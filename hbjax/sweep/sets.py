r"""Parameter sets of a sweep: a full grid, or a random sample, as one ``(n_sets, n_params)`` float64 array.

:func:`grid` is the Cartesian product of value lists (the last name varies fastest, as ``np.meshgrid(...,
indexing="ij")`` raveled); :func:`sample` draws ``n`` sets from independent distributions, reproducibly from
``seed`` (one NumPy ``Generator`` per parameter, seeded by ``(seed, position)``, so adding a parameter does
not change the others' draws). :func:`parse_grid` / :func:`parse_sample` read the CLI's ``name=spec`` strings.

Distributions (``sample(beta=("lognormal", 1.1, 0.2))``; CLI ``beta=lognormal:1.1:0.2``):

- ``uniform:LO:HI``: uniform on [LO, HI];
- ``normal:MEAN:SD``: Gaussian;
- ``lognormal:MEDIAN:SIGMA``: :math:`\exp(\ln(\mathrm{MEDIAN}) + \sigma\,\xi)`, ξ standard normal (σ of ln x);
- ``scatter:NOMINAL:REL``: uniform on NOMINAL·[1 − REL, 1 + REL] (manufacturing scatter, REL = 0.2 for ±20 %).
"""

from __future__ import annotations

import hashlib
import itertools
from dataclasses import dataclass

import numpy as np

__all__ = ["Sets", "grid", "sample", "parse_grid", "parse_sample", "DISTRIBUTIONS"]

DISTRIBUTIONS = ("uniform", "normal", "lognormal", "scatter")


@dataclass(frozen=True, eq=False)
class Sets:
    """``names`` (the swept parameters) and ``values`` (n_sets, n_params); ``kind`` "grid" or "sample" with
    ``shape`` (the grid's points per name) or ``draws`` (the distributions and the seed)."""

    names: tuple[str, ...]
    values: np.ndarray
    kind: str = "grid"
    shape: tuple[int, ...] = ()
    draws: tuple = ()
    seed: int | None = None

    def __post_init__(self):
        v = np.ascontiguousarray(np.asarray(self.values, dtype=np.float64))
        if v.ndim != 2 or v.shape[1] != len(self.names):
            raise ValueError(f"values: expected shape (n_sets, {len(self.names)}), got {v.shape}")
        if len(set(self.names)) != len(self.names):
            raise ValueError(f"names: a parameter is given twice in {self.names}")
        if v.shape[0] == 0:
            raise ValueError("sets: the sweep has no parameter set")
        if not np.all(np.isfinite(v)):
            i = int(np.argwhere(~np.isfinite(v))[0, 0])
            raise ValueError(f"set {i} ({self.label(i, v)}): values must be finite")
        object.__setattr__(self, "values", v)

    def __len__(self) -> int:
        return self.values.shape[0]

    def row(self, i: int) -> dict[str, float]:
        return {k: float(x) for k, x in zip(self.names, self.values[i])}

    def label(self, i: int, values=None) -> str:
        v = self.values if values is None else values
        return ", ".join(f"{k}={float(x):.6g}" for k, x in zip(self.names, v[i]))

    def digest(self) -> str:
        """SHA-256 of the names and the values' bytes (the sweep's identity for resuming)."""
        h = hashlib.sha256(repr(self.names).encode())
        h.update(self.values.tobytes())
        return h.hexdigest()

    def describe(self) -> dict:
        d = {"kind": self.kind, "names": list(self.names), "n_sets": len(self)}
        if self.kind == "grid":
            d["shape"] = list(self.shape)
        else:
            d["draws"] = {k: list(v) for k, v in self.draws}
            d["seed"] = self.seed
        return d


def grid(**axes) -> Sets:
    """Every combination of the given values: ``grid(beta=np.linspace(0.2, 5, 40), zeta=[0.005, 0.01])``."""
    if not axes:
        raise ValueError("grid: give at least one parameter, e.g. grid(beta=[0.5, 1.0])")
    names, cols = [], []
    for k, v in axes.items():
        a = np.atleast_1d(np.asarray(v, dtype=float))
        if a.ndim != 1 or a.size == 0:
            raise ValueError(f"{k}: grid values must be a non-empty 1-D list, got shape {a.shape}")
        names.append(k)
        cols.append(a)
    values = np.array(list(itertools.product(*cols)), dtype=float).reshape(-1, len(names))
    return Sets(tuple(names), values, "grid", tuple(c.size for c in cols))


def _draw(rng, dist: str, a: float, b: float, n: int) -> np.ndarray:
    if dist == "uniform":
        if not a < b:
            raise ValueError(f"uniform: needs LO < HI, got {a}, {b}")
        return rng.uniform(a, b, n)
    if dist == "normal":
        if not b > 0:
            raise ValueError(f"normal: needs SD > 0, got {b}")
        return rng.normal(a, b, n)
    if dist == "lognormal":
        if not (a > 0 and b > 0):
            raise ValueError(f"lognormal: needs MEDIAN > 0 and SIGMA > 0, got {a}, {b}")
        return np.exp(np.log(a) + b * rng.standard_normal(n))
    if dist == "scatter":
        if not 0 < b < 1:
            raise ValueError(f"scatter: needs 0 < REL < 1, got {b}")
        return a * rng.uniform(1.0 - b, 1.0 + b, n)
    raise ValueError(f"distribution: must be one of {DISTRIBUTIONS}, got {dist!r}")


def sample(n: int, seed: int = 0, **draws) -> Sets:
    """``n`` random sets: ``sample(10_000, seed=0, beta=("scatter", 1.1, 0.2), zeta=("uniform", 0.01, 0.03))``."""
    if not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n: must be an integer >= 1, got {n!r}")
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: must be an integer >= 0, got {seed!r}")
    if not draws:
        raise ValueError("sample: give at least one parameter, e.g. sample(100, beta=('uniform', 0.5, 2))")
    names, cols, spec = [], [], []
    for pos, (k, d) in enumerate(draws.items()):
        if not (isinstance(d, (tuple, list)) and len(d) == 3 and isinstance(d[0], str)):
            raise ValueError(f"{k}: expected (distribution, a, b), got {d!r}")
        dist, a, b = d[0], float(d[1]), float(d[2])
        try:
            cols.append(_draw(np.random.default_rng([int(seed), pos]), dist, a, b, int(n)))
        except ValueError as err:
            raise ValueError(f"{k}: {err}") from None
        names.append(k)
        spec.append((k, (dist, a, b)))
    return Sets(tuple(names), np.column_stack(cols), "sample", draws=tuple(spec), seed=int(seed))


def _name_value(text: str, option: str) -> tuple[str, str]:
    name, sep, value = text.partition("=")
    if not sep or not name or not value:
        raise ValueError(f"{option}: expected NAME=SPEC, got {text!r}")
    return name.strip().replace("-", "_"), value.strip()


def parse_grid(texts) -> Sets:
    """``["beta=0.2:5:40", "zeta=0.005,0.01,0.02"]`` -> :func:`grid` (``A:B:N``: N points from A to B)."""
    axes = {}
    for text in texts:
        name, value = _name_value(text, "--grid")
        try:
            if ":" in value:
                a, b, n = value.split(":")
                if int(n) < 1:
                    raise ValueError
                axes[name] = np.linspace(float(a), float(b), int(n))
            else:
                axes[name] = [float(x) for x in value.split(",")]
        except ValueError:
            raise ValueError(f"--grid {text}: expected NAME=A:B:N (N points) or NAME=V1,V2,...") from None
    return grid(**axes)


def parse_sample(texts, n: int, seed: int = 0) -> Sets:
    """``["beta=lognormal:1.1:0.2"]`` -> :func:`sample` (see the module docstring for the distributions)."""
    draws = {}
    for text in texts:
        name, value = _name_value(text, "--sample")
        parts = value.split(":")
        if len(parts) != 3:
            raise ValueError(f"--sample {text}: expected NAME=DIST:A:B with DIST in {DISTRIBUTIONS}")
        try:
            draws[name] = (parts[0], float(parts[1]), float(parts[2]))
        except ValueError:
            raise ValueError(f"--sample {text}: A and B must be numbers") from None
    return sample(n, seed, **draws)
