r"""Euler–Bernoulli beams from cubic Hermite finite elements (``hb.models.beam``), the structures' building block.

**Element** (length :math:`\ell`, bending stiffness EI in N·m², mass per length ρA in kg/m; nodal DOFs deflection
w (m) and rotation θ = w' (rad) at both ends, ordered :math:`(w_1, \theta_1, w_2, \theta_2)`). With the cubic
Hermite shape functions :math:`\psi(\xi)`, ξ = x/ℓ, the consistent matrices are
:math:`m_e = \rho A \ell\int_0^1 \psi\psi^T d\xi` and :math:`k_e = EI/\ell^3 \int_0^1 \psi''\psi''^T d\xi`:

.. math::  m_e = \frac{\rho A\ell}{420}\begin{bmatrix}156 & 22\ell & 54 & -13\ell\\ 22\ell & 4\ell^2 & 13\ell &
           -3\ell^2\\ 54 & 13\ell & 156 & -22\ell\\ -13\ell & -3\ell^2 & -22\ell & 4\ell^2\end{bmatrix},\quad
           k_e = \frac{EI}{\ell^3}\begin{bmatrix}12 & 6\ell & -12 & 6\ell\\ 6\ell & 4\ell^2 & -6\ell & 2\ell^2\\
           -12 & -6\ell & 12 & -6\ell\\ 6\ell & 2\ell^2 & -6\ell & 4\ell^2\end{bmatrix}

(e.g. J. S. Przemieniecki, *Theory of Matrix Structural Analysis*, McGraw-Hill 1968, ch. 5 and 11). With
``axial=True`` each node also has the axial displacement u (m), ordered :math:`(u, w, \theta)`, with the linear
bar element :math:`k_a = EA/\ell\,[[1, -1], [-1, 1]]`, :math:`m_a = \rho A\ell/6\,[[2, 1], [1, 2]]` (frame element,
bending and stretching uncoupled about the neutral axis).

**Beam** (:func:`beam`): ``n_elements`` equal elements over ``length``, a rectangular section ``height`` (in the bending
plane) × ``width``, :math:`EI = E\,\text{width}\,\text{height}^3/12`, :math:`\rho A = \rho\,\text{width}\,\text{height}`;
nodes 0 … n_elements from x = 0; ``supports`` removes the DOFs of a clamped end (all of the node's DOFs) or of a
pinned end (w, and u with ``axial``). NLvib's ``FE_EulerBernoulliBeam`` builds the same beam (its quadrature of the
same integrals); its example 08 beam (8 elements) and PEACE03 beam (29 elements) are rebuilt by this function to
round-off (tests/test_nlvib_contact.py, tests/test_peace03.py).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .. import _validate

__all__ = ["beam", "beam_element", "assemble", "BeamFE", "SUPPORTS"]

SUPPORTS = ("free", "clamped", "pinned")


def beam_element(length: float, EI: float, rhoA: float, EA: float | None = None):
    """``(m_e, k_e)`` of one element (module notes): 4 × 4 in ``(w1, θ1, w2, θ2)``, or 6 × 6 in
    ``(u1, w1, θ1, u2, w2, θ2)`` when the axial stiffness ``EA`` (N) is given."""
    L = float(length)
    ke = EI / L**3 * np.array([[12, 6 * L, -12, 6 * L], [6 * L, 4 * L**2, -6 * L, 2 * L**2],
                               [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L**2, -6 * L, 4 * L**2]])
    me = rhoA * L / 420 * np.array([[156, 22 * L, 54, -13 * L], [22 * L, 4 * L**2, 13 * L, -3 * L**2],
                                    [54, 13 * L, 156, -22 * L], [-13 * L, -3 * L**2, -22 * L, 4 * L**2]])
    if EA is None:
        return me, ke
    bend, ax = [1, 2, 4, 5], [0, 3]
    m6, k6 = np.zeros((6, 6)), np.zeros((6, 6))
    m6[np.ix_(bend, bend)], k6[np.ix_(bend, bend)] = me, ke
    m6[np.ix_(ax, ax)] = rhoA * L / 6 * np.array([[2.0, 1.0], [1.0, 2.0]])
    k6[np.ix_(ax, ax)] = EA / L * np.array([[1.0, -1.0], [-1.0, 1.0]])
    return m6, k6


def assemble(lengths, EI: float, rhoA: float, EA: float | None = None):
    """``(M, K)`` of a chain of elements of the given ``lengths`` (m), nodes 0 … len(lengths), no supports: per node
    ``(w, θ)``, or ``(u, w, θ)`` with ``EA``."""
    d = 2 if EA is None else 3
    n = d * (len(lengths) + 1)
    M, K = np.zeros((n, n)), np.zeros((n, n))
    for e, ell in enumerate(lengths):
        me, ke = beam_element(ell, EI, rhoA, EA)
        s = slice(d * e, d * e + 2 * d)
        M[s, s] += me
        K[s, s] += ke
    return M, K


class BeamFE(NamedTuple):
    """An assembled beam: ``M``, ``K`` (n × n, kg and N/m for the deflections), the node coordinates ``x`` (m, one
    per node 0 … n_elements), the kept DOFs' ``labels`` (``"w3"``, ``"t3"`` (θ), ``"u3"``) and :meth:`dof`."""

    M: np.ndarray
    K: np.ndarray
    x: np.ndarray
    labels: tuple

    def dof(self, node: int, kind: str = "w") -> int:
        """The index of node ``node``'s DOF ``kind`` (``"w"``, ``"t"`` or ``"u"``) among the kept DOFs."""
        name = f"{kind}{node}"
        if name not in self.labels:
            raise ValueError(f"node/kind: {name!r} is not a DOF of this beam (a supported DOF, or no such node; nodes "
                             f"0..{len(self.x) - 1}, kinds {sorted({s[0] for s in self.labels})})")
        return self.labels.index(name)


def _support(name, value):
    if value not in SUPPORTS:
        raise ValueError(f"supports: the {name} end must be one of {SUPPORTS}, got {value!r}")
    return value


def beam(length: float, height: float, width: float, E: float, rho: float, n_elements: int,
         supports=("clamped", "free"), *, axial: bool = False) -> BeamFE:
    """A uniform beam of ``n_elements`` Hermite elements (module notes), SI units (m, Pa, kg/m³).

    ``supports``: ``(left, right)``, each ``"free"``, ``"clamped"`` or ``"pinned"``, or one string
    ``"clamped-free"``. ``axial``: add the axial displacement u per node (frame elements). Returns a :class:`BeamFE`.
    """
    for name, v in (("length", length), ("height", height), ("width", width), ("E", E), ("rho", rho)):
        _validate.positive(name, v)
    if not isinstance(n_elements, (int, np.integer)) or isinstance(n_elements, bool) or n_elements < 1:
        raise ValueError(f"n_elements: must be an integer ≥ 1, got {n_elements!r}")
    if isinstance(supports, str):
        parts = supports.split("-")
        if len(parts) != 2:
            raise ValueError(f"supports: expected 'left-right' such as 'clamped-free', got {supports!r}")
        supports = parts
    left, right = (_support(n, s) for n, s in zip(("left", "right"), supports))
    A, I = height * width, width * height**3 / 12
    kinds = ("u", "w", "t") if axial else ("w", "t")
    M, K = assemble(np.full(n_elements, length / n_elements), E * I, rho * A, E * A if axial else None)
    labels = [f"{k}{j}" for j in range(n_elements + 1) for k in kinds]
    held = {"free": (), "clamped": kinds, "pinned": ("u", "w") if axial else ("w",)}
    drop = {f"{k}0" for k in held[left]} | {f"{k}{n_elements}" for k in held[right]}
    keep = [i for i, lab in enumerate(labels) if lab not in drop]
    return BeamFE(M[np.ix_(keep, keep)], K[np.ix_(keep, keep)], np.linspace(0.0, length, n_elements + 1),
                  tuple(labels[i] for i in keep))
