"""Coulomb steady states as exact periodic orbits (hbjax.timeint.coulomb.shooting via hb.studies.coulomb_steady_state)
against an independent NumPy/SciPy event-driven march run for many cycles (tests/coulomb_reference.py), closed forms
(Den Hartog's zero-stop motion) and finite differences of the period map.

All orbits come from ONE compiled batch (module fixture).
"""

import math
import warnings

import coulomb_reference as ref
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import hbjax as hb
from hbjax.studies import coulomb as C
from hbjax.studies import qstc
from hbjax.timeint.coulomb import exact as CE
from hbjax.timeint.coulomb import shooting as CS

# Fig 7.5's ranges: β ∈ [0.02, 0.98] with Ω ∈ [0.02, 0.1] and Ω ∈ [0.1, 1.5]; constant and varying normal load
CONFIGS = {
    "low_const": ((0.02, 0.1), 0.0, 0.0),
    "high_const": ((0.1, 1.5), 0.0, 0.0),
    "low_varying": ((0.02, 0.1), 0.5, math.pi / 2),
    "high_varying": ((0.1, 1.5), 0.5, math.pi / 2),
}
N_RANDOM = 3
SLOW = (0.02, 0.986, 0.0, 0.0)  # small β just below resonance: multiplier 0.9989, a march settles in ~2·10⁴ cycles
UNBOUNDED = (0.7, 1.0, 0.5, 0.0)  # Ω = 1, β < π/4: no bound (§7.5.7)
SHAKE = (1.2, 0.5, 0.5, math.pi / 2)  # β > β_cr(0.5, 90°) = 1.1547: stuck for good
SLIDING = (1.1, 0.5, 0.5, math.pi / 2)  # just below β_cr: keeps slipping


def _random_points():
    rng = np.random.default_rng(0)
    pts = {}
    for name, ((lo, hi), eta, delta) in CONFIGS.items():
        pts[name] = [(rng.uniform(0.02, 0.98), rng.uniform(lo, hi), eta, delta) for _ in range(N_RANDOM)]
    return pts


POINTS = _random_points()
ALL = [p for name in CONFIGS for p in POINTS[name]] + [SLOW, UNBOUNDED, SHAKE, SLIDING]


@pytest.fixture(scope="module")
def orbits():
    cols = np.array(ALL).T
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = hb.studies.coulomb_steady_state(*cols, batch=32)
    return jax.tree_util.tree_map(np.asarray, r), [str(w.message) for w in caught]


def lane(r, point):
    i = ALL.index(point)
    return jax.tree_util.tree_map(lambda x: x[i], r)


@pytest.mark.parametrize("config", list(CONFIGS))
def test_random_points_match_long_march(orbits, config):
    """Stops per cycle equal; max displacement, v extremes, max velocity and dissipation to 1e-8 (relative) of an
    independent event-driven march from rest run until its phase-0 state repeats to 1e-12."""
    r, _ = orbits
    for p in POINTS[config]:
        o = lane(r, p)
        m = ref.steady_state(*p)
        assert m["periodicity"] <= 1e-12, (p, m["cycles"], m["periodicity"])
        assert int(o.status) == 0 and int(o.stops_per_cycle) == m["stops"], (p, int(o.stops_per_cycle), m["stops"])
        w = p[1]
        pairs = [(o.v_max, m["v_max"]), (o.v_min, m["v_min"]), (o.max_displacement, max(m["v_max"], -m["v_min"])),
                 (o.max_velocity, m["max_velocity_tau"] / w), (o.dissipation, m["dissipation"])]
        for got, want in pairs:
            assert abs(float(got) - want) <= 1e-8 * abs(want), (p, float(got), want)


def test_periodic_and_energy_balance(orbits):
    """Every orbit found returns to itself to 1e-10 and its load work equals its friction work to 1e-10 (ξ = 0:
    the closed-form integrals of ∮ sin(Ωτ) dv and ∮ βn|dv| are computed independently)."""
    r, _ = orbits
    ok = r.status == 0
    assert ok.sum() == len(ALL) - 1  # all but the unbounded case
    assert np.all(r.residual[ok] <= 1e-10), r.residual[ok]
    slip = ok & ~r.shakedown
    np.testing.assert_array_less(np.abs(r.work_load - r.dissipation)[slip], 1e-10 * r.dissipation[slip])


def test_slowly_settling_case_is_exact(orbits):
    """β = 0.02, Ω = 0.986: a march would need ~2·10⁴ cycles to settle to 1e-10 (multiplier 0.9989); the orbit is
    periodic to 1e-10 after a few dozen cycles,
    symmetric, and its max displacement and velocity are Den Hartog's exact zero-stop motion (7.16) to 1e-10."""
    r, _ = orbits
    o = lane(r, SLOW)
    assert int(o.status) == 0 and int(o.stops_per_cycle) == 0
    assert float(o.multiplier) > 0.998  # it really is the slow case
    assert float(o.residual) <= 1e-10 and int(o.cycles) < 40
    assert abs(float(o.work_load) - float(o.dissipation)) <= 1e-10 * float(o.dissipation)
    assert abs(float(o.v_max) + float(o.v_min)) <= 1e-10 * float(o.v_max)
    dh = float(C.den_hartog_max_displacement(SLOW[0], SLOW[1]))
    assert abs(float(o.max_displacement) - dh) <= 1e-10 * dh
    zv = float(C.zero_stop_max_velocity(SLOW[0], SLOW[1]))
    assert abs(float(o.max_velocity) - zv) <= 1e-9 * zv


def test_every_point_accounted_for(orbits):
    """Ω = 1, β = 0.7 < π/4: status UNBOUNDED with its reason (and one warning naming it); above β_cr shakedown
    (status 0, stuck: no dissipation, no velocity); just below β_cr the mass keeps slipping."""
    r, warned = orbits
    u = lane(r, UNBOUNDED)
    assert int(u.status) == CS.UNBOUNDED and "unbounded" in str(u.message)
    assert any("1 x unbounded" in w for w in warned), warned
    assert float(qstc.beta_cr(0.5, math.pi / 2)) < SHAKE[0]
    s = lane(r, SHAKE)
    assert int(s.status) == 0 and bool(s.shakedown) and float(s.dissipation) == 0.0 and float(s.max_velocity) == 0.0
    sl = lane(r, SLIDING)
    assert int(sl.status) == 0 and not bool(sl.shakedown) and float(sl.dissipation) > 1e-3


@pytest.mark.parametrize("point", [(0.51, 0.47, 0.0, 0.0), (0.9, 0.6, 0.5, math.pi / 2), (0.51, 0.76, 0.0, 0.0)],
                         ids=["2stops", "1stop_varying", "0stops"])
def test_period_map_jacobian_is_exact(point):
    """The Jacobian of one cycle (implicit-function derivatives of the event times, closed-form stick ends) equals
    central finite differences of the period map to 1e-6, at a state near the orbit (events: stops, reversals)."""
    p = CE.make_params(*point)
    c = CE.consts(p, 8)
    t0 = 1.3

    @jax.jit
    def cycle(x):
        st = CE.prepare(c, CE.start_cycle(t0, x[0], x[1], t0 + c.T, False))
        st = jax.lax.while_loop(lambda s: ~s.done, lambda s: CE.prepare(c, CE.advance(c, s)), st)
        return st.x1, st.dx1

    x = jnp.array([0.3, 0.4])
    _, J = cycle(x)
    h = 1e-6
    fd = np.stack([(np.asarray(cycle(x + h * e)[0]) - np.asarray(cycle(x - h * e)[0])) / (2 * h) for e in jnp.eye(2)],
                  axis=1)
    np.testing.assert_allclose(np.asarray(J), fd, rtol=1e-6, atol=1e-6 * np.abs(fd).max())
