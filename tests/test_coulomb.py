"""Coulomb frictional oscillator (thesis chapter 7): exact piecewise solution vs Newmark, QSTC limits, energy.

All dynamic cases run in ONE vmapped exact call and ONE vmapped Newmark call (module fixtures), so the file
compiles each solver once.
"""

import math

import jax
import numpy as np
import pytest

import hbjax as hb
from hbjax.studies import coulomb as C
from hbjax.studies import qstc
from hbjax.timeint.coulomb import exact as CE
from hbjax.timeint.coulomb import newmark as CN

# (beta, omega, eta, delta, xi)
CASES = {
    "b51_w005": (0.51, 0.05, 0.0, 0.0, 0.0),
    "b51_w009": (0.51, 0.09, 0.0, 0.0, 0.0),
    "b51_w047": (0.51, 0.47, 0.0, 0.0, 0.0),
    "b51_w076": (0.51, 0.76, 0.0, 0.0, 0.0),
    "varN_quad": (0.9, 0.6, 0.5, math.pi / 2, 0.0),
    "varN_inph": (0.85, 0.8, 0.7, 0.0, 0.0),
    "damped": (0.51, 0.3, 0.0, 0.0, 0.15),
    "low_b3": (0.3, 0.02, 0.0, 0.0, 0.0),
    "low_b51": (0.51, 0.02, 0.0, 0.0, 0.0),
    "low_b7": (0.7, 0.02, 0.0, 0.0, 0.0),
    "zs_b2": (0.2, 1.3, 0.0, 0.0, 0.0),
    "zs_b5": (0.5, 1.2, 0.0, 0.0, 0.0),
    # resonance Ω = 1: bounded for β ≥ π/4 whatever the phase of N, unbounded below (§7.5.7)
    "res_b9_d0": (0.9, 1.0, 0.5, 0.0, 0.0),
    "res_b9_d90": (0.9, 1.0, 0.5, math.pi / 2, 0.0),
    "res_b9_d45": (0.9, 1.0, 0.5, math.pi / 4, 0.0),
    "res_b7_d0": (0.7, 1.0, 0.5, 0.0, 0.0),
    "res_b7_d90": (0.7, 1.0, 0.5, math.pi / 2, 0.0),
    "res_b7_d45": (0.7, 1.0, 0.5, math.pi / 4, 0.0),
    # shakedown: β_cr(0.5, 90°) = 1.1547
    "shake_above": (1.2, 0.5, 0.5, math.pi / 2, 0.0),
    "shake_below": (1.1, 0.5, 0.5, math.pi / 2, 0.0),
}
NAMES = list(CASES)
NEWMARK = ["b51_w005", "b51_w009", "b51_w047", "b51_w076", "varN_quad", "varN_inph", "damped"]
OPTS = dict(tol=1e-6, max_cycles=300, n_buf=512)


def idx(name):
    return NAMES.index(name)


@pytest.fixture(scope="module")
def exact():
    cols = np.array([CASES[n] for n in NAMES]).T
    raw = CE.simulate_batch(*cols, **OPTS)
    ss = hb.studies.coulomb_steady_state  # public entry on the same points (its own compile) is tested below
    return cols, raw, ss


@pytest.fixture(scope="module")
def newmark():
    cols = np.array([CASES[n] for n in NEWMARK]).T
    return CN.newmark_batch(*cols, steps_per_period=2000, tol=1e-6, max_cycles=300)


def lane(res, i):
    return jax.tree_util.tree_map(lambda x: x[i], res)


def test_stops_beta_051(exact, newmark):
    """Fig 7.3: β = 0.51, Ω = 0.05, 0.09, 0.47, 0.76. Thesis: 10, 6, 2, 0; we find the same, and so does Newmark."""
    _, r, _ = exact
    got = [int(r.stops[idx(n)]) for n in NEWMARK[:4]]
    nm = [int(x) for x in np.asarray(newmark.stops)[:4]]
    assert got == nm
    assert got == [10, 6, 2, 0]


@pytest.mark.parametrize("name", NEWMARK)
def test_exact_matches_newmark(exact, newmark, name):
    """Same steady state (max|v|, max|v'|, dissipation to 1e-3 relative, equal stops) by two independent methods."""
    _, r, _ = exact
    i, j = idx(name), NEWMARK.index(name)
    assert int(r.status[i]) == 0 and int(newmark.status[j]) == 0
    for fe, fn in (("max_displacement", "max_displacement"), ("max_velocity_tau", "max_velocity_tau"),
                   ("dissipation", "dissipation")):
        a, b = float(getattr(r, fe)[i]), float(getattr(newmark, fn)[j])
        assert abs(a - b) <= 1e-3 * abs(b), (name, fe, a, b)
    assert int(r.stops[i]) == int(newmark.stops[j])


def test_low_frequency_limit(exact):
    """Ω = 0.02: max displacement → QSTC 1 - β (7.8) within 1.5 %, but max velocity / QSTC (7.12) is 1.5-2 (§7.4.4)."""
    cols, r, _ = exact
    for n in ("low_b3", "low_b51", "low_b7"):
        i = idx(n)
        b, w = cols[0, i], cols[1, i]
        q = qstc.constant_normal(b)
        ratio_d = float(r.max_displacement[i]) / float(q.max_displacement)
        ratio_v = float(r.max_velocity_tau[i]) / w / float(q.max_velocity)
        assert abs(ratio_d - 1.0) < 0.015, (n, ratio_d)
        assert 1.5 < ratio_v < 2.0, (n, ratio_v)


def test_dissipation_equals_friction_work_and_load_work(exact):
    """W from the solver = ∮ βn|dv| and = ∮ Q dv summed on a fine sampling of the exact steady-state trajectory."""
    cols, r, _ = exact
    for n in ("b51_w047", "varN_quad", "varN_inph", "b51_w005"):
        i = idx(n)
        p = CE.make_params(*cols[:, i])
        tau, v, vd, _ = CE.trajectory(lane(r, i), p, n=400_001)
        nn = 1.0 + p.eta * np.sin(float(p.omega) * tau + float(p.delta))
        nmid = 0.5 * (nn[1:] + nn[:-1])
        w_fric = float(p.beta) * np.sum(nmid * np.abs(np.diff(v)))
        q = np.sin(float(p.omega) * tau)
        w_load = np.sum(0.5 * (q[1:] + q[:-1]) * np.diff(v))
        W = float(r.dissipation[i])
        assert abs(w_fric - W) <= 1e-6 * W, (n, w_fric, W)
        assert abs(w_load - W) <= 1e-5 * W, (n, w_load, W)  # energy balance at steady state (ξ = 0)


def test_constant_normal_dissipation_proportional_to_amplitude(exact):
    """Constant N, v monotone between its extremes: W = β ∮|dv| = 4β·amplitude (§7.4.4, last remark).

    Exact for a periodic orbit; the steady state is periodic to the criterion tol = 1e-6, hence the tolerance."""
    cols, r, _ = exact
    for n in ("b51_w005", "b51_w009", "b51_w047", "b51_w076", "zs_b2", "low_b7"):
        i = idx(n)
        amp = 0.5 * float(r.v_max[i] - r.v_min[i])
        assert abs(float(r.dissipation[i]) - 4 * cols[0, i] * amp) <= 1e-6 * float(r.dissipation[i]), n


def test_den_hartog_zero_stop(exact):
    """0 stops: the exact steady state is Den Hartog's symmetric motion (7.16) — displacement and velocity."""
    cols, r, _ = exact
    for n in ("zs_b2", "zs_b5", "b51_w076"):
        i = idx(n)
        b, w = cols[0, i], cols[1, i]
        assert int(r.stops[i]) == 0
        dh = float(C.den_hartog_max_displacement(b, w))
        assert abs(float(r.max_displacement[i]) - dh) <= 2e-5 * dh, (n, float(r.max_displacement[i]), dh)
        zv = float(C.zero_stop_max_velocity(b, w))
        assert abs(float(r.max_velocity_tau[i]) / w - zv) <= 2e-5 * zv


def test_bounded_at_resonance_above_pi_over_4(exact):
    """β = 0.9 ≥ π/4: a steady state at Ω = 1 for δ = 0, 45°, 90° (η = 0.5); β = 0.7: the amplitude keeps growing."""
    _, r, _ = exact
    for d in ("d0", "d45", "d90"):
        i, j = idx(f"res_b9_{d}"), idx(f"res_b7_{d}")
        assert int(r.status[i]) == 0 and float(r.max_displacement[i]) < 5.0
        # unbounded: no steady state in 300 cycles; growth ≈ (π - 4β)/π per cycle·(Q1/k) → ≥ 0.1 per cycle
        assert int(r.status[j]) == 1 and float(r.max_displacement[j]) > 30.0, float(r.max_displacement[j])


def test_shakedown_above_beta_cr(exact):
    """β > β_cr (7.36): the mass ends stuck (no dissipation, zero velocity); just below it keeps slipping."""
    _, r, _ = exact
    bc = float(qstc.beta_cr(0.5, math.pi / 2))
    assert 1.1 < bc < 1.2
    i, j = idx("shake_above"), idx("shake_below")
    assert float(r.dissipation[i]) == 0.0 and float(r.max_velocity_tau[i]) == 0.0 and int(r.status[i]) == 0
    assert float(r.dissipation[j]) > 1e-3


def test_public_entry_shapes_and_units(exact):
    """coulomb_steady_state: arrays in → arrays out (same shape), velocity in ω Q1/k, same numbers as the solver."""
    cols, r, ss = exact
    B = np.array([[0.51, 0.51], [0.51, 0.51]])
    W = np.array([[0.05, 0.09], [0.47, 0.76]])
    out = ss(B, W)
    assert out.stops_per_cycle.shape == (2, 2)
    np.testing.assert_array_equal(np.asarray(out.stops_per_cycle), [[10, 6], [2, 0]])
    i = idx("b51_w047")
    # default tol 1e-4 vs fixture 1e-6: steady states agree to the criterion's accuracy
    assert abs(float(out.max_velocity[1, 0]) - float(r.max_velocity_tau[i]) / 0.47) < 1e-3
    assert abs(float(out.dissipation[1, 0]) - float(r.dissipation[i])) < 1e-3 * float(r.dissipation[i])


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(beta=0.0, omega=0.5), "beta"),
        (dict(beta=-0.1, omega=0.5), "beta"),
        (dict(beta=0.5, omega=0.0), "omega"),
        (dict(beta=0.5, omega=-1.0), "omega"),
        (dict(beta=0.5, omega=0.5, eta=1.0), "eta"),
        (dict(beta=0.5, omega=0.5, eta=1.5), "eta"),
        (dict(beta=0.5, omega=0.5, xi=-0.1), "xi"),
        (dict(beta=0.5, omega=float("nan")), "omega"),
    ],
)
def test_bad_input(kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name}:"):
        hb.studies.coulomb_steady_state(**kwargs)
