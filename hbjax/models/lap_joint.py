r"""Two beams bolted in a lap joint: a cantilever whose middle is a frictional interface of many Jenkins contacts.

**Geometry** (SI units). Beam A, :math:`0 \le x \le L`, is clamped at x = 0; beam B, :math:`L - L_j \le x \le 2L - L_j`,
is free at its far end (the tip). Both have the rectangular section ``height`` h × ``width`` b and the material
(E, ρ). They overlap over ``overlap`` :math:`L_j`, B lying on A: A's top face (z = +h/2 from its axis) touches B's
bottom face (z = −h/2 from its own). Each beam is a chain of frame elements (:func:`hbjax.models.beam_element`,
per node u, w, θ): ``n_contacts`` − 1 equal elements over the overlap, whose nodes face each other in pairs,
and ``n_outside`` equal elements over each beam's free part.

**Contacts.** At each facing node pair i (A's node a_i, B's node b_i), with the Euler–Bernoulli surface
displacement :math:`u(z) = u - z\theta`,

.. math::  s_i = \big(u_{B} + \tfrac h2\theta_{B}\big)_{b_i} - \big(u_{A} - \tfrac h2\theta_{A}\big)_{a_i},
           \qquad g_i = w_{B,b_i} - w_{A,a_i}

are the tangential slip and the normal approach. The bolt holds the interface closed: a linear normal spring
``kn`` (N/m) on each :math:`g_i` (the preload is far above the dynamic normal force, so no contact opens), and a
Jenkins element (:func:`hbjax.elements.jenkins`) on each :math:`s_i`: a tangential spring ``kt`` (N/m) in series
with a Coulomb slider of limit :math:`\mu N_i`, where :math:`N_i = P\,p_i/\sum_j p_j` is contact i's share of the
bolt preload P (``preload``, N) under the pressure weights p (``pressure``; uniform by default).

**Coordinates.** The model is written in coordinates where each slip :math:`s_i` is a DOF: B's axial displacement
at b_i is replaced by :math:`u_{B,b_i} = s_i + u_{A,a_i} - \tfrac h2(\theta_{A,a_i} + \theta_{B,b_i})`, a Ritz
transformation x = T q (exact, invertible), so :math:`M = T^TM_xT`, :math:`K = T^TK_xT`, and every Jenkins element
acts on one DOF: the nonlinear DOFs are ``n_contacts`` of the model's ``3·(2n_outside + 2n_contacts) − 3``, so
harmonic balance condenses onto them exactly (:mod:`hbjax._structure._condense`). Damping is stiffness-proportional,
:math:`C = \beta K` with :math:`\beta = 2\zeta/\omega_1`, ω₁ the lowest natural frequency with every contact stuck
(:math:`K + k_t\sum_i e_{s_i}e_{s_i}^T`); that stuck mode's damping ratio is then ζ less the share of its strain
energy in the tangential springs, which are not damped (C must be classical in K's modes for condensation). The force
``force`` · cos ωt (N) acts on the tip's deflection.

Lap joints of this kind are the Brake–Reuß beam's (M. R. W. Brake et al., *The Mechanics of Jointed Structures*,
Springer 2018, ch. 1 and 2) and the Tribomechadynamics benchmark's subject; the quantity of interest is the first
bending mode's frequency and damping ratio against amplitude (hbjax's :func:`hbjax.nonlinear_mode`, and forced
response at phase resonance, ``benchmarks/bench_lap_joint.py``).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sl

from .. import _validate
from ..elements import jenkins
from ..model import Model
from ..reduce import ReducedModel, craig_bampton
from .beam import assemble

__all__ = ["lap_joint", "lap_joint_dofs"]


def _count(name, value, lo):
    if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < lo:
        raise ValueError(f"{name}: must be an integer ≥ {lo}, got {value!r}")
    return int(value)


def _physical(length, overlap, height, width, E, rho, n_contacts, n_outside):
    """The two beams' frame matrices side by side (A's DOFs, then B's; A's clamped node 0 removed) and their labels."""
    ell = overlap / (n_contacts - 1)
    free = np.full(n_outside, (length - overlap) / n_outside)
    lengths_a = np.concatenate([free, np.full(n_contacts - 1, ell)])
    lengths_b = lengths_a[::-1]
    A, I = height * width, width * height**3 / 12
    Ma, Ka = assemble(lengths_a, E * I, rho * A, E * A)
    Mb, Kb = assemble(lengths_b, E * I, rho * A, E * A)
    Mx, Kx = sl.block_diag(Ma[3:, 3:], Mb), sl.block_diag(Ka[3:, 3:], Kb)
    return Mx, Kx, _labels(len(lengths_a) + 1)


def _labels(n_nodes):
    """The physical DOFs' names: A's nodes 1 … n_nodes − 1 (node 0 clamped), then B's 0 … n_nodes − 1, each u, w, t."""
    return [f"A.{k}{j}" for j in range(1, n_nodes) for k in "uwt"] + [f"B.{k}{j}" for j in range(n_nodes) for k in "uwt"]


def lap_joint_dofs(n_contacts: int = 21, n_outside: int = 12) -> dict:
    """Indices in :func:`lap_joint`'s model: ``"slip"`` (the n_contacts slip DOFs s_i, from the clamp's side),
    ``"tip"`` (the tip's deflection), ``"labels"`` (every DOF's name: ``"A.w3"``, ``"B.t0"``, ``"s4"``)."""
    n_nodes = n_contacts + n_outside
    labels = _labels(n_nodes)
    for i in range(n_contacts):
        labels[labels.index(f"B.u{i}")] = f"s{i}"
    return {"slip": np.array([labels.index(f"s{i}") for i in range(n_contacts)]),
            "tip": labels.index(f"B.w{n_nodes - 1}"), "labels": tuple(labels)}


def lap_joint(n_contacts: int = 21, *, length: float = 0.3, overlap: float = 0.12, height: float = 0.01,
              width: float = 0.03, E: float = 210e9, rho: float = 7850.0, n_outside: int = 12, kt: float = 2e8,
              kn: float = 1e9, mu: float = 0.6, preload: float = 1e4, pressure=None, zeta: float = 1e-3,
              force: float = 0.0, n_modes: int | None = None) -> ReducedModel:
    """The lap-jointed cantilever of the module notes (SI units: m, Pa, kg/m³, N/m, N).

    ``n_contacts`` ≥ 2 contact pairs over the overlap, ``n_outside`` ≥ 1 elements on each beam's free part;
    ``pressure``: None (uniform) or ``n_contacts`` weights > 0 of the preload's distribution; ``zeta``: sets β = 2ζ/ω₁
    (module notes); ``force``: tip force amplitude. ``n_modes``: None, the whole model (condensed onto
    the slip DOFs by ``hb.frf``/``hb.solve``); or k, its Craig–Bampton reduction onto the slip DOFs and k
    fixed-interface modes (for :func:`hbjax.nonlinear_mode`, which does not condense). Returns an
    :class:`hbjax.reduce.ReducedModel` whose ``recovery`` gives the physical DOFs (both beams' u, w, θ, A's
    clamped node left out) from the model's; :func:`lap_joint_dofs` names the model's DOFs.
    """
    n_contacts, n_outside = _count("n_contacts", n_contacts, 2), _count("n_outside", n_outside, 1)
    for name, v in (("length", length), ("overlap", overlap), ("height", height), ("width", width), ("E", E),
                    ("rho", rho), ("kt", kt), ("kn", kn), ("mu", mu), ("preload", preload)):
        _validate.positive(name, v)
    _validate.positive("zeta", zeta, strict=False)
    _validate.finite("force", force)
    if not overlap < length:
        raise ValueError(f"overlap: must be shorter than each beam's length {length}, got {overlap!r}")
    p = np.ones(n_contacts) if pressure is None else np.asarray(pressure, dtype=float)
    if p.shape != (n_contacts,) or not np.all(np.isfinite(p)) or np.any(p <= 0):
        raise ValueError(f"pressure: must be None or {n_contacts} finite weights > 0 (one per contact), got shape "
                         f"{p.shape}")
    if n_modes is not None:
        _count("n_modes", n_modes, 0)
    Mx, Kx, xlabels = _physical(length, overlap, height, width, E, rho, n_contacts, n_outside)
    dofs = lap_joint_dofs(n_contacts, n_outside)
    ix = {lab: i for i, lab in enumerate(xlabels)}
    n = len(xlabels)
    T = np.eye(n)
    for i in range(n_contacts):
        a, b = n_outside + i, i           # A's node a_i faces B's node b_i (both at x = L - L_j + i·ℓ)
        row = ix[f"B.u{b}"]
        T[row, :] = 0.0
        T[row, dofs["slip"][i]] = 1.0
        T[row, ix[f"A.u{a}"]] = 1.0
        T[row, ix[f"A.t{a}"]] = T[row, ix[f"B.t{b}"]] = -height / 2
        g = np.zeros(n)
        g[ix[f"B.w{b}"]], g[ix[f"A.w{a}"]] = 1.0, -1.0
        Kx += kn * np.outer(g, g)
    M, K = T.T @ Mx @ T, T.T @ Kx @ T
    M, K = 0.5 * (M + M.T), 0.5 * (K + K.T)
    S = np.zeros((n_contacts, n))
    S[np.arange(n_contacts), dofs["slip"]] = 1.0
    lam1 = sl.eigh(K + kt * S.T @ S, M, eigvals_only=True, subset_by_index=[0, 0])[0]
    C = 2.0 * zeta / np.sqrt(lam1) * K
    f = np.zeros(n)
    f[dofs["tip"]] = force
    el = jenkins(S, kt, mu * preload * p / p.sum())
    if n_modes is None:
        return ReducedModel(Model(M, C, K, force=f, elements=[el], dof_labels=dofs["labels"]), T, tuple(xlabels))
    red = craig_bampton(M, K, dofs["slip"], n_modes, C=C, force=f, elements=[el], dof_labels=dofs["labels"])
    return ReducedModel(red, T @ np.asarray(red.recovery), tuple(xlabels))
