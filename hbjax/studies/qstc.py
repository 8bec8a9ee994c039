"""Quasi-static (QSTC, no mass) closed forms for the Coulomb oscillator (thesis §7.3, §7.5.2-7.5.4, appendix B).

Massless problem: |sin θ - v(θ)| ≤ β n(θ), n = 1 + η sin(θ + δ), θ = ωt, v in units of Q1/k. The mass sticks
while the inequality is strict and slides along ``v = sin θ ∓ βn(θ)`` otherwise. Velocities are ``dv/dθ``, i.e. in
units of ω Q1/k; dissipation ``W = ∮ βn |dv|`` in units of Q1²/k (``dissipation``) and ``W̃ = W/(fN0 Q1/k) =
W/β`` (``dissipation_normalised``, the thesis's W̃ of eqs 7.30, 7.33).

With the rotating vectors of appendix B (``R_f sin(θ - α_f) = sin θ - βη sin(θ+δ)``,
``R_b sin(θ + α_b) = sin θ + βη sin(θ+δ)``), forward slip is ``v = -β + R_f sin(θ - α_f)`` and backward slip
``v = β + R_b sin(θ + α_b)``; each slip phase ends at the crest of its sinusoid:

    v_max = R_f - β,  v_min = β - R_b                                                      (B.11, B.12)
    g1 = (R_f - 2β)/R_b,  g2 = (2β - R_b)/R_f   (phase of the sinusoids at slip onset)     (B.15, B.18)
    |v'|max = max(R_b if g1 ≥ 0 else R_b√(1-g1²),  R_f if g2 ≤ 0 else R_f√(1-g2²))         (B.21, B.22)

**Checked against the numerical quasi-static march** (:func:`march`; tests in ``tests/test_coulomb_qstc.py``):

* 7.8, 7.12, 7.13 (constant N), 7.25-7.30 (in phase), 7.31, 7.33 (quadrature), B.11-B.17, B.19-B.20, 7.36: as
  typeset, agree with the march.
* 7.32 and B.21-B.22 as typeset have a fraction in their first branch (``√(1+β²η²)/(2√(...))``): a typesetting
  merge of the two branches. The first branch is the crest velocity ``R_b`` (B.21) and ``R_f`` (B.22), i.e.
  ``√(1+β²η²)`` for δ = 90°; the march confirms this corrected form, the typeset one disagrees.
* B.8, second branch: ``-2βη cos δ`` under the root must be ``+2βη cos δ`` (as in B.7); we use atan2.
* B.24 and B.28 as typeset have the wrong sign of the term ``cos(2ωt_stop + α_bs + δ)`` (resp. ``-α_fs``): our
  derivation gives, with c_b = δ - α_b, φ_b = π - arcsin g1, c_f = δ + α_f, φ_f = arcsin g2,

      W̃_1 = R_b [1 + g1 - η/4 (cos c_b + cos(2φ_b + c_b)) - η/2 (3π/2 - φ_b) sin c_b]
      W̃_2 = R_f [1 - g2 + η/4 (cos c_f + cos(2φ_f + c_f)) + η/2 (π/2 - φ_f) sin c_f]

  which matches the march and reduces to 7.30 (δ = 0) and 7.33 = B.31 (δ = 90°); the typeset B.24 + B.28
  (:func:`dissipation_typeset`) does not (it is off by ``η(R_b cos c_b - R_f cos c_f)/2``, which vanishes only
  for η = 0).
* B.16 as typeset, ``β1 = (η cos δ - √(4 - η² + η² cos² δ))/(η² - 4)``, is correct (equal to our root).

All functions take numpy/JAX arrays (broadcast) and need 0 < β < β_cr(η, δ) (shakedown above), 0 ≤ η < 1.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from jax import lax

from .. import _validate
from .._jit import jit


class Qstc(NamedTuple):
    v_max: jax.Array  # Q1/k
    v_min: jax.Array
    max_displacement: jax.Array  # max |v|
    amplitude: jax.Array  # (v_max - v_min)/2
    max_velocity: jax.Array  # max |dv/dθ|, units ω Q1/k
    dissipation: jax.Array  # Q1²/k
    dissipation_normalised: jax.Array  # W/(f N0 Q1/k)


def _check(beta, eta=0.0, delta=0.0, *, shakedown=True):
    _validate.positive("beta", beta)
    _validate.in_range("eta", eta, 0.0, 1.0, hi_open=True)
    _validate.finite("delta", delta)
    if shakedown and _validate.is_concrete(beta, eta, delta):
        bc = np.asarray(beta_cr(eta, delta))
        if np.any(np.asarray(beta) >= bc):
            raise ValueError(
                f"beta: must be < beta_cr(eta, delta) = {np.min(bc):.6g} (eq. 7.36; above it the QSTC state is "
                f"shakedown, no slip), got {beta!r}"
            )


def beta_cr(eta, delta=0.0):
    """Shakedown limit (eq. 7.36): β_cr = √((1 - η² cos² δ)/(1 - η²)); a stuck state exists for β ≥ β_cr."""
    eta = jnp.asarray(eta, jnp.float64)
    c = jnp.cos(jnp.asarray(delta, jnp.float64))
    return jnp.sqrt((1.0 - eta**2 * c**2) / (1.0 - eta**2))


def constant_normal(beta) -> Qstc:
    """Constant N (η = 0): v_max = 1 - β (7.8); |v'|max = 1 for β ≤ 1/2, 2√(β(1-β)) above (7.12);
    W = 4β(1-β) Q1²/k (7.13)."""
    _check(beta)
    b = jnp.asarray(beta, jnp.float64)
    vmax = 1.0 - b
    vel = jnp.where(b <= 0.5, 1.0, 2.0 * jnp.sqrt(b * (1.0 - b)))
    W = 4.0 * b * (1.0 - b)
    return Qstc(vmax, -vmax, vmax, vmax, vel, W, W / b)


def in_phase(beta, eta) -> Qstc:
    """δ = 0 (Jang & Barber): v_max = 1 - β(1+η) (7.25), v_min = -(1 - β(1-η)) (7.26), max |v| = 1 - β(1-η) (7.27),
    amplitude 1 - β (7.28), |v'|max = 1 + βη for β ≤ 1/(2+η) else 2√(β(1-β)(1+η)) (7.29),
    W̃ = 4(1-β)(1-βη²)/(1-β²η²) (7.30)."""
    _check(beta, eta, 0.0)
    b, e = jnp.asarray(beta, jnp.float64), jnp.asarray(eta, jnp.float64)
    vmax = 1.0 - b * (1.0 + e)
    vmin = -(1.0 - b * (1.0 - e))
    vel = jnp.where(b <= 1.0 / (2.0 + e), 1.0 + b * e, 2.0 * jnp.sqrt(b * (1.0 - b) * (1.0 + e)))
    Wn = 4.0 * (1.0 - b) * (1.0 - b * e**2) / (1.0 - b**2 * e**2)
    return Qstc(vmax, vmin, jnp.maximum(vmax, -vmin), 0.5 * (vmax - vmin), vel, b * Wn, Wn)


def quadrature(beta, eta) -> Qstc:
    """δ = 90°: max |v| = amplitude = √(1+β²η²) - β (7.31); |v'|max = √(1+β²η²) for β ≤ β1 = 1/√(4-η²), else
    2√(β√(1+β²η²) - β²) (7.32 corrected: see module docstring); W̃ = 4(√(1+β²η²) - β)/(1+β²η²) (7.33, B.31)."""
    _check(beta, eta, np.pi / 2)
    b, e = jnp.asarray(beta, jnp.float64), jnp.asarray(eta, jnp.float64)
    R = jnp.sqrt(1.0 + b**2 * e**2)
    vmax = R - b
    b1 = 1.0 / jnp.sqrt(4.0 - e**2)
    vel = jnp.where(b <= b1, R, 2.0 * jnp.sqrt(b * R - b**2))
    Wn = 4.0 * (R - b) / (1.0 + b**2 * e**2)
    return Qstc(vmax, -vmax, vmax, vmax, vel, b * Wn, Wn)


def quadrature_velocity_typeset(beta, eta):
    """Eq. 7.32 exactly as typeset (first branch √(1+β²η²)/(2√(β√(1+β²η²) - β²))): kept to document the typo."""
    b, e = jnp.asarray(beta, jnp.float64), jnp.asarray(eta, jnp.float64)
    R = jnp.sqrt(1.0 + b**2 * e**2)
    low = 2.0 * jnp.sqrt(b * R - b**2)
    return jnp.where(b <= 1.0 / jnp.sqrt(4.0 - e**2), R / low, low)


def _general_parts(b, e, d):
    cd, sd = jnp.cos(d), jnp.sin(d)
    rf = jnp.sqrt(1.0 + b**2 * e**2 - 2.0 * b * e * cd)  # B.3
    rb = jnp.sqrt(1.0 + b**2 * e**2 + 2.0 * b * e * cd)  # B.7
    af = jnp.arctan2(b * e * sd, 1.0 - b * e * cd)  # B.4
    ab = jnp.arctan2(b * e * sd, 1.0 + b * e * cd)  # B.8 (corrected second branch)
    g1 = (rf - 2.0 * b) / rb  # B.15
    g2 = (2.0 * b - rb) / rf  # B.18
    return rf, rb, af, ab, g1, g2


def general(beta, eta, delta) -> Qstc:
    """Any phase δ (appendix B): B.11-B.14 displacements, B.21-B.22 (corrected first branches) velocity,
    dissipation from our corrected B.24 + B.28 (module docstring)."""
    _check(beta, eta, delta)
    b, e, d = (jnp.asarray(x, jnp.float64) for x in (beta, eta, delta))
    rf, rb, af, ab, g1, g2 = _general_parts(b, e, d)
    vmax = rf - b  # B.11
    vmin = b - rb  # B.12
    vel_b = jnp.where(g1 >= 0.0, rb, rb * jnp.sqrt(jnp.maximum(1.0 - g1**2, 0.0)))  # B.21 (= B.17 for g1 < 0)
    vel_f = jnp.where(g2 <= 0.0, rf, rf * jnp.sqrt(jnp.maximum(1.0 - g2**2, 0.0)))  # B.22 (= B.20 for g2 > 0)
    phb = jnp.pi - jnp.arcsin(g1)
    phf = jnp.arcsin(g2)
    cb, cf = d - ab, d + af
    w1 = rb * (1.0 + g1 - e / 4.0 * (jnp.cos(cb) + jnp.cos(2.0 * phb + cb)) - e / 2.0 * (1.5 * jnp.pi - phb) * jnp.sin(cb))
    w2 = rf * (1.0 - g2 + e / 4.0 * (jnp.cos(cf) + jnp.cos(2.0 * phf + cf)) + e / 2.0 * (0.5 * jnp.pi - phf) * jnp.sin(cf))
    Wn = w1 + w2
    return Qstc(vmax, vmin, jnp.maximum(vmax, -vmin), 0.5 * (vmax - vmin), jnp.maximum(vel_b, vel_f), b * Wn, Wn)


def general_velocity_sb17(beta, eta, delta):
    """B.17 and B.20 as typeset (velocities at the slip onsets), for the test against the march."""
    b, e, d = (jnp.asarray(x, jnp.float64) for x in (beta, eta, delta))
    rf, rb, *_ = _general_parts(b, e, d)
    c = jnp.cos(d)
    vb = 2.0 * jnp.sqrt(b * (e * c - b + rf))
    vf = 2.0 * jnp.sqrt(-b * (b + e * c - rb))
    return vb, vf


def beta_1_2(eta, delta):
    """Thresholds of B.16 and B.19 as typeset: backward (β1) and forward (β2) slip start past the crest."""
    e, c = jnp.asarray(eta, jnp.float64), jnp.cos(jnp.asarray(delta, jnp.float64))
    root = jnp.sqrt(4.0 - e**2 + e**2 * c**2)
    return (e * c - root) / (e**2 - 4.0), (e * c + root) / (4.0 - e**2)


def dissipation_typeset(beta, eta, delta):
    """W̃ = (W1 + W2)/(fN0 Q1/k) from B.24 and B.28 exactly as typeset (kept to document the sign error)."""
    b, e, d = (jnp.asarray(x, jnp.float64) for x in (beta, eta, delta))
    rf, rb, af, ab, g1, g2 = _general_parts(b, e, d)
    tbs = jnp.pi - jnp.arcsin(g1) - ab  # B.25 (ω t_bs)
    tsb = 1.5 * jnp.pi - ab  # B.26
    tfs = jnp.arcsin(g2) + af  # B.29
    tsf = 0.5 * jnp.pi + af  # B.30
    w1 = rb * (1.0 + g1 - e / 4.0 * (jnp.cos(2 * tbs + ab + d) + jnp.cos(2 * tsb + ab + d) - 2 * (tsb - tbs) * jnp.sin(ab - d)))
    w2 = rf * (1.0 - g2 + e / 4.0 * (jnp.cos(2 * tfs - af + d) + jnp.cos(2 * tsf - af + d) + 2 * (tsf - tfs) * jnp.sin(af + d)))
    return w1 + w2


# ------------------------------------------------------------------------------------------- numerical march


def march(beta, eta=0.0, delta=0.0, *, n: int = 100_000, cycles: int = 3) -> Qstc:
    """Numerical quasi-static solution: the rate-independent sliding problem marched over ``cycles`` cycles.

    ``v_{i+1} = clip(v_i, sin θ - βn(θ), sin θ + βn(θ))`` on ``n`` steps per cycle from v = 0 (the catching-up
    scheme of the sweeping process: exact at the samples when the constraint moves monotonically between them).
    Statistics from the last cycle: extremes of v, max |Δv/Δθ|, W = Σ β n̄ |Δv|. Independent of the closed forms.
    """
    _validate.positive("beta", beta)
    _validate.in_range("eta", eta, 0.0, 1.0, hi_open=True)
    b, e, d = jnp.broadcast_arrays(*(jnp.asarray(x, jnp.float64) for x in (beta, eta, delta)))
    out = _march(b.reshape(-1), e.reshape(-1), d.reshape(-1), n, cycles)
    return Qstc(*(x.reshape(b.shape) for x in out))


import functools  # noqa: E402


@functools.partial(jit, static_argnums=(3, 4))
def _march(b, e, d, n, cycles):
    dth = 2.0 * jnp.pi / n

    def one(b, e, d):
        def step(c, i):
            v, vmax, vmin, vel, W = c
            th = i * dth
            nn = 1.0 + e * jnp.sin(th + d)
            v1 = jnp.clip(v, jnp.sin(th) - b * nn, jnp.sin(th) + b * nn)
            last = i > (cycles - 1) * n
            nmid = 1.0 + e * jnp.sin(th - 0.5 * dth + d)
            dv = jnp.abs(v1 - v)
            return (v1, jnp.where(last, jnp.maximum(vmax, v1), vmax), jnp.where(last, jnp.minimum(vmin, v1), vmin),
                    jnp.where(last, jnp.maximum(vel, dv / dth), vel), jnp.where(last, W + b * nmid * dv, W)), None

        z = jnp.zeros((), jnp.float64)
        (v, vmax, vmin, vel, W), _ = lax.scan(step, (z, -jnp.inf, jnp.inf, z, z), jnp.arange(1, cycles * n + 1))
        return Qstc(vmax, vmin, jnp.maximum(vmax, -vmin), 0.5 * (vmax - vmin), vel, W, W / b)

    return jax.vmap(one)(b, e, d)
