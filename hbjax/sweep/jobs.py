r"""What a sweep computes per parameter set: a job turns one chunk of sets into output columns and statuses.

Every job has ``outputs`` (float64 columns, units of the model), and :meth:`Job.compute` returns them for a
chunk with one integer status code per set (:class:`hbjax.RESULTS`, or a code of :data:`SWEEP_CODES`). A set
whose computation failed has a non-ok status and NaN outputs; the runner adds, for any NaN left in an ok row,
the status ``non_finite`` (:mod:`hbjax.sweep.runner`), so a NaN never stands without a status.

- :class:`FRFSummary`: the continued FRF (:func:`hbjax.frf`): the largest value of the measure over the branch
  points and its frequency, the number of folds and the frequency of the highest fold;
- :class:`Peak`: the exact peak (:mod:`hbjax.studies.peak`): the FRF seeds Newton on the extended system
  ``R = 0, dA/ds = 0`` at the branch's interior local maxima, the largest converged one is kept;
- :class:`Coulomb`: the steady state of the Coulomb oscillator (:func:`hbjax.studies.coulomb_steady_state`,
  a thin adapter: parameters ``beta, omega, eta, delta, xi``; no model constructor);
- :class:`Function`: a user function ``fn(model) -> {name: scalar}`` (pure JAX), compiled over the chunk.
"""

from __future__ import annotations

import hashlib
import inspect
from dataclasses import dataclass, field

import jax
import jax.numpy as jnp
import numpy as np

from .._continuation._entry import frf
from .._newton import Newton
from .._pytree import stack
from .._results import RESULTS

__all__ = ["Job", "FRFSummary", "Peak", "Coulomb", "Function", "SWEEP_CODES", "COULOMB_LABELS", "status_info", "JOBS"]

#: status codes of the sweep itself (negative, apart from :class:`hbjax.RESULTS`): code -> (label, message)
SWEEP_CODES = {
    -1: ("error", "the job raised an exception for this chunk (message in the row)"),
    -2: ("no_peak", "the measure has no interior maximum on the FRF (largest at a range bound): widen omega"),
    -3: ("invalid", "the constructor rejected this parameter set (message in the row)"),
    -4: ("non_finite", "an output is NaN or inf although the solver reported success"),
}
#: the :class:`Coulomb` job's codes: -10 - the lane status of :mod:`hbjax.timeint.coulomb.shooting` (its
#: explanations, :data:`hbjax.studies.coulomb.MESSAGES`, are looked up when needed: that module imports diffrax)
COULOMB_LABELS = {1: "no_orbit", 2: "unbounded", 3: "unstable", 4: "multi_periodic", 5: "max_iter"}
SWEEP_CODES.update({-10 - k: (label, None) for k, label in COULOMB_LABELS.items()})


def status_info(code: int) -> tuple[str, str, bool]:
    """``(label, message, ok)`` of a status code."""
    code = int(code)
    if code in SWEEP_CODES:
        label, message = SWEEP_CODES[code]
        if message is None:
            from ..studies.coulomb import MESSAGES

            message = MESSAGES[-10 - code]
        return label, message, False
    r = RESULTS(code)
    return r.label, r.message, r.ok


class Job:
    """Base of the jobs. ``outputs``: column names; ``optional``: columns where NaN means "none" (e.g. the
    highest fold of an FRF without folds), not a failure; ``needs_model``: whether the sets build a model."""

    kind = "job"
    outputs: tuple[str, ...] = ()
    optional: tuple[str, ...] = ()
    needs_model = True

    def describe(self) -> dict:
        """JSON metadata of the job (also the job's part of the sweep's identity)."""
        raise NotImplementedError

    def parameters(self, model) -> dict:
        """Default values of the parameters a set may name (the constructor's signature by default)."""
        return {k: p.default for k, p in inspect.signature(model).parameters.items()
                if isinstance(p.default, (int, float)) and not isinstance(p.default, bool)}

    def compute(self, models, rows, devices, *, constructor=None) -> tuple[dict, np.ndarray]:
        """``models`` (list of hb.Model, or None without a constructor), ``rows`` (every given parameter: name ->
        (n,) array), ``devices`` (:class:`hbjax.sweep.devices.Devices`), ``constructor`` (the
        :class:`~hbjax.sweep.runner.ModelFactory`) -> (``{output: (n,) array}``, ``(n,)`` status codes)."""
        raise NotImplementedError

    def nan_outputs(self, n: int) -> dict:
        return {k: np.full(n, np.nan) for k in self.outputs}


def _omega(omega) -> tuple[float, float]:
    a, b = (float(x) for x in omega)
    if not 0 < a < b:
        raise ValueError(f"omega: need 0 < omega_min < omega_max, got {omega}")
    return a, b


def _measure_values(branch, dof: int, measure: str) -> np.ndarray:
    from ..studies.peak import branch_measure

    return branch_measure(branch.basis, dof, measure, branch.X)


@dataclass(frozen=True)
class _FRFJob(Job):
    """Shared fields of the FRF-based jobs: the range, harmonics, the measure of DOF ``dof`` and the
    continuation's keywords (``max_points``, ``ds_max``: hashable values)."""

    omega: tuple[float, float] = (0.5, 2.5)
    harmonics: int = 5
    dof: int = 0
    measure: str = "max"
    max_points: int | None = 2000
    ds_max: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "omega", _omega(self.omega))
        if not isinstance(self.harmonics, (int, np.integer)) or self.harmonics < 1:
            raise ValueError(f"harmonics: must be an integer >= 1, got {self.harmonics!r}")
        if self.measure not in ("max", "h1"):
            raise ValueError(f"measure: must be 'max' or 'h1', got {self.measure!r}")

    def describe(self) -> dict:
        return {"kind": self.kind, "omega": list(self.omega), "harmonics": int(self.harmonics), "dof": self.dof,
                "measure": self.measure, "max_points": self.max_points, "ds_max": self.ds_max}

    def branches(self, models, devices):
        kw = {"max_points": self.max_points}
        if self.ds_max is not None:
            kw["ds_max"] = self.ds_max
        return devices.split(lambda ms: frf(ms, omega=self.omega, harmonics=self.harmonics, warn=False, **kw),
                             models)


@dataclass(frozen=True)
class FRFSummary(_FRFJob):
    """FRF summary per set: ``peak_amplitude`` (largest measure over the branch points, model units),
    ``peak_omega``, ``n_folds``, ``fold_omega`` (highest-frequency fold: the jump-down of an upward sweep;
    NaN without folds), ``points``; status of the branch."""

    kind = "frf"
    outputs = ("peak_amplitude", "peak_omega", "n_folds", "fold_omega", "points")
    optional = ("fold_omega",)

    def compute(self, models, rows, devices, *, constructor=None):
        n = len(models)
        out = self.nan_outputs(n)
        codes = np.zeros(n, dtype=np.int64)
        for i, br in enumerate(self.branches(models, devices)):
            codes[i] = int(br.status)
            out["points"][i] = br.n_points
            if not br.ok:
                continue
            A = _measure_values(br, self.dof, self.measure)
            k = int(np.argmax(A))
            folds = br.folds()
            out["peak_amplitude"][i], out["peak_omega"][i] = A[k], br.omega[k]
            out["n_folds"][i] = len(folds)
            out["fold_omega"][i] = max((e.omega for e in folds), default=np.nan)
        return out, codes


class _TrackLane:
    """Hashable lane function of the peak job: the extended-system Newton from K seeds of one set."""

    def __init__(self, basis, dof, measure, newton):
        self.key = (basis, dof, measure, newton)

    def __hash__(self):
        return hash(self.key)

    def __eq__(self, other):
        return isinstance(other, _TrackLane) and self.key == other.key

    def __call__(self, model, y, b, k):
        from ..studies.peak import PeakSeed, track

        basis, dof, measure, newton = self.key

        def one(j):
            t = track(model, PeakSeed(y=y[j][None], b=b[j][None]), basis, dof, measure, newton, locate=False)
            return t.amplitude[0], t.omega[0], t.status[0].astype(jnp.int32)

        def skip(j):  # a padding seed: no Newton (lax.cond under lax.map; both sides only under vmap)
            return -jnp.inf, jnp.nan, jnp.int32(RESULTS.MAX_ITERATIONS)

        amp, om, st = jax.lax.map(lambda j: jax.lax.cond(j < k, one, skip, j), jnp.arange(y.shape[0]))
        conv = st == RESULTS.CONVERGED
        i = jnp.argmax(jnp.where(conv, amp, -jnp.inf))
        i = jnp.where(jnp.any(conv), i, 0)
        return amp[i], om[i], st[i]


@dataclass(frozen=True)
class Peak(_FRFJob):
    """Exact FRF peak per set (:mod:`hbjax.studies.peak`): ``amplitude`` (model units), ``omega``, ``n_peaks``
    (interior local maxima seeded, up to ``max_peaks``), ``branch_points``; status of the extended-system
    Newton, or of the FRF where it failed, or ``no_peak``. The seeds are those :func:`hbjax.studies.peak`
    takes (:func:`hbjax.studies.peak.seed_from_branch`); the Newton runs as one compiled call per chunk over
    every set's seeds (padded to ``max_peaks``; a padding seed is skipped by a ``lax.cond``), sharded over the devices."""

    kind = "peak"
    outputs = ("amplitude", "omega", "n_peaks", "branch_points")
    max_peaks: int = 4
    newton: Newton = field(default_factory=Newton)

    def describe(self) -> dict:
        return {**super().describe(), "max_peaks": self.max_peaks, "newton": repr(self.newton)}

    def compute(self, models, rows, devices, *, constructor=None):
        from ..studies.peak import seed_from_branch

        n = len(models)
        out = self.nan_outputs(n)
        codes = np.zeros(n, dtype=np.int64)
        brs = self.branches(models, devices)
        K = int(self.max_peaks)
        n1 = brs[0].y.shape[1]
        Y, B = np.zeros((n, K, n1)), np.zeros((n, K, n1))
        n_seeds = np.zeros(n, dtype=np.int32)
        has = np.zeros(n, dtype=bool)
        for i, br in enumerate(brs):
            out["branch_points"][i] = br.n_points
            if not br.ok:
                codes[i] = int(br.status)
                continue
            try:
                s = seed_from_branch(br, self.dof, self.measure, max_peaks=K)
            except ValueError:
                codes[i] = -2
                continue
            k = s.y.shape[0]
            out["n_peaks"][i] = k
            pad = np.r_[np.arange(k), np.zeros(K - k, dtype=int)]
            Y[i], B[i] = np.asarray(s.y)[pad], np.asarray(s.b)[pad]
            n_seeds[i] = k
            has[i] = True
        if not has.any():
            return out, codes
        # lanes without seeds run the first seeded lane's problem (fixed shapes); their outputs are dropped
        j0 = int(np.argmax(has))
        src = np.where(has, np.arange(n), j0)
        lane = _TrackLane(brs[0].basis, self.dof, self.measure, self.newton)
        stacked = stack([models[j] for j in src])
        amp, om, st = devices.map(lane, stacked, jnp.asarray(Y[src]), jnp.asarray(B[src]), jnp.asarray(n_seeds[src]))
        amp, om, st = (np.asarray(v) for v in (amp, om, st))
        out["amplitude"] = np.where(has, amp, np.nan)
        out["omega"] = np.where(has, om, np.nan)
        codes = np.where(has, st, codes)
        bad = has & (codes != RESULTS.CONVERGED)
        out["amplitude"][bad] = np.nan
        out["omega"][bad] = np.nan
        return out, codes


@dataclass(frozen=True)
class Coulomb(Job):
    """Steady state of the Coulomb oscillator per set (:func:`hbjax.studies.coulomb_steady_state`: the exact
    periodic orbit by shooting on the event-driven period map): sets name any of ``beta, omega, eta, delta, xi``
    (the others from ``fixed`` or the entry point's defaults). Outputs (units of :mod:`hbjax.studies.coulomb`):
    ``stops_per_cycle``, ``max_displacement`` (Q1/k), ``amplitude`` (Q1/k), ``max_velocity`` (ω Q1/k),
    ``dissipation`` (Q1²/k), ``cycles``. The entry point's keyword options (``n_per``, ``n_march``,
    ``max_cycles``, ``tol``, ...) are passed on. One call per chunk: the entry point's balanced host queues
    (one per core) rather than a device mesh, the faster schedule for these uneven lanes on a CPU
    (``benchmarks/bench_coulomb.py``). A point without a steady state has the status of its lane
    (:data:`COULOMB_LABELS`, with the entry point's explanation as the message)."""

    kind = "coulomb"
    outputs = ("stops_per_cycle", "max_displacement", "amplitude", "max_velocity", "dissipation", "cycles")
    needs_model = False
    options: tuple = ()

    def __init__(self, **options):
        object.__setattr__(self, "options", tuple(sorted(options.items())))

    def describe(self) -> dict:
        return {"kind": self.kind, "options": dict(self.options)}

    def parameters(self, model=None) -> dict:
        from ..studies import coulomb_steady_state

        sig = inspect.signature(coulomb_steady_state).parameters
        return {k: (p.default if p.default is not inspect.Parameter.empty else None)
                for k, p in sig.items() if p.kind is inspect.Parameter.POSITIONAL_OR_KEYWORD}

    def check(self, row: dict) -> None:
        """Raise ValueError for an inadmissible set (the entry point's own validation, on one set)."""
        from ..studies.coulomb import validate

        validate(**row)

    def compute(self, models, rows, devices, *, constructor=None):
        from ..studies.coulomb import sweep

        n = len(next(iter(rows.values())))
        ss = sweep(**{k: np.asarray(v, dtype=float) for k, v in rows.items()}, **dict(self.options))
        out = {"stops_per_cycle": ss.stops_per_cycle, "max_displacement": ss.max_displacement,
               "amplitude": ss.amplitude, "max_velocity": ss.max_velocity, "dissipation": ss.dissipation,
               "cycles": ss.cycles}
        out = {k: np.asarray(v, dtype=float).reshape(n) for k, v in out.items()}
        st = np.asarray(ss.status).reshape(n).astype(np.int64)
        codes = np.where(st == 0, RESULTS.CONVERGED, -10 - st)
        for k in out:
            out[k] = np.where(codes == RESULTS.CONVERGED, out[k], np.nan)
        return out, codes


class _FunctionLane:
    """Hashable lane function of :class:`Function`: builds the model from one set's parameters and calls ``fn``."""

    def __init__(self, constructor, fn, outputs, names):
        self.key = (constructor, fn, outputs, names)

    def __hash__(self):
        return hash(self.key)

    def __eq__(self, other):
        return isinstance(other, _FunctionLane) and self.key == other.key

    def __call__(self, p):
        constructor, fn, outputs, names = self.key
        r = fn(constructor(**{k: p[i] for i, k in enumerate(names)}))
        if not isinstance(r, dict):
            r = dict(zip(outputs, r if isinstance(r, (tuple, list)) else (r,)))
        return jnp.stack([jnp.asarray(r[k], dtype=float).reshape(()) for k in outputs])


@dataclass(frozen=True)
class Function(Job):
    """A user function of the model, ``fn(model) -> {name: scalar}`` (or a tuple in ``outputs`` order), pure
    JAX: the model is built from each set inside the compiled call (no Python model per set), the chunk is
    one ``lax.map``/``vmap`` sharded over the devices. A non-finite output gets the status ``non_finite``."""

    fn: object = None
    outputs: tuple[str, ...] = ("value",)
    kind = "function"

    def __post_init__(self):
        if not callable(self.fn):
            raise ValueError(f"fn: must be a function of the model, got {self.fn!r}")
        object.__setattr__(self, "outputs", tuple(self.outputs))

    def describe(self) -> dict:
        f = self.fn
        name = f"{getattr(f, '__module__', '?')}:{getattr(f, '__qualname__', repr(f))}"
        try:
            src = inspect.getsource(f)
        except (OSError, TypeError):
            src = repr(getattr(f, "__code__", f))
        return {"kind": self.kind, "fn": name, "fn_source_sha256": hashlib.sha256(src.encode()).hexdigest(),
                "outputs": list(self.outputs)}

    def compute(self, models, rows, devices, *, constructor=None):
        names = tuple(rows)
        P = jnp.asarray(np.column_stack([np.asarray(rows[k], dtype=float) for k in names]))
        lane = _FunctionLane(constructor, self.fn, self.outputs, names)
        V = np.asarray(devices.map(lane, P))
        out = {k: V[:, j] for j, k in enumerate(self.outputs)}
        return out, np.zeros(V.shape[0], dtype=np.int64)


#: job names of the CLI
JOBS = {"frf": FRFSummary, "peak": Peak, "coulomb": Coulomb}

