r"""The coupling between neighbouring sectors, and the element through which one sector sees its neighbours.

**Interface coordinates.** Sector j is coupled to sector j+1 (indices modulo N) through the ``n_i`` *right*
DOFs of sector j and the ``n_i`` *left* DOFs of sector j+1, paired in order. The coupling acts on the
interface vector

.. math::  q_j = \begin{bmatrix} x_j[\mathrm{right}] \\ x_{j+1}[\mathrm{left}] \end{bmatrix} \in \mathbb{R}^{2n_i}

through a linear part :math:`K_q q_j + C_q \dot q_j` (springs and dashpots, ``(2n_i, 2n_i)`` symmetric matrices)
and any hbjax elements whose directions ``w`` are rows over :math:`q_j` (length :math:`2n_i`): a friction
contact between the platform edge of blade j (right DOF r) and that of blade j+1 (left DOF l) is
``hb.elements.jenkins(w=[1, -1], ...)`` on :math:`u = x_j[r] - x_{j+1}[l]`. Elements act only through their
directions on relative displacements, so any element with ``w`` rows fits (the Jenkins contacts now, the
contact elements of issue 30 when they land). The force on :math:`q_j` splits into its first half (on the
right DOFs of sector j) and its second (on the left DOFs of sector j+1).

**The travelling-wave view** (:class:`TravellingWave`). Under the travelling-wave condition
:math:`x_{j+1}(\theta) = x_j(\theta + \varphi)` the coefficients of the next sector are :math:`S(\varphi)X` (:mod:`.rotation`),
so sector 0 evaluates its coupling once, on :math:`q_0 = [X[\mathrm{right}],\ (S(\varphi)X)[\mathrm{left}]]`, keeps the
first half of the force on its right DOFs and receives on its left DOFs the second half of the force of contact
−1, which is the second half of contact 0's force shifted back by one sector: :math:`S(-\varphi) F_b`. This needs
every coupling element to be time-invariant (its force at :math:`\theta` depends on the motion only: springs,
polynomials, user elements without θ, Jenkins contacts), or to carry a prescribed θ-dependent part that travels
with the wave: a Jenkins contact's prescribed normal-load harmonics are those of contact 0 shifted by
:math:`j\varphi` at contact j, and the full assembly (:mod:`.assembly`) builds them so.
"""

from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from .._pytree import Pytree, is_concrete
from ..elements.base import Element
from ..fourier import HarmonicBasis
from .rotation import shift_matrix

__all__ = ["Coupling", "TravellingWave", "interface_force", "coupling_force", "first_harmonic_tangent"]


def _pair_matrix(value, n_i: int, name: str):
    """A coupling matrix on q (2n_i, 2n_i): None (zero), a scalar or (n_i,) vector of springs between the pairs
    (right[i] of sector j, left[i] of sector j+1), or a full symmetric matrix."""
    if value is None:
        return jnp.zeros((2 * n_i, 2 * n_i))
    arr = jnp.asarray(value, dtype=float)
    if arr.ndim <= 1:
        k = jnp.broadcast_to(arr, (n_i,)) if arr.ndim == 0 or arr.shape[0] == n_i else None
        if k is None:
            raise ValueError(f"{name}: one value per interface pair ({n_i}) or a ({2 * n_i}, {2 * n_i}) matrix, "
                             f"got shape {arr.shape}")
        d = jnp.diag(k)
        return jnp.block([[d, -d], [-d, d]])
    if arr.shape != (2 * n_i, 2 * n_i):
        raise ValueError(f"{name}: a matrix on the interface vector q = [x_j[right], x_j+1[left]] must be "
                         f"({2 * n_i}, {2 * n_i}), got shape {arr.shape}")
    if is_concrete(arr):
        a = np.asarray(arr)
        if not np.all(np.isfinite(a)) or not np.allclose(a, a.T, rtol=1e-12, atol=1e-14 * (1 + np.abs(a).max())):
            raise ValueError(f"{name}: the interface matrix must be finite and symmetric")
    return arr


class Coupling(Pytree):
    """``hb.models.Coupling(left, right, stiffness=None, damping=None, elements=())``: what joins sector j to j+1.

    **Arguments:**
    - ``left``, ``right``: sector DOF indices (the same number ``n_i`` each, paired in order): the right DOFs of
      sector j face the left DOFs of sector j+1. A DOF may be in both (a ring of masses: left = right).
    - ``stiffness``, ``damping``: springs/dashpots between the pairs (scalar or ``(n_i,)``: on
      :math:`x_j[r_i] - x_{j+1}[l_i]`), or a symmetric ``(2n_i, 2n_i)`` matrix on the interface vector
      :math:`q_j = [x_j[\\mathrm{right}], x_{j+1}[\\mathrm{left}]]` (force/length, force·time/length).
    - ``elements``: hbjax elements with directions over :math:`q_j` (length ``2 n_i``), e.g. friction contacts.
    """

    _data = ("K", "C", "elements")
    _static = ("left", "right")

    def __init__(self, left, right, stiffness=None, damping=None, elements=()):
        left = tuple(int(i) for i in np.atleast_1d(left))
        right = tuple(int(i) for i in np.atleast_1d(right))
        if len(left) != len(right) or not left:
            raise ValueError(f"left/right: the interface DOFs must match one to one (the same non-zero number on "
                             f"both sides), got {len(left)} left and {len(right)} right DOFs")
        for name, idx in (("left", left), ("right", right)):
            if len(set(idx)) != len(idx):
                raise ValueError(f"{name}: interface DOFs must be distinct, got {idx}")
        n_i = len(left)
        elements = tuple(elements)
        for i, e in enumerate(elements):
            if not isinstance(e, Element):
                raise ValueError(f"elements[{i}]: expected an hbjax element, got {type(e).__name__}")
            w = getattr(e, "w", None)
            if w is None or jnp.shape(w)[-1] != 2 * n_i:
                raise ValueError(f"elements[{i}].w: a coupling element acts on q = [x_j[right], x_j+1[left]], so its "
                                 f"direction(s) must have length 2 n_i = {2 * n_i}, got "
                                 f"{None if w is None else jnp.shape(w)}")
        self._set(K=_pair_matrix(stiffness, n_i, "stiffness"), C=_pair_matrix(damping, n_i, "damping"),
                  elements=elements, left=left, right=right)

    @property
    def n_interface(self) -> int:
        return len(self.left)


def interface_force(coupling: Coupling, basis: HarmonicBasis, Z, Zd, omega):
    """Fourier force ``(n_rows, 2 n_i)`` on the interface vector q from its coefficients Z and Ż ``(n_rows, 2 n_i)``."""
    F = Z @ coupling.K.T + Zd @ coupling.C.T
    for e in coupling.elements:
        F = F + e.fourier_force(basis, Z, Zd, omega)
    return F


def _scatter(n_dof: int, right, left, F_right, F_left):
    F = jnp.zeros(F_right.shape[:-1] + (n_dof,), dtype=F_right.dtype)
    return F.at[..., np.array(right)].add(F_right).at[..., np.array(left)].add(F_left)


def coupling_force(coupling: Coupling, basis: HarmonicBasis, n_dof: int, X_prev, X, X_next, Xd_prev, Xd, Xd_next, omega):
    """The coupling force ``(n_rows, n)`` on sector j from its two contacts, for independent coefficient matrices of
    sectors j−1, j, j+1 (and their velocities): the three-sector form that the nodal-diameter Floquet problem
    differentiates (:mod:`.floquet`)."""
    r, l, n_i = list(coupling.right), list(coupling.left), coupling.n_interface
    F_next = interface_force(coupling, basis, jnp.concatenate([X[:, r], X_next[:, l]], -1),
                             jnp.concatenate([Xd[:, r], Xd_next[:, l]], -1), omega)
    F_prev = interface_force(coupling, basis, jnp.concatenate([X_prev[:, r], X[:, l]], -1),
                             jnp.concatenate([Xd_prev[:, r], Xd[:, l]], -1), omega)
    return _scatter(n_dof, r, l, F_next[:, :n_i], F_prev[:, n_i:])


@partial(jax.jit, static_argnums=1)
def first_harmonic_tangent(element, n: int):
    """``(∂f_c1/∂c_1, −∂f_s1/∂c_1)`` (n, n) of ``element`` at the motion ``ε d cos θ`` (ε = 1e-9, d = 1..2), ω = 1:
    the stuck tangent the default starts use (:func:`hbjax._solve.linearised`, compiled here)."""
    degree = element.degree
    basis = HarmonicBasis((0, 1), n, 8 if degree is None else max(8, 2 * (degree + 1) + 1))
    c, s = basis.cos_row(1), basis.sin_row(1)
    D = jnp.asarray(basis.D)

    def f1(v):
        Xm = jnp.zeros((basis.n_rows, n)).at[c].set(v)
        F = element.fourier_force(basis, Xm, D @ Xm, 1.0)
        return F[c], F[s]

    Jc, Js = jax.jacfwd(f1)(1e-9 * jnp.linspace(1.0, 2.0, n))
    return Jc, -Js


class TravellingWave(Element):
    """The coupling of one sector to its two neighbours under the travelling-wave condition (module notes): the
    element the tuned cyclic model adds to the sector, so that every solver sees a plain model of one sector.

    Static: ``n_dof`` (sector DOFs) and ``phase`` φ = 2π·EO/N (rad).
    """

    _data = ("coupling",)
    _static = ("n_dof", "phase")

    def __init__(self, coupling: Coupling, n_dof: int, phase: float):
        self._set(coupling=coupling, n_dof=int(n_dof), phase=float(phase))

    @property
    def degree(self):
        degrees = [e.degree for e in self.coupling.elements]
        return None if any(d is None for d in degrees) else max(degrees, default=1)

    @property
    def hysteretic(self) -> bool:
        return any(e.hysteretic for e in self.coupling.elements)

    def half_wave_odd(self) -> bool:
        """The time shift commutes with the half-period shift, so this holds when it holds for every coupling element."""
        return all(e.half_wave_odd() for e in self.coupling.elements)

    def stuck_tangent(self, n: int):
        """``(K_e, C_e)`` at rest for the default starts of ``hb.solve``/``hb.frf``: what they would otherwise take
        by differentiating the first harmonic at a tiny motion, op by op on every call (∂f_c1/∂c_1 and
        −∂f_s1/∂c_1 at ω = 1), here one compiled program per coupling structure (:func:`first_harmonic_tangent`)."""
        return first_harmonic_tangent(self, int(n))

    def fourier_force(self, basis: HarmonicBasis, X, Xdot, omega):
        S = jnp.asarray(shift_matrix(basis, self.phase))
        r, l, n_i = list(self.coupling.right), list(self.coupling.left), self.coupling.n_interface
        Xn, Xdn = S @ X, S @ Xdot                                    # sector j+1
        F = interface_force(self.coupling, basis, jnp.concatenate([X[:, r], Xn[:, l]], -1),
                            jnp.concatenate([Xdot[:, r], Xdn[:, l]], -1), omega)
        return _scatter(self.n_dof, r, l, F[:, :n_i], S.T @ F[:, n_i:])   # contact j−1's on j: shifted back
