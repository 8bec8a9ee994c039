r"""A clamped-free beam with one elastic dry-friction contact, as a modal ROM: NLvib-PEACE's example PEACE03.

The beam (:func:`hbjax.models.beam`): ``n_nodes`` equidistant nodes over ``length`` (so ``n_nodes − 1`` Hermite
elements), clamped at node 1 (x = 0), free at node ``n_nodes`` (x = length); nodes are counted from 1 here, as in
NLvib. A Jenkins element (:func:`hbjax.elements.jenkins`: tangential stiffness ``kt`` in N/m in series with a
Coulomb slider of limit force ``slip_force`` = μN in N) acts between node ``contact_node``'s deflection and the
ground. Damping is stiffness-proportional, :math:`C = \beta K` with :math:`\beta = 2\zeta/\omega_1` and ω₁ the
lowest natural frequency of the beam with the contact stuck (:math:`K + k_t w w^T`), as NLvib's example does (the
stuck mode's own damping ratio is below ζ by the share of its strain energy in the undamped contact spring). The model is reduced to the ``n_modes`` lowest mass-normalised modes of the beam **without** the contact
(free-interface modes, :func:`hbjax.reduce.modal_truncation` with no residual flexibility): :math:`M_r = I`,
:math:`K_r = \mathrm{diag}(\omega_j^2)`, :math:`C_r = \beta K_r`, the contact acting through :math:`w\Phi`.

Defaults are those of ``EXAMPLES/PEACE03_frictionBeamROM/PEACE_frictionBeam_NM.m`` in github.com/maltekrack/NLvib
(branch NLvib-PEACE), the example of J. Gross, M. Krack et al., *A new paradigm for multi-fidelity continuation using
parallel model refinement*, Comput. Methods Appl. Mech. Engrg. (2024), https://doi.org/10.1016/j.cma.2024.116860:
0.71 × 0.05 (bending) × 0.06 m steel-like beam (E = 141.22 GPa, ρ = 7850 kg/m³), 30 nodes, the contact at node
⌈0.4·30⌉ = 12, k_t = 3e7 N/m, μN = 2400 N, ζ = 1 %; the example's low- and high-fidelity ROMs keep 1 and 5 modes.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sl

from .. import _validate
from ..elements import jenkins
from ..reduce import modal_truncation
from ..model import Model
from .beam import beam

__all__ = ["friction_beam"]


def friction_beam(n_modes: int | None = 5, *, n_nodes: int = 30, contact_node: int = 12, kt: float = 3e7,
                  slip_force: float = 2400.0, zeta: float = 0.01, length: float = 0.71, height: float = 0.05,
                  width: float = 0.06, E: float = 141.22e9, rho: float = 7850.0, method: str = "exact",
                  n_samples: int | None = None):
    """The friction beam of the module notes (SI units). ``n_modes``: modes kept (None: the full FE model, 2·(n_nodes −
    1) DOFs); ``contact_node`` in [2, n_nodes] (1-based, node 1 is clamped); ``method``/``n_samples``: the Jenkins
    element's evaluation (``"exact"``, or ``"aft"`` on ``n_samples`` samples per period as NLvib's AFT).
    Returns an :class:`hbjax.reduce.ReducedModel` (``recovery`` = Φ) or, with ``n_modes=None``, an :class:`hbjax.Model`."""
    if not isinstance(n_nodes, (int, np.integer)) or isinstance(n_nodes, bool) or n_nodes < 2:
        raise ValueError(f"n_nodes: must be an integer ≥ 2, got {n_nodes!r}")
    if not isinstance(contact_node, (int, np.integer)) or isinstance(contact_node, bool) \
            or not 2 <= contact_node <= n_nodes:
        raise ValueError(f"contact_node: must be an integer in [2, {n_nodes}] (node 1 is clamped), got {contact_node!r}")
    for name, v in (("kt", kt), ("slip_force", slip_force), ("zeta", zeta)):
        _validate.positive(name, v, strict=name != "zeta")
    fe = beam(length, height, width, E, rho, n_nodes - 1, "clamped-free")
    w = np.zeros(fe.M.shape[0])
    w[fe.dof(contact_node - 1, "w")] = 1.0
    lam1 = sl.eigh(fe.K + kt * np.outer(w, w), fe.M, eigvals_only=True, subset_by_index=[0, 0])[0]
    C = 2.0 * zeta / np.sqrt(lam1) * fe.K
    el = jenkins(w, kt, slip_force, method=method, n_samples=n_samples)
    if n_modes is None:
        return Model(fe.M, C, fe.K, elements=[el], dof_labels=fe.labels)
    return modal_truncation(fe.M, fe.K, n_modes, C=C, elements=[el], dof_labels=fe.labels)
