r"""Condensation onto the nonlinear DOFs: harmonic balance with the contact DOFs' coefficients as the only unknowns,
exact for the linear part; every DOF recovered afterwards.

For the model :math:`M\ddot x + C\dot x + Kx + f_{nl}(x_N) = f` whose elements touch only the DOFs N (the
*nonlinear DOFs*, :func:`._dofs.support`), each harmonic h of the HB equations is, in complex amplitudes
:math:`\hat x_h = c_h - i s_h` (so :math:`x = \mathrm{Re}\,\hat x_h e^{ih\theta}`),

.. math::  Z(h\omega)\,\hat x_h + \hat f_{nl,h} = \hat f_h,\qquad Z(\Omega) = K - \Omega^2 M + i\Omega C .

Eliminating the linear DOFs exactly leaves, on N,

.. math::  Z_N(\Omega)\,\big(\hat x_{N,h} - \hat x^{lin}_{N,h}\big) + \hat f_{nl,h}(x_N) = 0,\qquad
           Z_N = H_{NN}^{-1},\quad \hat x^{lin} = H\hat f,

with the receptance :math:`H(\Omega) = Z(\Omega)^{-1}` by modal superposition over **all** n modes
(:math:`K\Phi = M\Phi\Lambda`, :math:`\Phi^TM\Phi = I`, classical damping :math:`\Phi^TC\Phi = \mathrm{diag}(c_j)`):

.. math::  H(\Omega) = \Phi\,\mathrm{diag}\Big(\frac{1}{\lambda_j - \Omega^2 + i\Omega c_j}\Big)\Phi^T ,

so nothing is truncated: ``Z_N`` is the Schur complement of the dynamic stiffness (Craig & Kurdila,
*Fundamentals of Structural Dynamics*, 2006, §10; Krack & Gross, *Harmonic Balance for Nonlinear Vibration
Problems*, 2019, §4.3). An evaluation costs :math:`O(n_h\, n\, |N|^2)` (forming :math:`H_{NN}`) instead of
the full problem's :math:`O((n\,n_h)^3)` Newton solves. The ω-derivative of the linear blocks is computed once
per evaluation from the primals (a custom JVP), so a Jacobian by forward mode over all unknowns costs
:math:`|N|` columns of cheap products, not :math:`n` full evaluations.

**Recovery** of every DOF: with :math:`\hat f_{nl} = -Z_N(\hat x_N - \hat x^{lin}_N)` from the condensed
equation, :math:`\hat x = \Phi\,\mathrm{diag}(g)\,\big(\Phi^T\hat f + \Phi_N^T Z_N(\hat x_N - \hat x^{lin}_N)\big)`
(exact; equal to :math:`\hat x_N` on N).

Requirements, checked in Python (:func:`plan`): every element acts through ``w`` (and ``coupling``) only; C is
classical (diagonal in the modes, to 1e-9 of its largest modal entry: zero, Rayleigh or modal damping); K is
positive definite when the constant term is in the harmonic set. ``condense="auto"`` condenses when these hold,
the model has at least :data:`AUTO_MIN_DOFS` DOFs and the nonlinear DOFs are at most :data:`AUTO_MAX_SHARE`
of them; ``True`` raises a ValueError naming ``condense`` when they do not hold.
"""

from __future__ import annotations

import dataclasses
import hashlib
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np
from jax.custom_derivatives import SymbolicZero

from .._problem import AbstractProblem
from .._pytree import Pytree, is_concrete
from ..fourier import HarmonicBasis
from ..model import Model
from ._dofs import restrict_element, support
from ._jacobian import condensed_dense, contact_maps, elements_dense, from_complex
from ._jacobian import residual as structured_residual, to_complex

__all__ = ["AUTO_MIN_DOFS", "AUTO_MAX_SHARE", "Modal", "modal", "modal_concrete", "plan", "CondensedFRF", "Plan"]

#: ``condense="auto"`` condenses models of at least this many DOFs ...
AUTO_MIN_DOFS = 24
#: ... whose nonlinear DOFs are at most this share of all DOFs
AUTO_MAX_SHARE = 0.5


class Modal(Pytree):
    """All modes of (K, M) and the classical modal damping: ``lam`` (n,) = ω_j², ``Phi`` (n, n) M-normalised,
    ``c`` (n,) = diag(ΦᵀCΦ), ``pc``, ``ps`` (n,) = Φᵀf_c, Φᵀf_s."""

    _data = ("lam", "Phi", "c", "pc", "ps")


def modal(model: Model) -> Modal:
    """:class:`Modal` of ``model``: by LAPACK's generalized symmetric eigensolver (scipy) for concrete matrices;
    in JAX (differentiable for distinct eigenvalues) for traced ones: M = LLᵀ, L⁻¹KL⁻ᵀ = VΛVᵀ, Φ = L⁻ᵀV."""
    from jax.scipy.linalg import solve_triangular

    if is_concrete(model.M, model.K, model.C, model.force, model.force_sin):
        return _modal_concrete(model)[0]

    L = jnp.linalg.cholesky(model.M)
    A = solve_triangular(L, solve_triangular(L, model.K, lower=True).T, lower=True)
    lam, V = jnp.linalg.eigh(0.5 * (A + A.T))
    Phi = solve_triangular(L.T, V, lower=False)
    c = jnp.einsum("ij,ik,kj->j", Phi, model.C, Phi)
    return Modal(lam=lam, Phi=Phi, c=c, pc=Phi.T @ model.force, ps=Phi.T @ model.force_sin)


#: the modal data of the last few concrete models, by a hash of their matrices: an FRF of a large structure called
#: again (a parameter study, a warm benchmark) does not solve its n × n eigenproblem again
_MODAL_CACHE: dict = {}


#: the same cache by the identity of the model's (immutable) JAX arrays: the same model called again skips even the
#: hash of its matrices (0.1 s at n = 1024, issue 29); each entry holds the arrays, so their ids stay theirs
_MODAL_BY_ID: dict = {}


def _modal_concrete(model: Model) -> tuple[Modal, float]:
    """(:class:`Modal`, the largest off-diagonal entry of ΦᵀCΦ relative to its largest entry) of a concrete model,
    by LAPACK, cached (:data:`_MODAL_CACHE`, :data:`_MODAL_BY_ID`)."""
    raw = (model.M, model.K, model.C, model.force, model.force_sin)
    ident = tuple(map(id, raw))
    hit = _MODAL_BY_ID.get(ident)
    if hit is not None and all(a is b for a, b in zip(hit[0], raw)) and all(isinstance(a, jax.Array) for a in raw):
        return hit[1]
    arrays = tuple(np.asarray(a, dtype=float) for a in raw)
    key = hashlib.blake2b(b"".join(np.ascontiguousarray(a).tobytes() for a in arrays), digest_size=16).digest()
    if key not in _MODAL_CACHE:
        _MODAL_CACHE[key] = _modal_lapack(*arrays)
    for cache in (_MODAL_CACHE, _MODAL_BY_ID):
        while len(cache) > 8:
            cache.pop(next(iter(cache)))
    _MODAL_BY_ID[ident] = (raw, _MODAL_CACHE[key])
    return _MODAL_CACHE[key]


def modal_concrete(model: Model) -> tuple[Modal, float]:
    """The cached :class:`Modal` of a concrete model and its damping's off-diagonal share (for other solvers on the
    modes: :class:`hbjax.HillArnoldi`)."""
    return _modal_concrete(model)


def _modal_lapack(Mn, Kn, Cn, fc, fs) -> tuple[Modal, float]:
    import scipy.linalg as sl

    lam, Phi = sl.eigh(0.5 * (Kn + Kn.T), 0.5 * (Mn + Mn.T))
    Cm = Phi.T @ Cn @ Phi
    off = np.abs(Cm - np.diag(np.diag(Cm))).max() / max(np.abs(Cm).max(), 1e-300)
    modes = Modal(lam=jnp.asarray(lam), Phi=jnp.asarray(Phi), c=jnp.asarray(np.diag(Cm).copy()),
                  pc=jnp.asarray(Phi.T @ fc), ps=jnp.asarray(Phi.T @ fs))
    return modes, float(off) if np.any(Cm) else 0.0


# -- the linear blocks ------------------------------------------------------------------------------------------
#: the receptance on N as one product with the modes' outer products (:func:`outer_products`) up to this many
#: nonlinear DOFs; above, as products of the modal rows (measured at n = 128 … 4096 on the 2-core CPU, issue 29:
#: 2.4x faster at |N| = 8, n = 1024; slower from |N| ≈ 12, where the n·|N|(|N|+1)/2 table outgrows the cache)
OUTER_MAX_DOFS = 8


def outer_products(PhiN):
    """``B (n, |N|(|N|+1)/2)``: row j the upper triangle of φ_{N,j} φ_{N,j}ᵀ, or None above
    :data:`OUTER_MAX_DOFS` nonlinear DOFs; traceable (its tangent follows Φ_N's)."""
    nN = PhiN.shape[0]
    if nN > OUTER_MAX_DOFS:
        return None
    a, b = np.triu_indices(nN)
    return (PhiN[a] * PhiN[b]).T


def _receptance(PhiN, B, *gs):
    """H = Φ_N diag(g) Φ_Nᵀ per harmonic (nh, |N|, |N|) for each g (nh, n) in ``gs``: with the outer products B,
    one real product ``[Re g; Im g; …] @ B`` and the symmetric blocks unpacked; without, the real and imaginary
    parts as two real batched products (2-4x faster than one complex three-operand einsum on the CPU)."""
    if B is None:
        return tuple(jax.lax.complex(jnp.einsum("kaj,bj->kab", PhiN[None] * g.real[:, None, :], PhiN),
                                     jnp.einsum("kaj,bj->kab", PhiN[None] * g.imag[:, None, :], PhiN)) for g in gs)
    nN, nh = PhiN.shape[0], gs[0].shape[0]
    a, b = np.triu_indices(nN)
    pos = np.zeros((nN, nN), dtype=int)
    pos[a, b] = pos[b, a] = np.arange(a.size)
    F = jnp.concatenate([p for g in gs for p in (g.real, g.imag)]) @ B             # (2 nh len(gs), |N|(|N|+1)/2)
    F = F[:, pos].reshape(len(gs), 2, nh, nN, nN)
    return tuple(jax.lax.complex(F[i, 0], F[i, 1]) for i in range(len(gs)))


def _modal_g(omega, hs, lam, c):
    """g (nh, n) = 1/(λ_j − Ω² + iΩc_j) at Ω = hω, and dg/dω."""
    Om = omega * hs
    g = 1.0 / (lam[None, :] - (Om * Om)[:, None] + 1j * Om[:, None] * c[None, :])
    dg = -g * g * (-2.0 * (Om * hs)[:, None] + 1j * hs[:, None] * c[None, :])
    return g, dg


def _inverse(Hn):
    # one harmonic at a time: a batched inverse is one batched zgetrf, which splits its batch over XLA's thread
    # pool and waits for it; two of them in one program (the residual's and its ω-tangent's) deadlocked
    # jaxlib 0.10.2 (all threads in futex waits; hbjax._lapack.after has the same story)
    return jax.lax.map(jnp.linalg.inv, Hn)


def _blocks_impl(omega, hs, lam, PhiN, B, c, pc, ps, forced):
    """(Z_N (nh, |N|, |N|), x̂_N^lin (nh, |N|)) at the harmonics hs (complex)."""
    g, _ = _modal_g(omega, hs, lam, c)
    Z = _inverse(_receptance(PhiN, B, g)[0])
    p = (pc - 1j * ps)[None, :] * forced[:, None]                                            # f̂ at h = 1 only
    xlin = jnp.einsum("aj,kj->ka", PhiN, g * p)
    return Z, xlin


def _blocks_omega(omega, hs, lam, PhiN, B, c, pc, ps, forced):
    """``(Z, x̂^lin)`` and their ω-derivatives in closed form: dZ = −Z (Φ diag(dg) Φᵀ) Z, dx̂ = Φ (dg·f̂); both
    receptances in one product."""
    g, dg = _modal_g(omega, hs, lam, c)
    Hn, dH = _receptance(PhiN, B, g, dg)
    Z = _inverse(Hn)
    dZ = -jnp.matmul(Z, jnp.matmul(dH, Z))
    p = (pc - 1j * ps)[None, :] * forced[:, None]
    xlin = jnp.einsum("aj,kj->ka", PhiN, g * p)
    return (Z, xlin), (dZ, jnp.einsum("aj,kj->ka", PhiN, dg * p))


@jax.custom_jvp
def _blocks(omega, hs, lam, PhiN, B, c, pc, ps, forced):
    return _blocks_impl(omega, hs, lam, PhiN, B, c, pc, ps, forced)


def _zero(t):
    return t is None or isinstance(t, SymbolicZero)


def _blocks_jvp(primals, tangents):
    omega, hs, lam, PhiN, B, c, pc, ps, forced = primals
    dom, _, dlam, dPhiN, dB, dc, dpc, dps, _ = tangents
    # d/dω from the primals alone: under jacfwd only the scalar dω is batched, so this costs one evaluation
    out, d_out = _blocks_omega(omega, hs, lam, PhiN, B, c, pc, ps, forced)
    tan = jax.tree_util.tree_map(jnp.zeros_like if _zero(dom) else (lambda d: d * dom), d_out)
    data = (dlam, dPhiN, dB, dc, dpc, dps)
    if not all(_zero(t) for t in data):      # model-parameter tangents (implicit differentiation): a generic jvp
        prim = (lam, PhiN, B, c, pc, ps)
        data = tuple(jnp.zeros_like(p) if _zero(t) and p is not None else t for p, t in zip(prim, data))
        _, t2 = jax.jvp(lambda *a: _blocks_impl(omega, hs, *a, forced), prim, data)
        tan = jax.tree_util.tree_map(jnp.add, tan, t2)
    return out, tan


_blocks.defjvp(_blocks_jvp, symbolic_zeros=True)


class CondensedFRF(AbstractProblem):
    """Forced response on the nonlinear DOFs ``dofs`` (module docstring): unknowns X_N (n_rows·|N|), λ = ω.

    ``model`` holds the elements on the |N| DOFs (its M, C, K are placeholders: the linear part is ``lam``,
    ``PhiN``, ``B`` (:func:`outer_products`), ``c``, ``pc``, ``ps``); ``basis`` is the basis over the |N| DOFs;
    ``maps`` the elements' contact DOFs (:func:`._jacobian.contact_maps`, decided on the concrete model)."""

    _data = ("model", "lam", "PhiN", "B", "c", "pc", "ps")
    _static = ("basis", "maps")
    param = "omega"

    def __init__(self, model, basis, lam, PhiN, c, pc, ps):
        self._set(model=model, basis=basis, lam=lam, PhiN=PhiN, B=outer_products(PhiN), c=c, pc=pc, ps=ps,
                  maps=contact_maps(model.elements))

    @property
    def n_unknowns(self) -> int:
        return self.basis.n_coef

    def _consts(self):
        hs = jnp.asarray(self.basis.harmonics, dtype=float)
        forced = jnp.asarray([1.0 if h == 1 else 0.0 for h in self.basis.harmonics])
        return hs, forced

    def linear_blocks(self, omega):
        hs, forced = self._consts()
        return _blocks(jnp.asarray(omega, dtype=float), hs, self.lam, self.PhiN, self.B, self.c, self.pc, self.ps,
                       forced)

    def linear_guess(self, omega):
        """The linear response on N (elements dropped) at ω, as a coefficient vector (compiled once per shape:
        called eagerly, its batched inverse compiled again at every call, 0.5 s, issue 29)."""
        return _linear_guess(self, jnp.asarray(omega, dtype=float))

    def stuck_guess(self, omega, Ke, Ce):
        r"""The stuck linear response on N: per harmonic h, :math:`(Z_N(h\omega) + K_e + ih\omega C_e)\,\hat x_h =
        Z_N(h\omega)\,\hat x^{lin}_h`, with ``Ke``, ``Ce`` (|N|, |N|) the elements' tangent at rest
        (:func:`hbjax._solve.element_tangent` of ``self.model``): the condensed form of the full model's stuck
        linear response (a joint whose contacts carry the load starts stuck, not free)."""
        return _stuck_guess(self, jnp.asarray(omega, dtype=float), jnp.asarray(Ke, dtype=float),
                            jnp.asarray(Ce, dtype=float))

    def residual(self, z, lam, ref):
        """The HB residual on N (module docstring), differentiated by structure (:mod:`._jacobian`)."""
        return structured_residual(z, jnp.asarray(lam, dtype=float), self)

    def _plain_residual(self, z, lam):
        basis = self.basis
        Xm = basis.as_matrix(z)
        Z, xlin = self.linear_blocks(lam)
        r = jnp.einsum("kab,kb->ka", Z, to_complex(basis, Xm) - xlin)
        R = from_complex(basis, r)
        Xd = lam * (jnp.asarray(basis.D) @ Xm)
        for e in self.model.elements:
            R = R + e.fourier_force(basis, Xm, Xd, lam)
        return basis.as_vector(R)

    def value_and_jacobian(self, z, lam, ref):
        """``(R, ∂R/∂X, ∂R/∂ω)`` with the Jacobian as a matrix (Newton's ``value_and_jac``, by
        :meth:`hbjax.AbstractProblem.bordered`): the linear blocks and their ω-derivative once
        (:func:`_blocks`), the real form of Z per harmonic, each contact's block on its own DOFs
        (:func:`._jacobian.elements_dense`); no forward mode over all unknowns."""
        basis = self.basis
        lam = jnp.asarray(lam, dtype=float)
        Xm = basis.as_matrix(z)
        (Z, xlin), (dZ, dxlin) = jax.jvp(self.linear_blocks, (lam,), (jnp.ones_like(lam),))
        dx = to_complex(basis, Xm) - xlin
        r = jnp.einsum("kab,kb->ka", Z, dx)
        r_w = jnp.einsum("kab,kb->ka", dZ, dx) - jnp.einsum("kab,kb->ka", Z, dxlin)
        D = jnp.asarray(basis.D)

        def forces(w):
            F = jnp.zeros_like(Xm)
            for e in self.model.elements:
                F = F + e.fourier_force(basis, Xm, w * (D @ Xm), w)
            return F

        F, F_w = jax.jvp(forces, (lam,), (jnp.ones_like(lam),))
        J4 = elements_dense(condensed_dense(basis, Z), self.model.elements, self.maps, basis, Xm, lam)
        n = basis.n_coef
        return (basis.as_vector(from_complex(basis, r) + F), J4.reshape(n, n),
                basis.as_vector(from_complex(basis, r_w) + F_w))

    def split(self, z, lam):
        return z, lam, self.model

    def omega_of(self, y):
        return y[..., -1]


@jax.jit
def _linear_guess(P: CondensedFRF, omega):
    _, xlin = P.linear_blocks(omega)
    return P.basis.as_vector(from_complex(P.basis, xlin))


@jax.jit
def _stuck_guess(P: CondensedFRF, omega, Ke, Ce):
    hs, _ = P._consts()
    Z, xlin = P.linear_blocks(omega)
    rhs = jnp.einsum("kab,kb->ka", Z, xlin)
    # one harmonic at a time: two batched complex LUs in one program deadlocked jaxlib 0.10.2 (see _receptance)
    x = jnp.stack([jnp.linalg.solve(Z[k] + Ke + 1j * hs[k] * omega * Ce, rhs[k]) for k in range(Z.shape[0])])
    return P.basis.as_vector(from_complex(P.basis, x))


@dataclasses.dataclass(frozen=True)
class Plan:
    """A condensation of ``model`` onto ``dofs`` at the full basis ``full``: the problem, the modal data, and
    the maps between full and condensed coefficients."""

    model: Model
    full: HarmonicBasis
    dofs: np.ndarray
    problem: CondensedFRF
    modes: Modal

    def restrict(self, X):
        """Full coefficients (..., n_coef) → condensed (..., n_rows·|N|)."""
        Xm = self.full.as_matrix(jnp.asarray(X))
        return self.problem.basis.as_vector(Xm[..., jnp.asarray(self.dofs)])

    def recover(self, z, omega):
        """Every DOF's coefficients (n_coef,) from the condensed solution z at ω (module docstring)."""
        return _recover_one(self.problem, self.modes, self.full, z, jnp.asarray(omega, dtype=float))


def _recover(P: CondensedFRF, m: Modal, full: HarmonicBasis, z, omega):
    basis = P.basis
    Z, xlin = P.linear_blocks(omega)
    v = jnp.einsum("kab,kb->ka", Z, to_complex(basis, basis.as_matrix(z)) - xlin)
    hs, forced = P._consts()
    Om = omega * hs
    g = 1.0 / (m.lam[None, :] - (Om * Om)[:, None] + 1j * Om[:, None] * m.c[None, :])
    q = g * ((m.pc - 1j * m.ps)[None, :] * forced[:, None] + v @ P.PhiN)
    # in real rows before the n × n product: one real GEMM (2H+1 rows), not a complex one (4 real products)
    return full.as_vector(from_complex(full, q) @ m.Phi.T)


_recover_one = jax.jit(_recover, static_argnames=("full",))


@partial(jax.jit, static_argnames=("full",))
def _recover_points(P: CondensedFRF, m: Modal, full: HarmonicBasis, Y, T):
    """Recovered points [X, ω] (k, n_coef + 1) and tangents (the recovery's derivative along T) of a branch."""
    def rec(y):
        return jnp.append(_recover(P, m, full, y[:-1], y[-1]), y[-1])

    Yf = jax.vmap(rec)(Y)
    Tf = jax.vmap(lambda y, t: jax.jvp(rec, (y,), (t,))[1])(Y, T)
    return Yf, Tf / jnp.linalg.norm(Tf, axis=1, keepdims=True)


def _decline(condense, msg):
    if condense is True:
        raise ValueError(f"condense: {msg}")
    return None


def plan(model: Model, full: HarmonicBasis, condense="auto", extra_dofs=()) -> Plan | None:
    """The condensation of ``model`` (forced) at ``full``, or None when it is not chosen (module docstring).
    ``extra_dofs``: DOFs to keep besides the elements' (an observed amplitude)."""
    if condense not in ("auto", True, False):
        raise ValueError(f"condense: must be 'auto', True or False, got {condense!r}")
    if condense is False:
        return None
    n = model.n_dof
    dofs = support(model.elements, n)
    if dofs is None:
        return _decline(condense, "an element does not act through w only (not an hb.elements.RelativeElement), "
                                  "or its directions are traced; condensation needs to know the nonlinear DOFs")
    dofs = np.union1d(dofs, np.asarray(extra_dofs, dtype=int)).astype(int)
    if dofs.size == 0:
        dofs = np.flatnonzero(np.asarray(model.force) != 0)[:1] if is_concrete(model.force) else np.zeros(0, int)
        if dofs.size == 0:
            dofs = np.zeros(1, dtype=int)
    if dofs.size == n:
        return _decline(condense, "the elements touch every DOF: nothing to eliminate")
    if condense == "auto" and (n < AUTO_MIN_DOFS or dofs.size > AUTO_MAX_SHARE * n):
        return None
    if model.autonomous:
        return _decline(condense, "only forced responses are condensed (hb.solve / hb.frf of a forced model)")
    concrete = is_concrete(model.M, model.K, model.C, model.force, model.force_sin)
    if concrete:
        modes, off = _modal_concrete(model)
        if off > 1e-9:
            return _decline(condense, f"C is not classical damping (ΦᵀCΦ has off-diagonal entries {off:.2g} of its "
                                      "largest): give modal or Rayleigh damping, or condense=False")
        lam = np.asarray(modes.lam)
        if 0 in full.harmonics and lam.min() <= 1e-12 * max(lam.max(), 1e-300):
            return _decline(condense, "K is singular (rigid-body modes) and the harmonic set holds the constant "
                                      "term; restrain the structure or condense=False")
    elif condense == "auto":
        return None
    else:
        modes = modal(model)
    idx = jnp.asarray(dofs)
    nN = int(dofs.size)
    elements = tuple(restrict_element(e, dofs) for e in model.elements)
    eye = jnp.eye(nN)
    small = Model(eye, 0 * eye, eye, None, elements, params=model.params, autonomous=False)
    basis = HarmonicBasis(full.harmonics, nN, full.n_time)
    problem = CondensedFRF(small, basis, modes.lam, modes.Phi[idx], modes.c, modes.pc, modes.ps)
    return Plan(model=model, full=full, dofs=dofs, problem=problem, modes=modes)


# -- branches -----------------------------------------------------------------------------------------------------
#: a branch is recovered in blocks of this many points: one compiled recovery whatever the branch's length, at most
#: RECOVER_BLOCK − 1 padded points computed for nothing
RECOVER_BLOCK = 32


def starts(plans, y0s):
    """Condensed starts ``[z, ω]`` from full ones (the FRF's linear start or a full :class:`hbjax.Solution`)."""
    return [np.append(np.asarray(p.restrict(y[:-1])), y[-1]) for p, y in zip(plans, y0s)]


def expand(p: Plan, branch):
    """A condensed :class:`hbjax.Branch` as the branch of the full model: every point's (and event's)
    coefficients recovered (:meth:`Plan.recover`), the tangents mapped by the recovery's derivative; the
    problem is the full :class:`hbjax._problem.ForcedFRF`, so stability and events downstream see the full model.
    ``info["condensed"]`` holds the nonlinear DOFs."""
    from .._problem import ForcedFRF

    Y, T = np.asarray(branch.y), np.asarray(branch.tangent)
    k = Y.shape[0]
    pad = -(-max(k, 1) // RECOVER_BLOCK) * RECOVER_BLOCK - k
    Yp = np.concatenate([Y, np.repeat(Y[-1:] if k else np.ones((1, Y.shape[1])), pad, axis=0)])
    Tp = np.concatenate([T, np.repeat(T[-1:] if k else np.ones((1, T.shape[1])), pad, axis=0)])
    out = [_recover_points(p.problem, p.modes, p.full, jnp.asarray(Yp[i:i + RECOVER_BLOCK]),
                           jnp.asarray(Tp[i:i + RECOVER_BLOCK])) for i in range(0, Yp.shape[0], RECOVER_BLOCK)]
    Yf, Tf = (np.concatenate([np.asarray(o[j]) for o in out])[:k] for j in (0, 1))
    events = []
    for e in branch.events:
        y = np.append(np.asarray(p.recover(jnp.asarray(e.y[:-1]), e.y[-1])), e.y[-1])
        events.append(dataclasses.replace(e, X=y[:-1], y=y))
    return branch.replace(problem=ForcedFRF(p.model, p.full), y=Yf, tangent=Tf, events=tuple(events),
                          info={**branch.info, "condensed": p.dofs})
