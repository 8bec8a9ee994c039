r"""A lumped bladed disk with under-platform friction dampers, dimensionless: ``hb.models.bladed_disk``.

**The sector** (3 DOFs, displacements in the direction of the blade's bending, the index is the sector DOF):

- 0: the disk's rim mass :math:`m_d`, held to the hub by :math:`k_g` and joined to the neighbouring rims by :math:`k_c`
  (the disk's circumferential stiffness, the only linear inter-sector coupling);
- 1: the platform (blade root) mass :math:`m_p`, on the rim through the shank :math:`k_r`;
- 2: the blade tip (airfoil) mass :math:`m_b`, on the platform through the airfoil's bending stiffness :math:`k_b`.

With :math:`x_j = (d_j, p_j, b_j)` on blade j (indices modulo N) and :math:`\theta = \omega t`:

.. math::
   m_d\ddot d_j + k_g d_j + k_r(d_j - p_j) + k_c(2d_j - d_{j-1} - d_{j+1}) &= 0 \\
   m_p\ddot p_j + k_r(p_j - d_j) + k_b(p_j - b_j) + T_j - T_{j-1} &= 0 \\
   m_b\ddot b_j + k_b(b_j - p_j) &= Q\cos(\theta + j\varphi)

plus the damping :math:`C = 2\zeta K` (stiffness-proportional, damping ratio ζ at ω = 1 for every mode of the
linear structure without dampers, the rim coupling included). The force is the engine order EO:
:math:`\varphi = 2\pi EO/N`, the phase of blade j's force (a stationary pattern :math:`\cos(EO\,\alpha)` seen at the
blade's angle :math:`\alpha_j = 2\pi j/N` as the disk turns at :math:`\Omega = \omega/EO`).

**The under-platform damper** between platforms j and j+1 is a Jenkins contact (:mod:`hbjax.elements.jenkins`) on
their relative displacement :math:`u_j = p_j - p_{j+1}`: a contact spring :math:`k_t` in series with a Coulomb slider,
:math:`T_j = k_t(u_j - y_j)`, :math:`|T_j| \le \mu N`. The damper (mass :math:`m_D` at radius :math:`r`) is pressed
against the platforms by its centrifugal force, so the normal load and the slip force are

.. math::  N = m_D\, r\, \Omega_0^2,\qquad S = \mu N = \mu\, m_D\, r\, \Omega_0^2,

at the operating speed :math:`\Omega_0` (``speed``), held constant across the narrow band swept through a resonance
(the classical assumption, e.g. Yang & Menq 1998; Sanliturk, Ewins & Stanbridge 2001). With ``damper=False`` the
contacts are left out (no damper; the platforms are free).

**Units.** Dimensionless: :math:`m_b = k_b = 1` (an isolated cantilevered blade has frequency 1 with the platform
held), force amplitude ``force`` = Q, displacements in units of :math:`Q/k_b`; the defaults put a blade-dominated mode
family near ω ≈ 1, crossed by the rim's family which stiffens with the nodal diameter (the ZZENF diagram,
:meth:`hbjax.models.CyclicModel.frequencies`). Mistuning scales the airfoil stiffness :math:`k_b` of blade j by
:math:`1 + \delta_j` (a dict may also scatter ``slip_force`` and ``contact_stiffness``).

References: J.H. Griffin, *Friction damping of resonant stresses in gas turbine engine airfoils*, J. Eng. Power 102
(1980) 329–333; B.D. Yang, C.H. Menq, *Characterization of 3D contact kinematics and prediction of resonant response of
structures having 3D frictional constraint*, J. Sound Vib. 217 (1998) 909–925; D.S. Whitehead, *Effect of mistuning on
the vibration of turbo-machine blades induced by wakes*, J. Mech. Eng. Sci. 8 (1966) 15–21.
"""

from __future__ import annotations

import numpy as np

from .. import _validate
from ..elements.jenkins import jenkins
from ..model import Model, model_constructor
from .._cyclic.assembly import MISTUNING_KEYS
from .cyclic import Coupling, check_engine_order, cyclic

__all__ = ["bladed_disk", "sample_mistuning", "DISK", "PLATFORM", "TIP"]

#: sector DOF indices
DISK, PLATFORM, TIP = 0, 1, 2


def sample_mistuning(mistuning, n_sectors: int):
    """``mistuning`` as given to :func:`bladed_disk`, normalised: None, a dict of (N,) deviations (tuples), from a
    vector (blade stiffness), a dict, or ``("normal", sigma, seed)`` (δ_j ~ N(0, σ²), NumPy's default generator)."""
    if mistuning is None:
        return None
    if isinstance(mistuning, tuple) and len(mistuning) == 3 and isinstance(mistuning[0], str):
        kind, sigma, seed = mistuning
        if kind != "normal":
            raise ValueError(f"mistuning: the sampled form is ('normal', sigma, seed), got kind {kind!r}")
        _validate.positive("mistuning sigma", sigma, strict=False)
        mistuning = np.random.default_rng(int(seed)).normal(0.0, float(sigma), n_sectors)
    if not isinstance(mistuning, dict):
        mistuning = {"stiffness": mistuning}
    out = {}
    for key, v in mistuning.items():
        arr = np.asarray(v, dtype=float)
        if arr.shape != (n_sectors,):
            raise ValueError(f"mistuning[{key!r}]: one relative deviation per blade, shape ({n_sectors},), got {arr.shape}")
        out[key] = tuple(float(a) for a in arr)
    return tuple(sorted(out.items()))


def bladed_disk(n_sectors: int = 24, engine_order: int = 3, mistuning=None, damper: bool = True, **params):
    """The lumped bladed disk of the module notes as a :class:`hbjax.models.CyclicModel` (one sector with the
    travelling-wave coupling when tuned, the full assembly of all N sectors when mistuned).

    **Arguments:**
    - ``n_sectors``: N ≥ 3 blades. ``engine_order``: EO in 0..N−1 (outside it aliases and is refused).
    - ``mistuning``: None (tuned), a vector (N,) of relative deviations δ_j of the airfoil stiffness k_b,
      ``("normal", sigma, seed)`` (δ_j ~ N(0, σ²)), or a dict over ``"stiffness"``, ``"slip_force"``,
      ``"contact_stiffness"``.
    - ``damper``: True (the under-platform dampers) or False (none).
    - ``**params`` (numeric, differentiable, in the units of the module notes; defaults in parentheses):
      ``m_disk`` (3.0), ``m_platform`` (0.3), ``m_blade`` (1.0), ``k_ground`` (1.0), ``k_coupling`` (5.0),
      ``k_root`` (10.0), ``k_blade`` (1.0), ``zeta`` (0.005), ``force`` Q (0.01), ``k_contact`` k_t (2.0),
      ``mu`` (0.5), ``damper_mass`` m_D (0.02), ``radius`` r (1.0), ``speed`` Ω0 (1.0).

    A mistuned disk also has its deviations as numeric parameters, ``mistuning_stiffness``,
    ``mistuning_slip_force``, ``mistuning_contact_stiffness`` ((N,) each, zeros where not scattered), so
    ``model.with_params(mistuning_stiffness=δ)`` is another sample of the same structure: samples stack, vmap and
    serve as the scenarios of :func:`hbjax.studies.optimise` (``robust={"samples": ...}``,
    :func:`hbjax.studies.mistuned_design`).
    """
    unknown = set(params) - set(_DEFAULTS)
    if unknown:
        raise ValueError(f"bladed_disk: unknown parameter(s) {sorted(unknown)}; the parameters are {sorted(_DEFAULTS)}")
    if not isinstance(damper, (bool, np.bool_)):
        raise ValueError(f"damper: True (under-platform dampers) or False (none), got {damper!r}")
    check_engine_order(engine_order, n_sectors)
    mis = sample_mistuning(mistuning, int(n_sectors))
    values = {**_DEFAULTS, **params}
    static = dict(n_sectors=int(n_sectors), engine_order=int(engine_order), damper=bool(damper))
    if mis is None:
        return _tuned_disk(**static, **values)
    mis = dict(mis)
    bad = set(mis) - set(MISTUNING_KEYS)
    if bad:
        raise ValueError(f"mistuning: unknown key(s) {sorted(bad)}; the per-blade scatter may be {MISTUNING_KEYS}")
    if not damper and set(mis) - {"stiffness"}:
        raise ValueError("mistuning: 'slip_force' and 'contact_stiffness' scatter the dampers; with damper=False "
                         "only 'stiffness' applies")
    deviations = {f"mistuning_{k}": np.asarray(mis.get(k, np.zeros(int(n_sectors)))) for k in MISTUNING_KEYS}
    return _mistuned_disk(**static, **values, **deviations)


_DEFAULTS = dict(m_disk=3.0, m_platform=0.3, m_blade=1.0, k_ground=1.0, k_coupling=5.0, k_root=10.0, k_blade=1.0,
                 zeta=0.005, force=0.01, k_contact=2.0, mu=0.5, damper_mass=0.02, radius=1.0, speed=1.0)


@model_constructor(static=("n_sectors", "engine_order", "damper"))
def _tuned_disk(n_sectors, engine_order, damper, m_disk, m_platform, m_blade, k_ground, k_coupling, k_root, k_blade,
                zeta, force, k_contact, mu, damper_mass, radius, speed):
    return _disk(n_sectors, engine_order, None, damper, **_numeric(locals()))


@model_constructor(static=("n_sectors", "engine_order", "damper"))
def _mistuned_disk(n_sectors, engine_order, damper, m_disk, m_platform, m_blade, k_ground, k_coupling, k_root, k_blade,
                   zeta, force, k_contact, mu, damper_mass, radius, speed, mistuning_stiffness, mistuning_slip_force,
                   mistuning_contact_stiffness):
    """The full assembly; the per-blade deviations are numeric parameters (``model.params["mistuning_stiffness"]``
    etc., (N,) each), so ``with_params(mistuning_stiffness=δ)`` is another sample of the same structure."""
    mis = {"stiffness": mistuning_stiffness}
    if damper:
        mis.update(slip_force=mistuning_slip_force, contact_stiffness=mistuning_contact_stiffness)
    return _disk(n_sectors, engine_order, mis, damper, **_numeric(locals()))


def _numeric(values: dict) -> dict:
    return {k: values[k] for k in _DEFAULTS}


def _disk(n_sectors, engine_order, mistuning, damper, m_disk, m_platform, m_blade, k_ground, k_coupling, k_root, k_blade,
          zeta, force, k_contact, mu, damper_mass, radius, speed):
    import jax.numpy as jnp

    for name, v in (("m_disk", m_disk), ("m_platform", m_platform), ("m_blade", m_blade), ("k_ground", k_ground),
                    ("k_root", k_root), ("k_blade", k_blade), ("k_contact", k_contact), ("mu", mu),
                    ("damper_mass", damper_mass), ("radius", radius), ("speed", speed)):
        _validate.positive(name, v)
    _validate.positive("k_coupling", k_coupling, strict=False)
    _validate.positive("zeta", zeta, strict=False)
    _validate.finite("force", force)
    M = jnp.diag(jnp.stack([m_disk, m_platform, m_blade]).astype(float))
    Kb = k_blade * jnp.array([[0.0, 0.0, 0.0], [0.0, 1.0, -1.0], [0.0, -1.0, 1.0]])
    Kr = k_root * jnp.array([[1.0, -1.0, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
    Ks = Kb + Kr + k_ground * jnp.array([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    f = jnp.zeros(3).at[TIP].set(force)
    sector = Model(M, 2.0 * zeta * Ks, Ks, f, force_sin=jnp.zeros(3), autonomous=False)
    elements = ()
    if damper:
        slip = mu * damper_mass * radius * speed**2                   # S = μN, N = m_D r Ω0²
        # q = [d_j, p_j, d_{j+1}, p_{j+1}]: u = p_j − p_{j+1}
        elements = (jenkins([0.0, 1.0, 0.0, -1.0], kd=k_contact, slip_force=slip),)
    coupling = Coupling(left=[DISK, PLATFORM], right=[DISK, PLATFORM],
                        stiffness=jnp.stack([k_coupling, 0.0 * k_coupling]),
                        damping=jnp.stack([2.0 * zeta * k_coupling, 0.0 * k_coupling]), elements=elements)
    return cyclic(sector, n_sectors, coupling, engine_order=engine_order,
                  mistuning=mistuning,
                  blade_stiffness=Kb, blade_tip=TIP)
