r"""The Griffin friction-damper model with a varying normal load (thesis ch. 8), dimensionless.

A mass–spring–dashpot (m, k, c) linked by a contact spring :math:`k_d` to a massless Coulomb
damper (Griffin 1980), with the tangential load on the mass and a varying normal load on the
damper (thesis eqs 8.1–8.2):

.. math::  m\ddot v + c\dot v + k v + T = Q_1\sin(\omega t),\qquad
           T = k_d (v - y),\quad |T| \le fN(t),\quad N(t) = N_0 + N_1\sin(\omega t + \delta).

Scaled by m = k = Q1 = 1 (time by :math:`\sqrt{m/k}`, displacement by :math:`Q_1/k`): frequency
:math:`\Omega_f = \omega/\sqrt{k/m}`, :math:`c = 2\zeta`, slip force :math:`fN_0 = \beta`,
:math:`N/N_0 = 1 + \eta\sin(\Omega_f t + \delta)`. The natural frequency is 1 with the damper
free and :math:`\sqrt{1 + k_d/k}` with it stuck.
"""

from __future__ import annotations

import numpy as np

from .. import _validate
from .._pytree import is_concrete
from ..elements.jenkins import jenkins
from ..model import Model, model_constructor


@model_constructor(static=("method", "n_samples"))
def griffin(kd_over_k=1.5, zeta=0.1, beta=1.1, eta=0.9, delta=np.pi / 2, method="exact", n_samples=None) -> Model:
    """Griffin damper with varying normal load (dimensionless, m = k = Q1 = 1; δ in rad).

    **Arguments:** ``kd_over_k`` contact stiffness ratio k_d/k > 0; ``zeta`` damping ratio
    ζ = c/(2√(km)) ≥ 0; ``beta`` = fN0/Q1 > 0; ``eta`` = N1/N0 in [0, 1) (η ≥ 1 separates the
    contact); ``delta`` phase δ of N(t) relative to Q(t) = Q1 sin(ωt); ``method`` "exact"
    (transition angles) or "aft" (``n_samples`` samples per period).
    """
    _validate.positive("kd_over_k", kd_over_k)
    _validate.positive("zeta", zeta, strict=False)
    _validate.positive("beta", beta)
    _validate.finite("delta", delta)
    if is_concrete(eta):
        e = float(np.asarray(eta))
        if not 0.0 <= e < 1.0:
            raise ValueError(
                f"eta: N1/N0 must satisfy 0 <= eta < 1 (the normal load N0(1 + η sin(ωt + δ)) must stay "
                f"positive, no separation), got eta = {e!r}"
            )
    damper = jenkins([1.0], kd=kd_over_k, slip_force=beta, eta=eta, delta=delta, method=method, n_samples=n_samples)
    return Model(M=1.0, C=2.0 * zeta, K=1.0, force=0.0, force_sin=1.0, elements=[damper], autonomous=False)
