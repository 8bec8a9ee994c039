r"""Cyclic structures (bladed disks): one sector, its neighbours through an interface, N copies around the disk.

``hb.models.cyclic(sector, n_sectors, coupling, engine_order=EO)`` builds a :class:`CyclicModel` from one sector
(an :class:`hbjax.Model`: its M, C, K, its own elements, the force on blade 0) and a :class:`Coupling` (the
left/right interface DOFs, springs, dashpots and contact elements between neighbouring sectors, :mod:`hbjax._cyclic.interface`).

**Tuned: one sector, travelling wave.** The engine-order force on blade j is :math:`f(\theta + j\varphi)`,
:math:`\varphi = 2\pi\,EO/N` (:math:`\theta = \omega t`; blade j sees the stationary force pattern :math:`\cos(EO\,\alpha)` at
its angle :math:`\alpha_j = 2\pi j/N` as it rotates, :math:`\omega = EO\cdot\Omega`). A tuned disk has the same symmetry, so
its steady response (where unique) is the travelling wave

.. math::  x_{j+1}(t) = x_j\big(t + \tfrac{2\pi\,EO}{N\omega}\big)\quad\Longleftrightarrow\quad X_{j+1} = S(\varphi)X_j,

:math:`S` the time shift of the Fourier coefficients (:mod:`hbjax._cyclic.rotation`): harmonic h of the neighbour is the
sector's rotated by :math:`h\varphi`. In complex form :math:`\hat x_{h,j} = \hat x_h e^{ihj\varphi}`: harmonic h is a wave of
nodal diameter :math:`hEO \bmod N` whose crests :math:`h\theta + hj\varphi = \mathrm{const}` move towards decreasing j, i.e.
*against* the rotation in the rotating frame at :math:`\omega/EO`, which is the force pattern standing still in the
ground frame (the "backward" wave of the rotating frame). The tuned model **is** the sector's HB problem with this
condition: its M, C, K and force are the sector's, and one more element (:class:`hbjax._cyclic.interface.TravellingWave`)
evaluates the coupling on the sector and its rotated neighbour. So ``hb.solve``, ``hb.frf``, ``hb.nonlinear_mode``,
``hb.studies.peak``/``optimise`` and ``jax.grad`` run on one sector, at a cost independent of N; ``model.expand``
gives the full disk by rotation.

**Mistuned: the full assembly.** With ``mistuning`` (per-blade relative deviations of the blade stiffness ``K_m``,
the slip forces, the contact stiffnesses) the symmetry is gone: the model's matrices and elements are those of all
N sectors (sector-major DOFs, :mod:`hbjax._cyclic.assembly`), and every solver runs on that. (The condensation onto
the contact DOFs of issue 29 will replace this dense assembly; :meth:`CyclicModel.full` is the one place that builds it.)

**Admissible input.** ``n_sectors`` ≥ 3; ``engine_order`` in 0..N−1: an engine order EO' outside it excites
exactly what ``EO' mod N`` excites (the phases :math:`2\pi EO'j/N` alias, blade by blade), so it is refused rather than
silently wrapped; the interface DOFs must pair one to one and lie in the sector.
"""

from __future__ import annotations

import numpy as np
import jax.numpy as jnp

from .._pytree import is_concrete
from .._cyclic import assembly, linear
from .._cyclic.floquet import NodalHill
from .._cyclic.interface import Coupling, TravellingWave
from .._cyclic.rotation import shift_matrix, wave_phase
from ..fourier import HarmonicBasis
from ..model import Model

__all__ = ["CyclicModel", "Coupling", "NodalHill", "cyclic", "check_engine_order", "mistuning_dict"]


def check_engine_order(engine_order, n_sectors: int) -> int:
    if isinstance(n_sectors, bool) or not isinstance(n_sectors, (int, np.integer)) or n_sectors < 3:
        raise ValueError(f"n_sectors: a cyclic structure needs an integer N >= 3 sectors, got {n_sectors!r}")
    if isinstance(engine_order, bool) or not isinstance(engine_order, (int, np.integer)):
        raise ValueError(f"engine_order: must be an integer in 0..{n_sectors - 1}, got {engine_order!r}")
    if not 0 <= engine_order < n_sectors:
        raise ValueError(
            f"engine_order: must lie in 0..N-1 = 0..{n_sectors - 1}, got {engine_order}. On {n_sectors} blades an "
            f"engine order EO and EO + m·N give the same phases 2π·EO·j/N at every blade (aliasing), so EO = "
            f"{engine_order} excites exactly what EO = {engine_order % n_sectors} does: pass that")
    return int(engine_order)


def mistuning_dict(mistuning, n_sectors: int):
    """None, or ``{key: (N,) relative deviations}`` from a vector (blade stiffness) or a dict over
    :data:`hbjax._cyclic.assembly.MISTUNING_KEYS`; each deviation must keep the parameter positive (δ > −1)."""
    if mistuning is None:
        return None
    if not isinstance(mistuning, dict):
        mistuning = {"stiffness": mistuning}
    out = {}
    for k, v in mistuning.items():
        if k not in assembly.MISTUNING_KEYS:
            raise ValueError(f"mistuning: unknown key {k!r}; the per-blade scatter may be {assembly.MISTUNING_KEYS}")
        arr = jnp.asarray(v, dtype=float)
        if arr.shape != (n_sectors,):
            raise ValueError(f"mistuning[{k!r}]: one relative deviation per blade, shape ({n_sectors},), got {arr.shape}")
        if is_concrete(arr) and not (np.all(np.isfinite(np.asarray(arr))) and np.all(np.asarray(arr) > -1.0)):
            raise ValueError(f"mistuning[{k!r}]: relative deviations must be finite and > -1 (the parameter times "
                             f"1 + δ stays positive), got min {float(np.min(np.asarray(arr))):.4g}")
        out[k] = arr
    return out


class CyclicModel(Model):
    """An :class:`hbjax.Model` with cyclic structure (module notes). Its ``M, C, K, force, elements`` are those of the
    problem to solve: one sector with the travelling-wave coupling when ``tuned``, the full assembly otherwise.

    Extra fields: ``sector`` (the sector Model), ``coupling`` (:class:`Coupling`), ``mistuning`` (None or a dict of
    per-blade deviations), ``blade_stiffness`` (the mistunable part K_m of the sector stiffness); static
    ``n_sectors``, ``engine_order``, ``blade_tip`` (a sector DOF index or None), ``tuned``.
    """

    _data = Model._data + ("sector", "coupling", "mistuning", "blade_stiffness")
    _static = Model._static + ("n_sectors", "engine_order", "blade_tip", "tuned")

    # -- sizes and the wave ---------------------------------------------------------------------------
    @property
    def n_sector_dofs(self) -> int:
        return self.sector.n_dof

    @property
    def phase(self) -> float:
        """φ = 2π·EO/N (rad): the inter-sector phase of the engine-order force and of the tuned response."""
        return wave_phase(self.engine_order, self.n_sectors)

    # -- the full assembly ------------------------------------------------------------------------------
    def full(self) -> Model:
        """The equivalent plain :class:`hbjax.Model` of all N sectors (sector-major DOFs: DOF k of sector j is
        ``j·n_sector_dofs + k``), mistuning included."""
        if not self.tuned:
            return Model(self.M, self.C, self.K, self.force, self.elements, force_sin=self.force_sin,
                         autonomous=self.autonomous)
        M, C, K, fc, fs, els = assembly.assemble(self.sector, self.coupling, self.n_sectors, self.phase)
        return Model(M, C, K, fc, els, force_sin=fs, autonomous=self.autonomous)

    def mistune(self, **deviations) -> "CyclicModel":
        """This (tuned) disk with per-blade relative deviations, e.g. ``model.mistune(stiffness=delta)`` (keys of
        :data:`hbjax._cyclic.assembly.MISTUNING_KEYS`, each (N,)): the full assembly, as ``cyclic(..., mistuning=)``."""
        if not self.tuned:
            raise ValueError("mistune: this model is already mistuned; mistune the tuned model")
        return cyclic(self.sector, self.n_sectors, self.coupling, engine_order=self.engine_order,
                      mistuning=deviations or None, blade_stiffness=self.blade_stiffness, blade_tip=self.blade_tip)

    def fixed_interface(self) -> Model:
        """One sector with both neighbours held at rest (its interface springs and contacts to ground): the
        reference cost of the travelling-wave sector in ``benchmarks/bench_disk.py``."""
        K, C, els = assembly.fixed_interface(self.sector, self.coupling)
        s = self.sector
        return Model(s.M, C, K, s.force, els, force_sin=s.force_sin, autonomous=s.autonomous)

    def default_floquet_method(self):
        """The Floquet method :func:`hbjax.stability` uses on this model: the travelling wave's per-nodal-diameter
        Hill problems (:class:`hbjax._cyclic.floquet.NodalHill`) when tuned; None (the plain model's default) when
        mistuned."""
        return NodalHill() if self.tuned else None

    # -- responses per blade ------------------------------------------------------------------------------
    def sectors(self, X, basis: HarmonicBasis):
        """Coefficient matrices of every sector ``(..., N, n_rows, n_sector_dofs)`` from a solution's X (``(..., n_coef)``
        of this model): by rotation ``S(jφ) X`` when tuned, by reshaping the full assembly's otherwise."""
        Xm = np.asarray(X).reshape(np.shape(X)[:-1] + (basis.n_rows, basis.n_dof))
        if not self.tuned:
            n = self.n_sector_dofs
            return np.moveaxis(Xm.reshape(Xm.shape[:-1] + (self.n_sectors, n)), -2, -3)
        S = [shift_matrix(basis, j * self.phase) for j in range(self.n_sectors)]
        return np.stack([np.einsum("rs,...sn->...rn", Sj, Xm) for Sj in S], axis=-3)

    def expand(self, X, basis: HarmonicBasis) -> np.ndarray:
        """The full-disk coefficient vector ``(..., n_rows·N·n)`` (basis of :meth:`full`, DOFs sector-major) of a
        solution of this model."""
        per = self.sectors(X, basis)                                  # (..., N, n_rows, n)
        per = np.moveaxis(per, -3, -2)                                 # (..., n_rows, N, n)
        return per.reshape(per.shape[:-3] + (-1,))

    def blade_amplitudes(self, X, basis: HarmonicBasis, dof: int | None = None, h: int = 1) -> np.ndarray:
        """Harmonic-h amplitude :math:`\\sqrt{c_h^2 + s_h^2}` of sector DOF ``dof`` (default ``blade_tip``) of every
        blade: ``(..., N)``."""
        dof = self.blade_tip if dof is None else dof
        if dof is None:
            raise ValueError("dof: this cyclic model has no blade_tip; name the sector DOF")
        per = self.sectors(X, basis)[..., dof]
        c = per[..., basis.cos_row(h)]
        return np.abs(c) if h == 0 else np.hypot(c, per[..., basis.sin_row(h)])

    # -- linear analyses by nodal diameter --------------------------------------------------------------
    def frequencies(self, dampers: str = "stuck") -> np.ndarray:
        """The ZZENF diagram of the tuned disk: natural frequencies ``(N, n_sector_dofs)`` by nodal diameter k = 0..N−1
        (rows), ascending; ``dampers``: "stuck" (contacts by their stiffness) or "free" (left out). :mod:`hbjax._cyclic.linear`."""
        return linear.nodal_frequencies(self.sector, self.coupling, self.n_sectors, dampers)

    def linear_response(self, omega, dampers: str = "stuck") -> np.ndarray:
        """Complex first-harmonic amplitudes of the linear engine-order response at the frequencies ω: ``(len(ω), n)``
        of sector 0 when tuned (exact block-circulant solve; sector j: times :math:`e^{ij\\varphi}`), ``(len(ω), N·n)``
        of the full assembly when mistuned (direct solve). :math:`x(\\theta) = \\mathrm{Re}(\\hat x e^{i\\theta})`."""
        if self.tuned:
            return linear.tw_linear_response(self.sector, self.coupling, self.phase, omega, dampers)
        return linear.full_linear_response(self, omega, dampers)


def _check_sector(sector, coupling: Coupling):
    if isinstance(sector, CyclicModel) or not isinstance(sector, Model):
        raise ValueError(f"sector: expected the hb.Model of one sector, got {type(sector).__name__}")
    if not isinstance(coupling, Coupling):
        raise ValueError(f"coupling: expected hb.models.Coupling(left, right, ...), got {type(coupling).__name__}")
    n = sector.n_dof
    for name, idx in (("left", coupling.left), ("right", coupling.right)):
        bad = [i for i in idx if not 0 <= i < n]
        if bad:
            raise ValueError(f"coupling.{name}: interface DOFs must be sector DOFs 0..{n - 1}, got {bad}")
    for i, e in enumerate(sector.elements):
        assembly.check_placeable(e, f"sector.elements[{i}]")
    for i, e in enumerate(coupling.elements):
        assembly.check_placeable(e, f"coupling.elements[{i}]")


def cyclic(sector: Model, n_sectors: int, coupling: Coupling, *, engine_order: int = 0, mistuning=None,
           blade_stiffness=None, blade_tip: int | None = None) -> CyclicModel:
    """A cyclic model of ``n_sectors`` copies of ``sector`` joined by ``coupling`` (module notes).

    **Arguments:**
    - ``sector``: :class:`hbjax.Model` of one sector (M, C, K; its elements; ``force``/``force_sin`` on blade 0).
    - ``n_sectors``: N ≥ 3. ``coupling``: :class:`Coupling` (interface DOFs, springs, dashpots, contact elements).
    - ``engine_order``: EO in 0..N−1, the wave number of the excitation and of the travelling wave (for an unforced
      sector: the nodal diameter of the travelling-wave orbits sought).
    - ``mistuning``: None (tuned: one sector, travelling wave), a vector (N,) of relative deviations of the blade
      stiffness, or a dict over ``"stiffness"``, ``"slip_force"``, ``"contact_stiffness"`` (each (N,)): then the model
      is the full assembly.
    - ``blade_stiffness``: the part K_m of the sector stiffness that ``mistuning["stiffness"]`` scales (default: all of K).
    - ``blade_tip``: the sector DOF whose amplitude per blade the mistuning outputs report.
    """
    _check_sector(sector, coupling)
    engine_order = check_engine_order(engine_order, n_sectors)
    n_sectors = int(n_sectors)
    if blade_tip is not None and not 0 <= int(blade_tip) < sector.n_dof:
        raise ValueError(f"blade_tip: a sector DOF 0..{sector.n_dof - 1}, got {blade_tip}")
    Km = sector.K if blade_stiffness is None else jnp.asarray(blade_stiffness, dtype=float)
    if Km.shape != sector.K.shape:
        raise ValueError(f"blade_stiffness: must be ({sector.n_dof}, {sector.n_dof}) like the sector's K, got {Km.shape}")
    mis = mistuning_dict(mistuning, n_sectors)
    phase = wave_phase(engine_order, n_sectors)
    extra = dict(sector=sector, coupling=coupling, mistuning=mis, blade_stiffness=Km, n_sectors=n_sectors,
                 engine_order=engine_order, blade_tip=None if blade_tip is None else int(blade_tip), tuned=mis is None)
    if mis is None:
        M, C, K, fc, fs = sector.M, sector.C, sector.K, sector.force, sector.force_sin
        elements = list(sector.elements) + [TravellingWave(coupling, sector.n_dof, phase)]
    else:
        M, C, K, fc, fs, elements = assembly.assemble(sector, coupling, n_sectors, phase, mis, Km)
    model = Model(M, C, K, fc, elements, force_sin=fs, autonomous=sector.autonomous)
    return CyclicModel._rebuild([getattr(model, k) for k in Model._data] + [extra[k] for k in CyclicModel._data[len(Model._data):]],
                                tuple(getattr(model, k) for k in Model._static)
                                + tuple(extra[k] for k in CyclicModel._static[len(Model._static):]))
