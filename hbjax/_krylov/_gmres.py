r"""Newton's linear solve by GMRES with a harmonic-block preconditioner (issue 29, item 5: the Krylov option).

``Newton(linear_solver="gmres")`` solves each step :math:`J\,\Delta = -F` (of hb.solve's square HB system, or
of a bordered one, :meth:`hbjax.AbstractProblem.bordered`) by restarted GMRES (Saad & Schultz, *GMRES: a
generalized minimal residual algorithm*, SIAM J. Sci. Stat. Comput. 7, 1986) instead of an LU factorisation of
all of J. The GMRES loop is hbjax's own (:func:`gmres_solve`, ``lax.while_loop``): ``lineax.GMRES`` with the same
preconditioner converged in the same number of steps but took ~0.4 s per step at 3 000 unknowns on the 2-core
CPU, ~80× a matrix–vector product and a block solve (``benchmarks/bench_krylov.py`` times both).

**The preconditioner.** In the basis layout (unknown ``row·n_dof + dof``) the Jacobian of the HB residual is

.. math::  J = I\otimes K + \omega D\otimes C + \omega^2 D^2\otimes M + \sum_i G_i\otimes w_iw_i^T ,

and its linear part is block diagonal in the harmonics: harmonic h couples only its own cosine and sine rows,
:math:`\begin{bmatrix}K-(h\omega)^2M & h\omega C\\ -h\omega C & K-(h\omega)^2M\end{bmatrix}` (``2n × 2n``; the
mean, ``n × n``). :math:`P` is J's own ``(cos h, sin h)`` diagonal blocks, one per harmonic, each factored by
LU once per Newton iteration; the unknowns outside the blocks (λ of the bordering, ω of an autonomous orbit)
get 1. P is therefore exact for the linear part *and* for every contact's same-harmonic coupling (a stuck
contact, whose :math:`G_i = k_d I`, is resolved by P exactly); GMRES, left preconditioned, only has to resolve
what couples different harmonics (slipping contacts, rank ≤ their number × n_rows) and the bordering (rank 2).
Cost per Newton iteration: the blocks' LU, :math:`n_h\,\tfrac{2}{3}(2n)^3` against :math:`\tfrac{2}{3}(n_h 2n)^3`
for the whole J (≈ :math:`n_h^2` times less), plus one matrix–vector product with J and one block solve per
GMRES step.

**Failure.** GMRES that does not reach its tolerance in ``max_steps`` steps ends Newton with
:data:`hbjax.RESULTS.LINEAR_SOLVE_FAILED`, never a NaN point.

When it pays: ``benchmarks/bench_krylov.py`` (measured, not assumed).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from ..fourier import HarmonicBasis

__all__ = ["blocks_of", "harmonic_blocks", "block_factor", "block_solve", "gmres_solve", "lineax_gmres_solve"]


def blocks_of(problem, n_extra: int):
    """A zero-argument function (what Newton reads as ``fun.harmonic_blocks`` for ``linear_solver="gmres"``, and
    calls only then) giving :func:`harmonic_blocks` of ``problem``'s system of ``problem.n_unknowns + n_extra``
    unknowns whose first ``basis.n_coef`` are HB coefficients, or None when the problem has no
    :class:`hbjax.fourier.HarmonicBasis` of at most that many coefficients."""
    def blocks():
        basis = getattr(problem, "basis", None)
        if not isinstance(basis, HarmonicBasis):
            return None
        n_total = problem.n_unknowns + n_extra
        return harmonic_blocks(basis, n_total) if basis.n_coef <= n_total else None
    return blocks


def harmonic_blocks(basis: HarmonicBasis, n_total: int):
    """``(idx, mask)``, ``(nh, 2·n_dof)`` NumPy arrays: per harmonic the unknowns of its cosine and sine rows
    (the mean's block padded: ``mask`` False there, ``idx`` repeating its rows). ``n_total`` (≥ ``n_coef``): the
    system's size; the unknowns from ``n_coef`` on are in no block."""
    n = basis.n_dof
    if n_total < basis.n_coef:
        raise ValueError(f"n_total: must be >= the basis' n_coef = {basis.n_coef}, got {n_total}")
    dofs = np.arange(n)
    idx, mask = [], []
    for h in basis.harmonics:
        c = basis.cos_row(h) * n + dofs
        if h == 0:
            idx.append(np.concatenate([c, c]))
            mask.append(np.concatenate([np.ones(n, bool), np.zeros(n, bool)]))
        else:
            idx.append(np.concatenate([c, basis.sin_row(h) * n + dofs]))
            mask.append(np.ones(2 * n, bool))
    return np.asarray(idx), np.asarray(mask)


def block_factor(J, idx, mask):
    """LU factors of J's harmonic blocks (``idx``, ``mask`` of :func:`harmonic_blocks`; the padding is the
    identity)."""
    B = J[idx[:, :, None], idx[:, None, :]]                          # (nh, 2n, 2n)
    both = mask[:, :, None] & mask[:, None, :]
    B = jnp.where(both, B, jnp.eye(idx.shape[1]))
    return jax.scipy.linalg.lu_factor(B)


def block_solve(factors, idx, mask, v):
    """``P⁻¹ v``: the harmonic blocks solved, the unknowns outside them (λ, ω) unchanged."""
    n_total = v.shape[0]
    inside = np.zeros(n_total, bool)
    inside[idx[mask]] = True
    x = jax.scipy.linalg.lu_solve(factors, jnp.where(mask, v[idx], 0.0)[..., None])[..., 0]
    out = jnp.where(jnp.asarray(inside), 0.0, v)
    return out.at[idx].add(jnp.where(mask, x, 0.0))


def _cycle(A, r0, restart: int, tol):
    """One GMRES cycle from the residual ``r0`` (Arnoldi with classical Gram–Schmidt twice, the small
    least-squares problem solved at every step; Saad 2003, *Iterative Methods for Sparse Linear Systems*, §6.5):
    ``(dx, steps)``, dx the correction after the step whose residual is ≤ tol (or after ``restart`` steps)."""
    N = r0.shape[0]
    beta = jnp.sqrt(jnp.sum(r0 * r0))
    V = jnp.zeros((restart + 1, N)).at[0].set(r0 / jnp.maximum(beta, 1e-300))
    Hs = jnp.zeros((restart + 1, restart))
    e1 = jnp.zeros(restart + 1).at[0].set(beta)

    def small(Hs):
        y = jnp.linalg.lstsq(Hs, e1)[0]
        return y, jnp.sqrt(jnp.sum((e1 - Hs @ y) ** 2))

    def body(c):
        j, V, Hs, _ = c
        w = A(V[j])
        h = V @ w
        w = w - h @ V
        h2 = V @ w                                   # the second pass (CGS2: orthogonal to rounding)
        w = w - h2 @ V
        hn = jnp.sqrt(jnp.sum(w * w))
        col = (h + h2).at[j + 1].set(hn)
        Hs = Hs.at[:, j].set(col)
        V = V.at[j + 1].set(jnp.where(hn > 1e-300, w / jnp.maximum(hn, 1e-300), 0.0))
        return j + 1, V, Hs, small(Hs)[1]

    j, V, Hs, _ = jax.lax.while_loop(lambda c: (c[0] < restart) & (c[3] > tol), body,
                                     (jnp.asarray(0), V, Hs, beta))
    y = small(Hs)[0]
    return y @ V[:restart], j


def gmres_solve(J, b, idx, mask, rtol: float, restart: int, max_steps: int):
    """``(x, ok, steps)``: x with ``J x = b`` by restarted, left-preconditioned GMRES on ``P⁻¹J x = P⁻¹b``
    (module docstring) from x = 0, converged when ``‖P⁻¹(b − Jx)‖₂ ≤ rtol ‖P⁻¹b‖₂``, restarted every ``restart``
    steps, at most ``max_steps`` steps in all; ``ok`` False (and x non-finite) when it did not converge;
    ``steps``: the GMRES steps taken."""
    factors = block_factor(J, idx, mask)

    def A(v):
        return block_solve(factors, idx, mask, J @ v)

    c = block_solve(factors, idx, mask, b)
    tol = rtol * jnp.sqrt(jnp.sum(c * c))

    def res(x):
        r = c - A(x)
        return r, jnp.sqrt(jnp.sum(r * r))

    def body(s):
        x, r, _, steps = s
        dx, k = _cycle(A, r, restart, tol)
        x = x + dx
        r, rn = res(x)
        return x, r, rn, steps + k

    def more(s):
        return (s[2] > tol) & (s[3] < max_steps) & jnp.isfinite(s[2])

    x, _, rn, steps = jax.lax.while_loop(more, body, (jnp.zeros_like(b), c, jnp.sqrt(jnp.sum(c * c)),
                                                      jnp.asarray(0)))
    ok = (rn <= tol) & jnp.all(jnp.isfinite(x))
    return jnp.where(ok, x, jnp.nan), ok, steps


def lineax_gmres_solve(J, b, idx, mask, rtol: float, restart: int, max_steps: int):
    """The same solve by ``lineax.GMRES`` (left preconditioner P; kept for the benchmark's comparison: on the
    2-core CPU it took ~0.4 s per step at 3 000 unknowns, ~80× the step of :func:`gmres_solve`)."""
    import lineax as lx   # here, not at import: `hbjax frf` loads nothing it does not use (tests/test_cli_startup.py)

    factors = block_factor(J, idx, mask)
    structure = jax.ShapeDtypeStruct(b.shape, b.dtype)
    pre = lx.FunctionLinearOperator(lambda v: block_solve(factors, idx, mask, v), structure)
    sol = lx.linear_solve(lx.MatrixLinearOperator(J), b, lx.GMRES(rtol=rtol, atol=0.0, restart=restart,
                                                                  max_steps=max_steps),
                          options={"preconditioner": pre}, throw=False)
    return sol.value, sol.result == lx.RESULTS.successful, sol.stats["num_steps"]
