r"""Nonlinear modes of damped systems by the extended periodic motion concept (EPMC), continued in amplitude.

**The idea** (Krack, *Nonlinear modal analysis of nonconservative systems: extension of the periodic
motion concept*, Computers & Structures 154, 2015). A damped free vibration decays, so it is not periodic.
Adding the artificial negative damping :math:`-\xi M\dot x` that exactly compensates the dissipation over
a period makes it periodic:

.. math::  M\ddot x + (C - \xi M)\dot x + Kx + f_{nl}(x, \dot x, \omega t) = 0 .

For a linear system with modal (e.g. Rayleigh) damping, mode j solves this with
:math:`x = q\,\varphi_j\cos\omega t`, :math:`\omega = \omega_j` (the undamped natural frequency, = |λ_j|
of the complex eigenvalue λ_j) and :math:`\xi = 2D_j\omega_j`; so the **modal damping ratio** is
:math:`D = \xi/(2\omega)` (= −Re λ/|λ|). For a nonlinear system ω, ξ and the shape depend on the vibration
level. Multiplying the equation by ẋ and averaging over a period shows that ξ⟨ẋᵀMẋ⟩ is the power the
real damping dissipates, so ξ > 0 where the system dissipates and ξ = 0 for a conservative one (exactly,
also for the truncated HB: ẋ lies in the span of the basis).

**The HB problem** (:class:`NonlinearMode`). With X the Fourier coefficients (:mod:`hbjax.fourier`) and
the modal amplitude a, the unknowns are the *normalised* shape Ψ = X/a, ω and ξ, and the continuation
parameter is λ = log₁₀ a (so a branch spans decades with unknowns of order one):

- ``n_coef`` HB equations: :math:`R(a\Psi, \omega; C - \xi M) / a = 0`, forcing dropped;
- **amplitude normalisation**: :math:`c_1^T M c_1 + s_1^T M s_1 = 1` for the first-harmonic
  coefficients of Ψ, i.e. :math:`a^2 = \hat X_1^H M \hat X_1` with :math:`\hat X_1 = c_1 - i s_1`. This
  mass-weighted norm of the fundamental is the *modal amplitude*: for a linear mode with mass-normalised
  shape φ (:math:`φ^TMφ = 1`), :math:`x = q φ \cos ωt` gives a = |q|. It is defined for any model, does not
  depend on the phase, never vanishes on a vibrating orbit (unlike one DOF's amplitude, e.g. a node of the
  shape), and it is the amplitude single-nonlinear-mode synthesis needs (:mod:`hbjax._modes._synthesis`). NLvib
  normalises the same way (Krack & Gross 2019, §4.5).
- **phase condition**: :math:`f_c\,φ^TMc_1 + f_s\,φ^TMs_1 = 0`, with φ the mass-normalised linear mode
  and (f_c, f_s) the unit direction of the modal forcing :math:`(φ^Tf_c, φ^Tf_s)` of a forced model, or
  (0, −1) for an unforced one. It puts the modal coordinate in quadrature with the modal forcing
  (phase resonance: the response lags the forcing by 90°); unforced: the modal coordinate's fundamental
  is a pure cosine. The time origin matters where an element depends on ωt explicitly (the Griffin
  damper's normal load :math:`N_0(1 + η\sin(ωt + δ))`, phase-locked to its forcing): there the mode sees
  the load with the phase of the forced resonance. A fixed condition (not the integral one of
  :class:`hbjax.Autonomous`) makes each point unique, which implicit differentiation needs.

**Forced models: the mode ignores the forcing** (its equations are those of the unforced system); the
forcing only fixes the phase convention above and is what the synthesis of :mod:`hbjax._modes._synthesis` uses.

**Start.** The linear mode of the system linearised at rest (``mode``-th by frequency): stiffness and
damping of the elements from the HB Jacobian at a tiny motion (a stuck friction contact contributes its
k_d, a regularised friction law its large tangent damping), the mode of the quadratic eigenproblem (so the
stuck mode where a contact holds its DOF; :func:`_damped_start_mode`), then ω and ξ from the modal secant of the elements at the first amplitude (a describing function),
then Newton. The branch is traced by :func:`hbjax.continue_branch`.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from functools import partial
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from .._continuation._branch import Branch
from .._continuation._driver import continue_branch, resolve
from .._continuation._entry import restrict_branch
from .._truncation import Truncated, TruncationError, check_tol, estimates, ladder_search
from .._continuation._events import DEFAULT_EVENTS, AbstractEvent
from .._continuation._palc import PALC
from .._jit import jit
from .._newton import Newton
from .._problem import AbstractProblem
from .._pytree import Pytree, is_concrete, stack
from .._residual import hb_residual, make_basis, nonlinear_force
from .._results import RESULTS, report
from .._solve import correct
from .._solve import linearised
from ..fourier import HarmonicBasis, max_abs
from ..model import Model, as_models

__all__ = ["NonlinearMode", "ModeBranch", "ModeSolution", "nonlinear_mode", "nonlinear_mode_at", "linear_modes"]


# -- the problem --------------------------------------------------------------------------------------
class NonlinearMode(AbstractProblem):
    """EPMC problem (module notes): unknowns ``z = [Ψ, ω, ξ]`` (Ψ = X/a), λ = log₁₀ a.

    ``phi``: mass-normalised reference shape (n,) of the phase condition; ``phase``: the unit modal-forcing
    direction (f_c, f_s) it uses. Both are conventions fixed at the start (not differentiated).
    """

    _data = ("model", "phi", "phase")
    _static = ("basis", "normalisation")
    param = "log10_amplitude"
    autonomous = True

    def __init__(self, model: Model, basis: HarmonicBasis, phi, phase, normalisation: str = "fundamental"):
        if 1 not in basis.harmonics:
            raise ValueError(f"harmonics: a nonlinear mode needs the first harmonic in the set, got {basis.harmonics}")
        check_normalisation(normalisation)
        self._set(model=model, basis=basis, phi=jnp.asarray(phi, dtype=float), phase=jnp.asarray(phase, dtype=float),
                  normalisation=normalisation)

    @property
    def n_unknowns(self) -> int:
        return self.basis.n_coef + 2

    @property
    def scale_groups(self) -> np.ndarray:
        # ω and ξ share a scale: ξ = 2Dω is zero for a conservative system and must not set a scale of its own
        return np.concatenate([np.zeros(self.basis.n_coef), [1, 1]]).astype(np.int32)

    def first_harmonic(self, Psi):
        """``(c_1, s_1)`` of the shape Ψ (n-vectors each)."""
        Pm = self.basis.as_matrix(Psi)
        return Pm[..., self.basis.cos_row(1), :], Pm[..., self.basis.sin_row(1), :]

    def residual(self, z, lam, ref):
        N = self.basis.n_coef
        Psi, omega, xi = z[:N], z[N], z[N + 1]
        a = 10.0 ** lam
        m = self.model
        free = m.replace(force=jnp.zeros_like(m.force), force_sin=jnp.zeros_like(m.force_sin))
        X = a * Psi
        Xd = omega * (jnp.asarray(self.basis.D) @ self.basis.as_matrix(X))
        R = hb_residual(free, self.basis, X, omega) - xi * self.basis.as_vector(Xd @ m.M.T)
        c1, s1 = self.first_harmonic(Psi)
        Mphi = m.M @ self.phi
        if self.normalisation == "all":   # NLvib's: Σ_h Ψ̂_hᴴ M Ψ̂_h over h = 0..H (Ψ̂_0 the mean, Ψ̂_h = c_h − i s_h)
            Pm = self.basis.as_matrix(Psi)
            amp = jnp.sum(Pm * (Pm @ m.M.T)) - 1.0
        else:
            amp = c1 @ m.M @ c1 + s1 @ m.M @ s1 - 1.0
        if self.normalisation == "all":
            # NLvib's: the velocity at t = 0 of one DOF (here the one the linear mode moves most) over every
            # harmonic, Σ_h h s_h,k = 0; it stays regular through an internal resonance, where the motion is
            # mostly another mode's (M-orthogonal to φ, so a modal phase condition degenerates there)
            hs = [h for h in self.basis.harmonics if h > 0]
            Pm = self.basis.as_matrix(Psi)
            e_k = jax.nn.one_hot(jnp.argmax(jnp.abs(self.phi)), self.phi.shape[0])
            cw = sum(h * Pm[self.basis.cos_row(h)] for h in hs)
            sw = sum(h * Pm[self.basis.sin_row(h)] for h in hs)
            phase = self.phase[0] * jnp.dot(e_k, cw) + self.phase[1] * jnp.dot(e_k, sw)
        else:
            phase = self.phase[0] * jnp.dot(Mphi, c1) + self.phase[1] * jnp.dot(Mphi, s1)
        return jnp.concatenate([R / a, amp[None], phase[None]])

    def split(self, z, lam):
        N = self.basis.n_coef
        return (10.0 ** lam) * z[:N], z[N], self.model

    def X_of(self, y):
        return (10.0 ** y[..., -1])[..., None] * y[..., : self.basis.n_coef]

    def omega_of(self, y):
        return y[..., self.basis.n_coef]

    def xi_of(self, y):
        return y[..., self.basis.n_coef + 1]


NORMALISATIONS = ("fundamental", "all")


def check_normalisation(normalisation) -> str:
    if normalisation not in NORMALISATIONS:
        raise ValueError(f"normalisation: choose 'fundamental' (the mass of the first harmonic is 1) or 'all' "
                         f"(NLvib's: the mass over every harmonic 0..H is 1), got {normalisation!r}")
    return normalisation


# -- linear analysis and the start ---------------------------------------------------------------------
def _element_linearisation(model: Model, basis: HarmonicBasis):
    """Stiffness and damping matrices of the elements at rest, from the HB Jacobian of their first
    harmonic at a tiny motion ``ε d cos θ`` (ω = 1): K_e = ∂f_c1/∂c_1, C_e = -∂f_s1/∂c_1
    (:func:`hbjax._solve.linearised` on this basis)."""
    return linearised(model, model.elements, basis=basis)


def _linear_modes(model: Model, basis: HarmonicBasis):
    """(ω_j, φ_j mass-normalised as columns, ξ_j = φ_jᵀ C_tot φ_j) of the system linearised at rest."""
    Ke, Ce = _element_linearisation(model, basis)
    K = model.K + 0.5 * (Ke + Ke.T)
    C = model.C + 0.5 * (Ce + Ce.T)
    L = jnp.linalg.cholesky(model.M)
    Li = jnp.linalg.inv(L)
    lam, V = jnp.linalg.eigh(Li @ K @ Li.T)
    Phi = Li.T @ V
    Phi = Phi * jnp.where(jnp.sum(Phi, axis=0) < 0, -1.0, 1.0)  # a fixed sign per mode
    return jnp.sqrt(jnp.maximum(lam, 0.0)), Phi, jnp.einsum("ij,ik,kj->j", Phi, C, Phi)


def _damped_start_mode(model: Model, basis: HarmonicBasis, mode: int):
    """``(ω, φ, ξ)`` of the ``mode``-th (0-based, by |λ|) underdamped mode of ``M, C + C_e, K + K_e`` at rest
    (the quadratic eigenproblem): a contact the elements declare stuck (a large tangent damping, as a tanh
    friction law's μN/ε, or a contact stiffness) holds its DOF, so this is the **stuck mode** (NLvib example
    05 starts on it: ω = 25.298 with the friction DOF fixed, not the free 24.16). For modal damping it is the
    undamped mode with ω = |λ|. φ is the eigenvector rotated to be most nearly real, mass-normalised; ξ = −2 Re λ.
    Falls back to the undamped modes where fewer modes are underdamped."""
    Ke, Ce = _element_linearisation(model, basis)
    n = model.n_dof
    K = model.K + 0.5 * (Ke + Ke.T)
    C = model.C + 0.5 * (Ce + Ce.T)
    Mi = jnp.linalg.inv(model.M)
    A = jnp.block([[jnp.zeros((n, n)), jnp.eye(n)], [-Mi @ K, -Mi @ C]])
    lam, V = jnp.linalg.eig(A)
    under = jnp.imag(lam) > 1e-9 * (1.0 + jnp.abs(lam))
    order = jnp.argsort(jnp.where(under, jnp.abs(lam), jnp.inf))
    j = order[mode]
    ok = under[j]
    v = V[:n, j]
    # the rotation e^{iα} that makes v most nearly real: α = −½ arg(Σ v_k²)
    v = v * jnp.exp(-0.5j * jnp.angle(jnp.sum(v * v)))
    phi = jnp.real(v)
    phi = phi / jnp.sqrt(phi @ model.M @ phi)
    phi = phi * jnp.where(jnp.sum(phi) < 0, -1.0, 1.0)
    w_u, Phi_u, xi_u = _linear_modes(model, basis)
    omega = jnp.where(ok, jnp.abs(lam[j]), w_u[mode])
    xi = jnp.where(ok, -2.0 * jnp.real(lam[j]), xi_u[mode])
    return omega, jnp.where(ok, phi, Phi_u[:, mode]), xi


def linear_modes(model: Model, harmonics=1):
    """Natural frequencies ω_j (ascending), mass-normalised shapes φ_j (columns) and modal damping
    ``ξ_j = φ_jᵀ C φ_j`` of ``model`` linearised at rest (elements included: a stuck friction contact adds its
    stiffness, a velocity polynomial its linear damping). NumPy arrays."""
    basis = make_basis(model, harmonics)
    w, Phi, xi = _linear_modes(model, basis)
    return np.asarray(w), np.asarray(Phi), np.asarray(xi)


def _phase_direction(model: Model, phi):
    """Unit (f_c, f_s) of the modal forcing ``(φᵀf_c, φᵀf_s)``; (0, -1) for an unforced model."""
    F = jnp.stack([jnp.dot(phi, model.force), jnp.dot(phi, model.force_sin)])
    nF = jnp.sqrt(jnp.sum(F * F))
    scale = 1e-12 * (1.0 + jnp.max(jnp.abs(jnp.concatenate([model.force, model.force_sin]))))
    return jnp.where(nF > scale, F / jnp.where(nF > 0, nF, 1.0), jnp.asarray([0.0, -1.0]))


def _start_guess(model: Model, basis: HarmonicBasis, mode: int, lam, n_secant: int = 3,
                 normalisation: str = "fundamental"):
    """(problem, z0): the linear mode ``mode`` (0-based) at a = 10^λ, ω and ξ from the modal secant (the
    shape is first-harmonic only, so both normalisations give the same start)."""
    model = jax.lax.stop_gradient(model)
    w_m, phi, xi_m = _damped_start_mode(model, basis, mode)
    phase = _phase_direction(model, phi)
    qc, qs = -phase[1], phase[0]  # the modal coordinate lags the modal forcing by 90°
    problem = NonlinearMode(model, basis, phi, phase, normalisation)
    a = 10.0 ** lam
    c, s = basis.cos_row(1), basis.sin_row(1)
    Psi = jnp.zeros((basis.n_rows, basis.n_dof)).at[c].set(qc * phi).at[s].set(qs * phi)
    D = jnp.asarray(basis.D)
    k_phi = phi @ model.K @ phi
    c_phi = phi @ model.C @ phi
    q = qc - 1j * qs

    def secant(_, wx):  # modal secant of the elements at amplitude a (a describing function)
        omega, _ = wx
        F = nonlinear_force(model, basis, a * Psi, omega * (D @ (a * Psi)), omega)
        sec = jnp.dot(phi, F[c] - 1j * F[s]) / (q * a)
        w2 = k_phi + jnp.real(sec)
        omega = jnp.where(w2 > 0, jnp.sqrt(jnp.abs(w2)), omega)
        return omega, c_phi + jnp.imag(sec) / omega

    omega, xi = jax.lax.fori_loop(0, n_secant, secant, (w_m, xi_m))
    z0 = jnp.concatenate([basis.as_vector(Psi), jnp.stack([omega, xi])])
    return problem, z0


_start_compiled = jit(_start_guess, static_argnames=("basis", "mode", "n_secant", "normalisation"))


# -- results ------------------------------------------------------------------------------------------
class ModeSolution(Pytree):
    """One point of a nonlinear mode: ``X`` (coefficients), ``omega`` (rad/s), ``xi`` (artificial damping
    coefficient, 1/s), ``amplitude`` (modal amplitude a), ``status``; ``modal_damping`` = ξ/(2ω);
    ``problem`` the :class:`NonlinearMode`. Differentiable (implicit function theorem)."""

    _data = ("X", "omega", "xi", "amplitude", "status", "iterations", "problem")

    @property
    def basis(self) -> HarmonicBasis:
        return self.problem.basis

    @property
    def model(self) -> Model:
        return self.problem.model

    @property
    def modal_damping(self):
        return self.xi / (2.0 * self.omega)

    @property
    def y(self):
        """``[Ψ, ω, ξ, log₁₀ a]``, the point as a row of a :class:`ModeBranch`."""
        return jnp.concatenate([self.X / self.amplitude, jnp.stack([self.omega, self.xi,
                                                                     jnp.log10(self.amplitude)])])

    def harmonic_amplitude(self, dof: int = 0, h: int = 1):
        return self.basis.harmonic_amplitude(self.X, dof, h)

    def shape(self, h: int = 1):
        """Complex mode shape of harmonic h, ``(c_h - i s_h)/a`` (n,)."""
        Xm = self.basis.as_matrix(self.X) / self.amplitude
        if h == 0:
            return Xm[self.basis.cos_row(0)] + 0j
        return Xm[self.basis.cos_row(h)] - 1j * Xm[self.basis.sin_row(h)]


@dataclass(frozen=True)
class ModeBranch(Branch):
    """A nonlinear mode over amplitude (a :class:`hbjax.Branch` of :class:`NonlinearMode` points).

    Per point: ``amplitude`` (modal amplitude a), ``omega`` (rad/s), ``xi`` (1/s), ``modal_damping``
    D = ξ/(2ω), ``energy`` (max kinetic energy over the period), ``dissipation`` (energy dissipated per
    period, = π ξ ω Σ_h h² X_hᴴ M X_h), ``shape(h)`` (complex shape per harmonic, normalised by a), ``X``
    (coefficients of the motion); ``param`` is log₁₀ a.
    """

    @property
    def X(self) -> np.ndarray:
        return np.asarray(self.problem.X_of(self.y))

    @property
    def modal_amplitude(self) -> np.ndarray:
        """The modal amplitude a = √(X̂₁ᴴ M X̂₁) at every point."""
        return 10.0 ** self.y[:, -1]

    def amplitude(self, dof: int | None = None) -> np.ndarray:
        """The modal amplitude a (``dof=None``), or max_t |x_dof(t)| of DOF ``dof`` as for any branch."""
        return self.modal_amplitude if dof is None else Branch.amplitude(self, dof)

    @property
    def xi(self) -> np.ndarray:
        return np.asarray(self.problem.xi_of(self.y))

    @property
    def modal_damping(self) -> np.ndarray:
        return self.xi / (2.0 * self.omega)

    def shape(self, h: int = 1) -> np.ndarray:
        """Complex shapes ``(c_h - i s_h)/a`` of harmonic h at every point, (n_points, n_dof)."""
        Pm = np.asarray(self.basis.as_matrix(self.y[:, : self.basis.n_coef]))
        if h == 0:
            return Pm[:, self.basis.cos_row(0)] + 0j
        return Pm[:, self.basis.cos_row(h)] - 1j * Pm[:, self.basis.sin_row(h)]

    @property
    def energy(self) -> np.ndarray:
        return np.asarray(_energy_vmapped(self.basis)(jnp.asarray(self.X), jnp.asarray(self.omega),
                                                     jnp.asarray(self.problem.model.M)))

    @property
    def dissipation(self) -> np.ndarray:
        b = self.basis
        Xm = np.asarray(b.as_matrix(self.X))
        Mm = np.asarray(self.problem.model.M)
        h2 = b.row_harmonic.astype(float) ** 2
        quad = np.einsum("r,kri,ij,krj->k", h2, Xm, Mm, Xm)
        return np.pi * self.xi * self.omega * quad

    def point(self, i: int) -> ModeSolution:
        """Point ``i`` as a :class:`ModeSolution`."""
        y = self.y[i]
        N = self.basis.n_coef
        return ModeSolution(X=jnp.asarray(self.X[i]), omega=jnp.asarray(y[N]), xi=jnp.asarray(y[N + 1]),
                            amplitude=jnp.asarray(10.0 ** y[-1]), status=jnp.asarray(RESULTS.CONVERGED),
                            iterations=jnp.asarray(0), problem=self.problem)

    def stretches(self) -> list[tuple[int, int]]:
        """The branch's monotone stretches in a, ``[(i0, i1), ...]`` (rows i0..i1 inclusive), split at every
        turn of a (an internal resonance's loop turns it back and forth)."""
        p = self.y[:, -1]
        d = np.sign(np.diff(p))
        cuts = [0] + [i + 1 for i in range(len(d) - 1) if d[i] != 0 and d[i + 1] != 0 and d[i] != d[i + 1]]
        return [(cuts[j], cuts[j + 1] if j + 1 < len(cuts) else len(p) - 1) for j in range(len(cuts))]

    def interpolate(self, amplitude, stretch: int = 0) -> np.ndarray:
        """The row ``[Ψ, ω, ξ, log₁₀ a]`` interpolated linearly in log₁₀ a on the monotone stretch ``stretch``
        (0 = the first, :meth:`stretches`) of the branch, which must contain ``amplitude`` (a guess for
        :func:`nonlinear_mode_at`)."""
        lam = float(np.log10(amplitude))
        p = self.y[:, -1]
        spans = self.stretches()
        if not (isinstance(stretch, (int, np.integer)) and 0 <= stretch < len(spans)):
            raise ValueError(f"stretch: must be an integer in [0, {len(spans) - 1}] (the branch's monotone "
                             f"stretches in a), got {stretch!r}")
        i0, i1 = spans[stretch]
        for i in range(i0, i1):
            lo, hi = sorted((p[i], p[i + 1]))
            if lo <= lam <= hi:
                t = 0.0 if hi == lo else (lam - p[i]) / (p[i + 1] - p[i])
                row = (1 - t) * self.y[i] + t * self.y[i + 1]
                row[-1] = lam
                return row
        raise ValueError(f"amplitude: {amplitude} lies outside stretch {stretch} of the branch "
                         f"[{10 ** min(p[i0], p[i1]):.6g}, {10 ** max(p[i0], p[i1]):.6g}]")

    def guess(self, amplitude, stretch: int = 0) -> ModeSolution:
        """:meth:`interpolate` as a :class:`ModeSolution` (not converged), for ``nonlinear_mode_at(guess=...)``
        on a stretch other than the first."""
        row = self.interpolate(amplitude, stretch)
        N, a = self.basis.n_coef, 10.0 ** row[-1]
        return ModeSolution(X=jnp.asarray(a * row[:N]), omega=jnp.asarray(row[N]), xi=jnp.asarray(row[N + 1]),
                            amplitude=jnp.asarray(a), status=jnp.asarray(RESULTS.RUNNING), iterations=jnp.asarray(0),
                            problem=self.problem)


def _kinetic_max(basis: HarmonicBasis, X, omega, M):
    """max_θ ½ ẋᵀMẋ: the kinetic energy is a trig polynomial of degree 2H, so its coefficients are exact
    from 4H + 2 samples; its maximum is then found as for |x| (:func:`hbjax.fourier.max_abs`)."""
    b2 = HarmonicBasis(tuple(range(2 * basis.h_max + 1)), 1, 4 * basis.h_max + 2)
    Xd = omega * (basis.synthesis(b2.theta) @ (jnp.asarray(basis.D) @ basis.as_matrix(X)))
    T = 0.5 * jnp.einsum("ti,ij,tj->t", Xd, M, Xd)
    return max_abs(b2, b2.to_freq(T[:, None])[:, 0])


_energy_cache: dict[Any, Any] = {}


def _energy_vmapped(basis: HarmonicBasis):
    if basis not in _energy_cache:
        _energy_cache[basis] = jit(jax.vmap(partial(_kinetic_max, basis), in_axes=(0, 0, None)))
    return _energy_cache[basis]


def _as_mode_branch(branch: Branch) -> ModeBranch:
    return ModeBranch(**{f.name: getattr(branch, f.name) for f in fields(Branch)})


# -- validation ---------------------------------------------------------------------------------------


def _check_mode(mode, n_dof: int) -> int:
    if not isinstance(mode, (int, np.integer)) or isinstance(mode, bool) or not 1 <= mode <= n_dof:
        raise ValueError(f"mode: must be an integer in [1, {n_dof}] (1 = lowest natural frequency), got {mode!r}")
    return int(mode)


def _check_amplitudes(amplitude) -> tuple[float, float]:
    """``(a_start, a_end)``: both > 0 and distinct; the branch runs from the first towards the second (either
    way)."""
    try:
        a, b = (float(x) for x in amplitude)
    except (TypeError, ValueError):
        raise ValueError(f"amplitude: expected a pair (a_start, a_end), got {amplitude!r}") from None
    if not (np.isfinite(a) and np.isfinite(b)) or a <= 0 or b <= 0:
        raise ValueError(f"amplitude: modal amplitudes must be finite and > 0 (the branch runs in log10 a), "
                         f"got {amplitude!r}")
    if a == b:
        raise ValueError(f"amplitude: empty range, the start and end amplitudes are equal, got {amplitude!r}")
    return a, b


def _start_from(start, models, basis, normalisation, lam0):
    """``(problems, z0s)`` from ``start``: a :class:`ModeSolution` or a :class:`ModeBranch` (its point nearest
    to the start amplitude; a previous mode of the same model), checked against the models and the basis."""
    if isinstance(start, ModeBranch):
        k = int(np.argmin(np.abs(np.asarray(start.param) - lam0)))
        problem, y = start.problem, np.asarray(start.y[k])
    elif isinstance(start, ModeSolution):
        problem, y = start.problem, np.asarray(start.y)
    else:
        raise ValueError(f"start: expected None, an hb.ModeSolution or an hb.ModeBranch (a previous mode), got "
                         f"{type(start).__name__}")
    if problem.model.n_dof != models[0].n_dof or problem.basis.n_coef != basis.n_coef:
        raise ValueError(f"start: a mode of another model or harmonic set ({problem.model.n_dof} DOF, "
                         f"{problem.basis.n_coef} coefficients; this one: {models[0].n_dof} DOF, {basis.n_coef})")
    if jax.tree_util.tree_structure(problem.model) != jax.tree_util.tree_structure(models[0]):
        raise ValueError("start: a mode of a model of another structure (constructor or element types)")
    p = NonlinearMode(models[0], basis, problem.phi, problem.phase, normalisation)
    return [p.replace(model=m) for m in models], [y[:-1]] * len(models), float(y[-1])


# -- entry points -------------------------------------------------------------------------------------
def nonlinear_mode(
    model: Model | list[Model],
    mode: int = 1,
    amplitude: tuple[float, float] = (1e-3, 1.0),
    harmonics=5,
    *,
    n_time: int | None = None,
    palc: PALC | None = None,
    ds: float | None = None,
    ds_min: float | None = None,
    ds_max: float | None = None,
    weights=None,
    events: tuple[AbstractEvent, ...] = DEFAULT_EVENTS,
    max_points: int | None = None,
    max_events: int | None = None,
    chunk: int = 128,
    newton: Newton | None = None,
    batching: str = "auto",
    tol: float | None = None,
    max_harmonics: int | None = None,
    progress: bool = False,
    throw: bool = False,
    warn: bool = True,
    normalisation: str = "fundamental",
    start=None,
) -> ModeBranch | list[ModeBranch]:
    """The nonlinear mode ``mode`` (1 = lowest linear frequency) of ``model`` from the modal amplitude
    ``amplitude[0]`` towards ``amplitude[1]`` (either order), by EPMC (module notes) and pseudo-arclength
    continuation in log₁₀ a: the amplitude is an unknown of the arclength that may turn (an internal
    resonance's loop); the branch ends at the far amplitude (``REACHED_BOUND``), at ``max_points``, or with
    ``RETURNED`` when it comes back to the start amplitude.

    ``normalisation``: ``"fundamental"`` (default: a² is the mass of the first harmonic, the amplitude
    :mod:`hbjax._modes._synthesis` uses) or ``"all"`` (NLvib's: the mass over every harmonic 0..H; it keeps
    growing through an internal resonance, where the fundamental of the original mode shrinks).
    ``start``: an :class:`hbjax.ModeSolution` or :class:`hbjax.ModeBranch` (a previous mode; its point nearest
    ``amplitude[0]``) to start from instead of the linear mode; the branch then starts at that point's
    amplitude. ``Branch.info["start"]`` says how it started (``method``: ``"linear mode"`` or ``"start"``,
    the first point's ``omega`` and ``amplitude``, and its ``provenance`` in words).

    Works for any model (polynomial, exact Jenkins, user elements). A forced model's forcing is ignored
    (it sets the phase convention only). ``harmonics``: H, a harmonic set (must contain 1), or ``"auto"``
    (the smallest H whose truncation-error estimate over the branch is ≤ ``tol``, :mod:`hbjax._truncation`).
    A list of models (one structure) is one batch and gives a list of branches. Step keywords as in
    :func:`hbjax.frf`. Returns a :class:`ModeBranch` (``omega``, ``modal_damping``, ``amplitude``,
    ``shape(h)``, ``energy``, ``dissipation``).
    """
    models = as_models(model)
    mode = _check_mode(mode, models[0].n_dof)
    a_min, a_max = _check_amplitudes(amplitude)
    check_normalisation(normalisation)
    if isinstance(harmonics, str):
        if harmonics != "auto":
            raise ValueError(f"harmonics: expected an int H, a harmonic set or 'auto', got {harmonics!r}")
        if normalisation != "fundamental" or start is not None or a_max < a_min:
            raise ValueError("harmonics: 'auto' needs the default normalisation, no start and an increasing "
                             "amplitude range")
        return auto_mode(model, mode=mode, amplitude=(a_min, a_max), tol=tol, max_harmonics=max_harmonics,
                         n_time=n_time, palc=palc, ds=ds, ds_min=ds_min, ds_max=ds_max, weights=weights,
                         events=events, max_points=max_points, max_events=max_events, chunk=chunk,
                         newton=newton, batching=batching, throw=throw, warn=warn)
    if tol is not None or max_harmonics is not None:
        raise ValueError("tol/max_harmonics: only with harmonics='auto'")
    basis = make_basis(models[0], harmonics, n_time)
    if 1 not in basis.harmonics:
        raise ValueError(f"harmonics: a nonlinear mode needs the first harmonic in the set, got {basis.harmonics}")
    palc, loop = resolve(palc, ds=ds, ds_min=ds_min, ds_max=ds_max, weights=weights, max_points=max_points,
                         max_events=max_events, newton=newton, batching=batching)
    lam0, lam1 = float(np.log10(a_min)), float(np.log10(a_max))
    problems, starts = [], []
    if start is None:
        for m in models:
            p, z0 = _start_compiled(m, basis, mode - 1, lam0, normalisation=normalisation)
            problems.append(p.replace(model=m))
            starts.append(np.append(np.asarray(z0), lam0))
    else:
        problems, z0s, lam_s = _start_from(start, models, basis, normalisation, lam0)
        if not min(lam0, lam1) - 1e-12 <= lam_s <= max(lam0, lam1) + 1e-12:
            raise ValueError(f"start: its amplitude {10 ** lam_s:.6g} lies outside amplitude = {amplitude!r}")
        starts = [np.append(np.asarray(z), lam_s) for z in z0s]
    bounds = (min(lam0, lam1), max(lam0, lam1))
    branches = continue_branch(problems, starts, bounds, direction=1.0 if lam1 > lam0 else -1.0, palc=palc,
                               events=events, chunk=chunk, progress=progress, throw=throw, warn=warn,
                               where="nonlinear mode (hb.nonlinear_mode)", **loop)
    out = [_as_mode_branch(b) for b in branches]
    for br in out:
        br.info["start"] = _start_info(br, mode, start)
    return out if isinstance(model, (list, tuple)) else out[0]


def _start_info(br: ModeBranch, mode: int, start) -> dict:
    """``Branch.info["start"]`` of a mode: how it started and, in words, on which branch."""
    w0 = float(br.omega[0]) if br.n_points else float("nan")
    a0 = float(br.modal_amplitude[0]) if br.n_points else float("nan")
    if start is not None:
        kind = type(start).__name__
        return {"method": "start", "omega": w0, "amplitude": a0,
                "provenance": f"the given {kind} at a = {a0:.6g} (ω = {w0:.6g})"}
    return {"method": "linear mode", "mode": mode, "omega": w0, "amplitude": a0,
            "provenance": f"linear mode {mode} of the system linearised at rest (the elements' stiffness and damping "
                          f"at a tiny motion: a contact they declare stuck holds its DOF), corrected at a = {a0:.6g}: "
                          f"ω = {w0:.6g}"}


@partial(jit, static_argnames=("solver",))
def _mode_point(problem: NonlinearMode, z0, lam, solver: Newton):
    res = correct(problem, z0, lam, solver=solver)
    N = problem.basis.n_coef
    a = 10.0 ** lam
    return ModeSolution(X=a * res.y[:N], omega=res.y[N], xi=res.y[N + 1], amplitude=a, status=res.status,
                        iterations=res.iterations, problem=problem)


@partial(jit, static_argnames=("solver",))
def _mode_points(problems, z0s, lams, solver: Newton):
    return jax.vmap(lambda p, z, l: _mode_point(p, z, l, solver))(problems, z0s, lams)


def nonlinear_mode_at(
    model: Model | list[Model],
    amplitude,
    harmonics=5,
    *,
    guess: ModeBranch | ModeSolution | None = None,
    mode: int = 1,
    n_time: int | None = None,
    solver: Newton | None = None,
    throw: bool = False,
    warn: bool = True,
) -> ModeSolution:
    """One point of the nonlinear mode at the modal amplitude ``amplitude``, by Newton; differentiable.

    ``jax.grad``/``jax.jvp`` of ``omega``, ``xi`` or ``modal_damping`` with respect to the model's parameters
    (and the amplitude) use the implicit function theorem (:func:`hbjax._newton.implicit_root`), never the
    iterations. ``guess``: a :class:`ModeBranch` (interpolated at the amplitude: needed far from the linear
    regime; its basis and phase convention are used) or a :class:`ModeSolution`; None: the linear start of
    :func:`nonlinear_mode`. A list of models (one structure) is solved as one vmapped call and gives a
    batched :class:`ModeSolution` (leading axis = model).
    """
    solver = solver or Newton()
    models = as_models(model)
    batched = isinstance(model, (list, tuple))
    if is_concrete(amplitude):
        a = np.asarray(amplitude, dtype=float)
        if not np.all(np.isfinite(a)) or np.any(a <= 0):
            raise ValueError(f"amplitude: must be a finite modal amplitude > 0, got {amplitude!r}")
    lam = jnp.log10(jnp.asarray(amplitude, dtype=float))
    if guess is None:
        mode = _check_mode(mode, models[0].n_dof)
        basis = make_basis(models[0], harmonics, n_time)
        if 1 not in basis.harmonics:
            raise ValueError(f"harmonics: a nonlinear mode needs the first harmonic in the set, got {basis.harmonics}")
        pz = [_start_compiled(m, basis, mode - 1, jax.lax.stop_gradient(lam)) for m in models]
        problems = [p.replace(model=m) for (p, _), m in zip(pz, models)]
        z0s = [z for _, z in pz]
    elif isinstance(guess, (ModeBranch, ModeSolution)):
        if isinstance(guess, ModeBranch):
            if not is_concrete(amplitude):
                raise ValueError("amplitude: with a ModeBranch guess it must be a number (the branch is interpolated)")
            row = guess.interpolate(float(np.asarray(amplitude)))
            z0 = jnp.asarray(row[:-1])
        else:
            z0 = jax.lax.stop_gradient(guess.y[:-1])
        problems = [guess.problem.replace(model=m) for m in models]
        z0s = [z0] * len(models)
    else:
        raise ValueError(f"guess: expected None, a ModeBranch or a ModeSolution, got {type(guess).__name__}")
    if batched:
        lams = jnp.broadcast_to(lam, (len(models),))
        sol = _mode_points(stack(problems), jnp.stack(z0s), lams, solver)
    else:
        sol = _mode_point(problems[0], z0s[0], lam, solver)
    if is_concrete(sol.status) and (warn or throw):
        for st in np.atleast_1d(np.asarray(sol.status)):
            report(int(st), "hb.nonlinear_mode_at", throw=throw)
    return sol


def auto_mode(model, *, mode: int, amplitude, tol, max_harmonics, n_time, palc, ds, ds_min, ds_max, weights, events,
              max_points, max_events, chunk, newton, batching, throw, warn):
    """``hb.nonlinear_mode(..., harmonics="auto")``: the ladder of :func:`auto_harmonics` over whole branches
    (module notes); the returned :class:`hbjax.ModeBranch` has ``info["truncation"]`` (an :class:`AutoHarmonics`
    without its result)."""
    if isinstance(model, (list, tuple)):
        raise ValueError("harmonics='auto': one model at a time (each model may need another H)")
    (model,) = as_models(model)
    if n_time is not None:
        raise ValueError("n_time: harmonics='auto' picks the sample count per H (leave n_time None)")
    tol, max_h = check_tol(tol, max_harmonics)
    palc, loop = resolve(palc, ds=ds, ds_min=ds_min, ds_max=ds_max, weights=weights, max_points=max_points,
                         max_events=max_events, newton=newton, batching=batching)
    lam0, lam1 = float(np.log10(amplitude[0])), float(np.log10(amplitude[1]))

    def make_trial(ref):
        basis = make_basis(model, ref)
        p, z0 = _start_compiled(model, basis, mode - 1, lam0)
        inner = p.replace(model=model)

        def run(H):
            br = continue_branch(Truncated(inner, H), np.append(np.asarray(z0), lam0), (lam0, lam1), palc=palc,
                                 events=events, chunk=chunk, throw=throw, warn=warn,
                                 where=f"nonlinear mode (hb.nonlinear_mode, auto: H = {H})", **loop)
            d, o, m = estimates(inner, br.y, br.n_points)
            est = TruncationError(displacement=d, omega=o, damping=m, harmonics=H, reference=ref)
            return (br, inner), est
        return run

    def restrict(res, H):
        br, inner = res
        return restrict_branch(br, inner, H, model)

    auto = ladder_search(make_trial, restrict, tol, max_h, "hb.nonlinear_mode (harmonics='auto')")
    out = _as_mode_branch(auto.result)
    return out.replace(info={**out.info, "truncation": replace(auto, result=None)})
