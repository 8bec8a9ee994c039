r"""Chapter 9 (the self-excited ring): the statements with numbers that need no isola catalogue.

* §9.4.2, eq 9.10 and its table: the natural frequencies of the linear ring (η_Δ = 0.01, N = 12), from the
  eigenvalues of the model's stiffness matrix against ω_p² = 1 + 2η_Δ(1 - cos(2πp/N)) (the typeset 9.10 lacks
  the square: it gives ω_p², its root is the table).
* §9.4.1, Fig 9.3b: the single oscillator's limit-cycle fold ("0 < ξ1 ≲ 0.2"), by continuation of the one-harmonic
  HB against its closed form: with velocity amplitude A (ρ = 1), 2ξ1 = (3/2)ξ3 ω0² A² - (5/4)ξ5 ω0⁴ A⁴, whose
  maximum over A is ξ1 = 9ξ3²/(40ξ5) at ω0² A² = 3ξ3/(5ξ5).
* Fig 9.3a (not drawn before): the velocity-dependent force F = -2ξ1 ẋ + 2ξ3 ω0² x0² ẋ³ - 2ξ5 ω0⁴ x0⁴ ẋ⁵.

The isola catalogue, the 53 branches and the 12 steps are issue 13's item 3 (``hbjax ring isolas``).
"""

from __future__ import annotations

import numpy as np

from ...models.ring import ring
from .core import Claim, figure, register, style

THESIS_OMEGA = (1.0, 1.001, 1.005, 1.010, 1.015, 1.019, 1.020)


def _linear(small):
    m = ring(12, coupling=0.01)
    lam = np.sort(np.linalg.eigvalsh(np.asarray(m.K, float)))
    distinct = np.sqrt(lam[[0, 1, 3, 5, 7, 9, 11]])  # p = 0 single, p = 1…5 pairs, p = 6 single
    p = np.arange(7)
    closed = np.sqrt(1 + 2 * 0.01 * (1 - np.cos(2 * np.pi * p / 12)))
    claims = [Claim(f"9.10-omega{k}", "§9.4.2, table after eq 9.10", f"ω_{k} = {THESIS_OMEGA[k]:.3f}",
                    f"ω_{k} = √(eigenvalue {k}) of K (rad per unit time, τ = ω0 t)", distinct[k], thesis=THESIS_OMEGA[k],
                    thesis_tol=5e-4 + 1e-12, check=closed[k], check_how="ω_p² = 1 + 2η_Δ(1 - cos 2πp/N)",
                    check_tol=1e-12) for k in p]
    claims.append(Claim("9.10-typeset", "§9.4.2, eq 9.10", "ω_p = 1 + 2η_Δ(1 - cos(2pπ/N)) (as typeset)",
                        "eq 9.10 as typeset at p = 6 (it is ω_p²)", 1 + 2 * 0.01 * 2, thesis=THESIS_OMEGA[6],
                        thesis_tol=5e-4, note="the typeset formula gives ω_p²; its square root is the table"))
    return {"frequencies": {"p": p, "omega": distinct, "closed_form": closed}}, claims


register("eq9.10", 9, "§9.4.2: natural frequencies of the linear ring (N = 12, η_Δ = 0.01)",
         "The following table lists the natural frequencies [rad/s]: ω0 = 1, ω1 = 1.001, ω2 = 1.005, ω3 = 1.010, "
         "ω4 = 1.015, ω5 = 1.019, ω6 = 1.020", drawn_in_thesis=False)(_linear)


def _single(small):
    from ..._continuation import continuation
    from ..._solve import solve

    xi3, xi5, w0 = 0.3, 0.1, 2 * np.pi
    m = ring(1, xi1=0.1, coupling=0.0)
    s_up = (0.45 + np.sqrt(0.45**2 - 0.5 * 0.2)) / 0.25  # ω0²A² on the upper branch at ξ1 = 0.1
    A = np.sqrt(s_up) / w0
    sol = solve(m, 1.0, harmonics=1, guess=np.array([0.0, A, 0.0]), warn=False)
    br = continuation(m, "xi1", sol, (0.0, 0.3), direction=1.0, warn=False)
    folds = br.folds()
    fold = float(folds[0].param) if folds else np.nan
    closed = 9 * xi3**2 / (40 * xi5)
    # Fig 9.3a: the force law
    v = np.linspace(-0.25, 0.25, 201)
    cols = {"velocity": v}
    for x1 in (-0.4, -0.25, -0.1, 0.05, 0.2, 0.35, 0.6):
        cols[f"xi1={x1:g}"] = -2 * x1 * v + 2 * xi3 * w0**2 * v**3 - 2 * xi5 * w0**4 * v**5
    U = 0.5 * np.asarray(br.harmonic_amplitude(0, 1)) ** 2
    claims = [Claim("9.3-fold", "§9.4.1, Fig 9.3b", "in the range 0 < ξ1 ≲ 0.2 another solution appears (a stable "
                    "limit cycle of finite amplitude): the subcritical Hopf's fold", "ξ1 of the limit-cycle fold, "
                    "one-harmonic HB continuation", fold, thesis=0.2, thesis_tol=0.01, check=closed,
                    check_how="closed form 9ξ3²/(40ξ5) of the one-harmonic balance", check_tol=1e-6)]
    return {"force": cols, "branch": {"xi1": np.asarray(br.param), "U_max": U}}, claims


def _draw_single(t):
    fig, (a, b) = figure(2)
    c = t["force"]
    for k in [k for k in c if k != "velocity"]:
        a.plot(c["velocity"], c[k], label=k.replace("xi1", "ξ1"))
    style(a, "dimensionless velocity (–)", "velocity-dependent force (–)", "Fig 9.3a", fontsize=7)
    br = t["branch"]
    b.plot(br["xi1"], br["U_max"], "-")
    style(b, "ξ1 (–)", "U_max = ½ x_max² (–)", "Fig 9.3b: single oscillator, HB (H = 1)", legend=False)
    return fig


register("fig9.3", 9, "Fig 9.3: force law (a, not drawn before) and single-oscillator bifurcation (b)",
         "(a) Dimensionless velocity dependent force plotted versus the velocity for ξ1 = [-0.4, -0.25, -0.1, ..., "
         "0.6], ξ3 = 0.3, ξ5 = 0.1, ω0 = 2π, x0 = 1. (b) Maximum potential energy of one single oscillator plotted "
         "against the bifurcation parameter ξ1.", draw=_draw_single)(_single)
