r"""Forced response near a resonance synthesised from one nonlinear mode (single nonlinear mode theory).

Near the resonance of mode ψ the forced response at excitation frequency Ω is taken to be the mode at
the same modal amplitude a, shifted in phase: :math:`x ≈ \mathrm{Re}(a\,ψ_1(a)\,e^{i(Ωt - φ)}) + …`
(Szemplińska-Stupnicka 1979; Krack 2015, §4). Project the forced HB equations' first harmonic onto the
mass-normalised fundamental shape ψ₁ (:math:`ψ_1^HMψ_1 = 1`, :mod:`hbjax._modes._epmc`) and subtract the mode's
own projected equation (the same element forces, which friction makes rate-independent):

.. math::  \big[ω^2 - Ω^2 + i\,(Ω\,c + ω\,(ξ - c))\big]\,a = ψ_1^H \hat f\,e^{-iφ},
           \qquad c = ψ_1^H C ψ_1,\quad \hat f = f_c - i f_s ,

with ω(a), ξ(a) of the mode. The structure's linear damping c is viscous (scales with Ω), the rest of the
dissipation, ξ − c, is that of the elements at the mode's frequency (rate-independent for friction). For a
linear mode with modal damping ξ = c and this is the exact modal FRF; with all damping viscous it is the
:math:`2DωΩ` form of Krack (2015, eq. 21). So every modal amplitude a of the backbone is reached at the Ω that
solve the quartic

.. math::  h(Ω) = (ω^2 - Ω^2)^2 + (cΩ + ωd)^2 = |ψ_1^H\hat f|^2 / a^2, \qquad d = ξ - c,

two of them near ω (below and above the resonance). The **peak** of the synthesised response is the largest
a at which they merge: :math:`∂h/∂Ω = 0` and :math:`a^2 h = |ψ_1^H\hat f|^2`, solved with the mode's equations
by Newton (:func:`synthesised_peak`, differentiable by the implicit function theorem).

Validity: one mode dominates (well-separated modes, forcing near its resonance), the response's shape is
the mode's at the same level, and the damping is light enough that the phase shift does not change the
element forces much (exact for one DOF with one harmonic and a rate-independent element).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from .._jit import jit
from .._newton import Newton, implicit_root, newton
from .._pytree import Pytree, is_concrete
from .._results import report
from ..model import Model
from ._epmc import ModeBranch, NonlinearMode

__all__ = ["SynthesisedFRF", "SynthesisedPeak", "synthesise_frf", "synthesised_peak", "synthesised_peak_residual",
           "modal_forcing"]


def modal_forcing(model: Model, force, force_sin):
    """The forcing (f_c, f_s), validated when concrete (the model's own unless given)."""
    n = model.n_dof
    if not is_concrete(model.force, model.force_sin, force, force_sin):
        fc = model.force if force is None else jnp.broadcast_to(jnp.asarray(force, dtype=float), (n,))
        fs = model.force_sin if force_sin is None else jnp.broadcast_to(jnp.asarray(force_sin, dtype=float), (n,))
        return fc, fs
    fc = np.asarray(model.force if force is None else np.broadcast_to(np.asarray(force, float), (n,)), float)
    fs = np.asarray(model.force_sin if force_sin is None else np.broadcast_to(np.asarray(force_sin, float), (n,)),
                    float)
    if not (np.all(np.isfinite(fc)) and np.all(np.isfinite(fs))):
        raise ValueError("force: the forcing amplitudes must be finite")
    if not (np.any(fc != 0) or np.any(fs != 0)):
        raise ValueError("force: the synthesis needs a forcing (the model is unforced and no force was given)")
    return fc, fs


def _modal_terms(problem: NonlinearMode, Psi, fc, fs):
    """``(c, |ψ₁ᴴ f̂|)``: modal viscous damping and modal forcing of the fundamental shape ψ₁ = c₁ - i s₁."""
    c1, s1 = problem.first_harmonic(Psi)
    C = problem.model.C
    cm = c1 @ C @ c1 + s1 @ C @ s1
    # ψ₁ᴴ f̂ = (c₁ + i s₁)ᵀ (f_c - i f_s)
    re = jnp.dot(c1, fc) + jnp.dot(s1, fs)
    im = jnp.dot(s1, fc) - jnp.dot(c1, fs)
    return cm, jnp.sqrt(re * re + im * im)


def _h(Om, omega, c, d):
    return (omega**2 - Om**2) ** 2 + (c * Om + omega * d) ** 2


def _dh(Om, omega, c, d):
    return -4.0 * Om * (omega**2 - Om**2) + 2.0 * c * (c * Om + omega * d)


@dataclass(frozen=True)
class SynthesisedFRF:
    """The synthesised response curve of one mode: ``omega`` (excitation frequency Ω per point, rad/s),
    ``modal_amplitude`` (a), ``index`` (the mode point each comes from); ordered along the curve (below the
    resonance with a rising, then above it with a falling); ``peak``: a :class:`SynthesisedPeak` (or None
    when the response stays unbounded within the mode's range); ``mode`` the :class:`hbjax.ModeBranch`."""

    mode: ModeBranch
    omega: np.ndarray
    modal_amplitude: np.ndarray
    index: np.ndarray
    peak: "SynthesisedPeak | None"

    def amplitude(self, dof: int | None = None) -> np.ndarray:
        """Modal amplitude (``dof=None``), or max_t |x_dof| of the mode's motion at that level (phase-free)."""
        if dof is None:
            return self.modal_amplitude
        return self.mode.amplitude(dof)[self.index]


class SynthesisedPeak(Pytree):
    """The peak of the synthesised response: ``modal_amplitude`` a*, ``omega`` (excitation frequency Ω*),
    ``mode_omega`` and ``modal_damping`` of the mode there, ``X`` (the mode's coefficients at a*), ``status``;
    differentiable with respect to the model (implicit function theorem)."""

    _data = ("modal_amplitude", "omega", "mode_omega", "xi", "X", "status", "y", "problem")

    @property
    def modal_damping(self):
        return self.xi / (2.0 * self.mode_omega)

    def amplitude(self, dof: int = 0):
        """max_t |x_dof(t)| of the mode at the peak level."""
        from ..fourier import max_abs

        b = self.problem.basis
        return max_abs(b, b.as_matrix(self.X)[:, dof])


def _g_on_branch(mode: ModeBranch, fc, fs):
    """Per mode point: (a² min_Ω h − |F|², Ω at the minimum of h)."""
    P = mode.problem
    out = _g_vmapped(P, jnp.asarray(mode.y), jnp.asarray(fc), jnp.asarray(fs))
    return np.asarray(out[0]), np.asarray(out[1])


def _g_point(problem, y, fc, fs):
    N = problem.basis.n_coef
    Psi, omega, xi, a = y[:N], y[N], y[N + 1], 10.0 ** y[-1]
    c, F = _modal_terms(problem, Psi, fc, fs)
    d = xi - c
    Om = omega
    for _ in range(30):  # Newton on ∂h/∂Ω = 0 from Ω = ω (the minimum of h near the resonance)
        Om = Om - _dh(Om, omega, c, d) / (12.0 * Om**2 + 2.0 * c * c - 4.0 * omega**2)
    return a * a * _h(Om, omega, c, d) - F * F, Om


_g_vmapped = jit(jax.vmap(_g_point, in_axes=(None, 0, None, None)))


def synthesise_frf(mode: ModeBranch, force=None, force_sin=None) -> SynthesisedFRF:
    """The forced response near the resonance of ``mode`` under ``force·cos Ωt + force_sin·sin Ωt`` (n-vectors;
    default: the model's own forcing), by single nonlinear mode theory (module notes)."""
    if not isinstance(mode, ModeBranch):
        raise ValueError(f"mode: expected a hb.ModeBranch from hb.nonlinear_mode, got {type(mode).__name__}")
    if mode.n_points < 2:
        raise ValueError("mode: the branch needs at least two points")
    P = mode.problem
    fc, fs = modal_forcing(P.model, force, force_sin)
    N = P.basis.n_coef
    y = mode.y
    a, omega, xi = 10.0 ** y[:, -1], y[:, N], y[:, N + 1]
    cm, F = (np.asarray(v) for v in jax.vmap(lambda Psi: _modal_terms(P, Psi, jnp.asarray(fc), jnp.asarray(fs)))(
        jnp.asarray(y[:, :N])))
    d = xi - cm
    lower, upper = [], []
    for k in range(len(a)):
        coeffs = [1.0, 0.0, cm[k] ** 2 - 2 * omega[k] ** 2, 2 * cm[k] * omega[k] * d[k],
                  omega[k] ** 4 + (omega[k] * d[k]) ** 2 - (F[k] / a[k]) ** 2]
        r = np.roots(coeffs)
        r = np.sort(r[(np.abs(r.imag) <= 1e-9 * np.abs(r)) & (r.real > 0)].real)
        if len(r) >= 2:
            below, above = r[r <= omega[k]], r[r > omega[k]]
            if len(below) and len(above):
                lower.append((k, below.max()))
                upper.append((k, above.min()))
    rows = lower + upper[::-1]
    idx = np.array([k for k, _ in rows], dtype=int)
    Om = np.array([w for _, w in rows])
    try:
        pk = synthesised_peak(P.model, guess=mode, force=fc, force_sin=fs, warn=False)
    except ValueError:
        pk = None
    return SynthesisedFRF(mode=mode, omega=Om, modal_amplitude=a[idx], index=idx, peak=pk)


def synthesised_peak_residual(v, args):
    """The peak system of :func:`synthesised_peak` in ``v = [Ψ, ω, ξ, log₁₀ a, Ω]`` (``args = (problem, f_c,
    f_s)``): the mode's equations at a, ``∂h/∂Ω = 0`` (scaled by ω³) and ``(a² h − |ψ₁ᴴf̂|²)/|ψ₁ᴴf̂|²``."""
    problem, fc, fs = args
    N = problem.basis.n_coef
    z, lam, Om = v[: N + 2], v[N + 2], v[N + 3]
    R = problem.residual(z, lam, z)
    c, F = _modal_terms(problem, z[:N], fc, fs)
    omega, xi = z[N], z[N + 1]
    d = xi - c
    a = 10.0 ** lam
    g = (a * a * _h(Om, omega, c, d) - F * F) / (F * F)
    return jnp.concatenate([R, (_dh(Om, omega, c, d) / omega**3)[None], g[None]])


@partial(jit, static_argnames=("solver",))
def _peak_solve(problem, v0, fc, fs, solver: Newton):
    args = (problem, fc, fs)
    res = newton(lambda v: synthesised_peak_residual(v, jax.lax.stop_gradient(args)), jax.lax.stop_gradient(v0),
                 solver)
    v = implicit_root(synthesised_peak_residual, res.y, args)
    N = problem.basis.n_coef
    a = 10.0 ** v[N + 2]
    return SynthesisedPeak(modal_amplitude=a, omega=v[N + 3], mode_omega=v[N], xi=v[N + 1], X=a * v[:N],
                           status=res.status, y=v, problem=problem)


def synthesised_peak(model: Model, *, guess, force=None, force_sin=None, solver: Newton | None = None,
                     throw: bool = False, warn: bool = True) -> SynthesisedPeak:
    """The peak of the synthesised forced response of ``model``'s mode, by Newton on the mode's equations
    with ``∂h/∂Ω = 0`` and ``a² h = |ψ₁ᴴf̂|²`` (module notes); differentiable in the model's parameters.

    ``guess``: the :class:`hbjax.ModeBranch` of a model of the same structure (the largest amplitude where the
    synthesised response exists is bracketed on it) or a previous :class:`SynthesisedPeak` (warm start, e.g. in
    an optimisation loop). ``force``/``force_sin``: the forcing (default: the model's). Raises ValueError when
    the response is unbounded within the branch (the peak lies beyond its largest amplitude).
    """
    if not isinstance(model, Model):
        raise ValueError(f"model: expected hb.Model, got {type(model).__name__}")
    solver = solver or Newton()
    if isinstance(guess, ModeBranch):
        g, Om = _g_on_branch(guess, *modal_forcing(guess.problem.model, force, force_sin))
        ok = np.isfinite(g)
        k = [i for i in range(len(g) - 1) if ok[i] and ok[i + 1] and g[i] <= 0 < g[i + 1]]
        if not k:
            where = "above" if ok.any() and g[ok][-1] <= 0 else "below"
            raise ValueError(f"guess: the synthesised response has no peak within the mode's amplitudes "
                             f"[{guess.amplitude().min():.6g}, {guess.amplitude().max():.6g}] (it is {where} them: "
                             "unbounded, or extend the branch's amplitude range)")
        i = k[-1]
        t = -g[i] / (g[i + 1] - g[i])
        row = (1 - t) * guess.y[i] + t * guess.y[i + 1]
        v0 = np.append(row, (1 - t) * Om[i] + t * Om[i + 1])
        problem = guess.problem.replace(model=model)
    elif isinstance(guess, SynthesisedPeak):
        v0 = guess.y
        problem = guess.problem.replace(model=model)
    else:
        raise ValueError(f"guess: expected a hb.ModeBranch or a SynthesisedPeak, got {type(guess).__name__}")
    fc, fs = modal_forcing(model, force, force_sin)
    pk = _peak_solve(problem, jnp.asarray(v0), jnp.asarray(fc, dtype=float), jnp.asarray(fs, dtype=float), solver)
    if is_concrete(pk.status) and (warn or throw):
        report(int(pk.status), "hb.synthesised_peak", throw=throw)
    return pk
