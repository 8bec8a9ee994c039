r"""The full assembly of N sectors (sector-major DOFs), per-blade mistuning, and the sector with fixed interfaces.

**DOF ordering.** DOF k of sector j is ``j·n + k`` (n = ``sector.n_dof``). Contact j joins sector j's right DOFs to
sector (j+1) mod N's left DOFs; its interface vector is :math:`q_j = P_j x` (:mod:`.interface`).

**Matrices.** :math:`M = I_N\otimes M_s`, :math:`C = I_N\otimes C_s + \sum_j P_j^T C_q P_j`,
:math:`K = I_N\otimes K_s + \mathrm{diag}(\delta^k)\otimes K_m + \sum_j P_j^T K_q P_j`, with :math:`\delta^k_j` the
relative stiffness deviation of blade j and :math:`K_m` the mistunable (blade) part of the sector stiffness.

**Forcing.** Engine order EO: blade j is forced by :math:`f(\theta + j\varphi)`, :math:`\varphi = 2\pi EO/N`, i.e.
:math:`f_{c,j} = f_c\cos j\varphi + f_s\sin j\varphi`, :math:`f_{s,j} = -f_c\sin j\varphi + f_s\cos j\varphi`.

**Elements.** Every sector element is placed on every sector and every coupling element on every contact, its
directions mapped to full DOFs: a Jenkins element becomes one element with all N·m contacts (its slip forces and
contact stiffnesses scaled per blade by :math:`1 + \delta^S_j`, :math:`1 + \delta^{k_d}_j`; prescribed load harmonics
shifted by :math:`j\varphi`), any other element with directions ``w`` one copy per placement.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from ..elements.base import Element
from ..elements.jenkins import AbstractJenkins
from .interface import Coupling

__all__ = ["MISTUNING_KEYS", "sector_indices", "contact_indices", "engine_order_force", "assemble", "fixed_interface", "check_placeable"]

#: per-blade scatter a mistuning dict may hold (relative deviations, one per blade)
MISTUNING_KEYS = ("stiffness", "slip_force", "contact_stiffness")


def sector_indices(n_dof: int, n_sectors: int) -> np.ndarray:
    """(N, n): the full DOF index of DOF k of sector j."""
    return np.arange(n_sectors)[:, None] * n_dof + np.arange(n_dof)[None, :]


def contact_indices(coupling: Coupling, n_dof: int, n_sectors: int) -> np.ndarray:
    """(N, 2 n_i): the full DOF indices of the interface vector q_j of contact j."""
    j = np.arange(n_sectors)[:, None]
    return np.concatenate([j * n_dof + np.array(coupling.right)[None, :],
                           ((j + 1) % n_sectors) * n_dof + np.array(coupling.left)[None, :]], axis=1)


def check_placeable(element, where: str) -> None:
    """Raise unless the element can be placed on other DOFs (it acts through directions ``w``)."""
    if not isinstance(element, Element) or getattr(element, "w", None) is None:
        raise ValueError(f"{where}: a cyclic model places its elements on every sector through their directions w; "
                         f"{type(element).__name__} has none")


def _rotate_loads(A, B, phases):
    """Load harmonics (m, H_N) of contact 0 shifted by each phase (N,): (N, m, H_N) each."""
    h = np.arange(1, A.shape[-1] + 1)
    ang = phases[:, None, None] * h[None, None, :]
    c, s = jnp.cos(ang), jnp.sin(ang)
    return A[None] * c + B[None] * s, -A[None] * s + B[None] * c


def _place_rows(rows, index, n_full: int):
    """Rows (m, n_loc) placed at the full DOFs ``index`` (N, n_loc) of every copy: (N, m, n_full)."""
    out = jnp.zeros((index.shape[0], rows.shape[0], n_full), dtype=rows.dtype)
    return out.at[np.arange(index.shape[0])[:, None, None], np.arange(rows.shape[0])[None, :, None],
                  index[:, None, :]].set(jnp.broadcast_to(rows[None], (index.shape[0],) + rows.shape))


def replicate(element, index, n_full: int, phases, slip_scale=None, kd_scale=None) -> list:
    """The element placed on each row of ``index`` (N, n_loc) of an ``n_full``-DOF model (module notes)."""
    N = index.shape[0]
    if isinstance(element, AbstractJenkins):
        W, kd, S0, A, B, Cp = element.contact_arrays()
        m = W.shape[0]
        per_blade = lambda v, scale: jnp.broadcast_to(v[None], (N, m)) * (1.0 if scale is None else (1.0 + scale)[:, None])
        kd_all, S_all = per_blade(kd, kd_scale), per_blade(S0, slip_scale)
        A_all, B_all = _rotate_loads(A, B, phases) if A.shape[-1] else (jnp.zeros((N,) + A.shape),) * 2
        flat = lambda a: a.reshape((N * m,) + a.shape[2:])
        return [element.replace(w=flat(_place_rows(W, index, n_full)), kd=flat(kd_all), slip_force=flat(S_all),
                                load_cos=flat(A_all), load_sin=flat(B_all),
                                coupling=flat(_place_rows(Cp, index, n_full)))]
    w = jnp.asarray(element.w)
    placed = _place_rows(jnp.atleast_2d(w), index, n_full)
    return [element.replace(w=placed[j, 0] if w.ndim == 1 else placed[j]) for j in range(N)]


def _scatter_blocks(n_full: int, index, block):
    """Σ_j P_jᵀ block P_j for the index rows (N, k) and one (k, k) block."""
    N, k = index.shape
    out = jnp.zeros((n_full, n_full))
    return out.at[index[:, :, None], index[:, None, :]].add(jnp.broadcast_to(block, (N, k, k)))


def engine_order_force(sector, n_sectors: int, phase: float):
    """``(f_c, f_s)`` (N·n,) of the full assembly: blade j forced by :math:`f(\theta + j\varphi)` (module notes)."""
    phases = phase * np.arange(int(n_sectors))
    cj, sj = jnp.cos(phases)[:, None], jnp.sin(phases)[:, None]
    fc = (sector.force[None] * cj + sector.force_sin[None] * sj).reshape(-1)
    fs = (-sector.force[None] * sj + sector.force_sin[None] * cj).reshape(-1)
    return fc, fs


def assemble(sector, coupling: Coupling, n_sectors: int, phase: float, mistuning=None, blade_stiffness=None):
    """``(M, C, K, force, force_sin, elements)`` of the full N-sector model (module notes). ``mistuning``: None or a
    dict over :data:`MISTUNING_KEYS` of (N,) relative deviations; ``blade_stiffness``: K_m (n, n)."""
    n, N = sector.n_dof, int(n_sectors)
    n_full = n * N
    mis = mistuning or {}
    eye = jnp.eye(N)
    sec, con = sector_indices(n, N), contact_indices(coupling, n, N)
    M = jnp.kron(eye, sector.M)
    C = jnp.kron(eye, sector.C) + _scatter_blocks(n_full, con, coupling.C)
    K = jnp.kron(eye, sector.K) + _scatter_blocks(n_full, con, coupling.K)
    if "stiffness" in mis:
        K = K + jnp.kron(jnp.diag(jnp.asarray(mis["stiffness"], dtype=float)), blade_stiffness)
    phases = phase * np.arange(N)
    fc, fs = engine_order_force(sector, N, phase)
    scales = dict(slip_scale=mis.get("slip_force"), kd_scale=mis.get("contact_stiffness"))
    elements = []
    for e in sector.elements:
        elements += replicate(e, sec, n_full, phases, **scales)
    for e in coupling.elements:
        elements += replicate(e, con, n_full, phases, **scales)
    return M, C, K, fc, fs, elements


def fixed_interface(sector, coupling: Coupling):
    """``(K, C, elements)`` of one sector whose neighbours are held at rest: the coupling of contact j with
    :math:`x_{j+1} = 0` (its first half, on the right DOFs) and of contact j−1 with :math:`x_{j-1} = 0` (its second
    half, on the left DOFs)."""
    n, n_i = sector.n_dof, coupling.n_interface
    r, l = np.array(coupling.right), np.array(coupling.left)
    K = sector.K.at[np.ix_(r, r)].add(coupling.K[:n_i, :n_i]).at[np.ix_(l, l)].add(coupling.K[n_i:, n_i:])
    C = sector.C.at[np.ix_(r, r)].add(coupling.C[:n_i, :n_i]).at[np.ix_(l, l)].add(coupling.C[n_i:, n_i:])
    # local coordinates of q with the neighbour at rest: q = [x[r], 0] for contact j, [0, x[l]] for contact j−1;
    # a placement that maps the neighbour's half to a dummy DOF n (dropped) keeps the element's own layout
    index = np.stack([np.concatenate([r, np.full(n_i, n)]), np.concatenate([np.full(n_i, n), l])])
    elements = []
    for e in coupling.elements:
        for p in replicate(e, index, n + 1, np.zeros(2)):
            W = p.w[..., :n]
            Cp = p.coupling[..., :n] if isinstance(p, AbstractJenkins) else None
            elements.append(p.replace(w=W, coupling=Cp) if Cp is not None else p.replace(w=W))
    return K, C, list(sector.elements) + elements
