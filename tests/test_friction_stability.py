"""hb.stability of friction branches: the saltation monodromy (default for exact Jenkins elements) on a branch
with folds and an unstable segment.

Case: ẍ + 0.1ẋ + x + 0.5x³ + T = sin ωt, T a Jenkins element (k_d = 1, slip force 0.2): hardening enough to
fold the FRF (two folds near ω = 1.55 and 2.27), the middle branch between them unstable.
References: the branch's own folds (located by the continuation: a multiplier must cross +1 exactly in the
steps that contain them, and be 1 at them up to the HB truncation), and long Newmark stick/slip integrations
(hbjax.timeint.newmark, 1024 steps per period, with the cubic spring) started on the HB orbit: from a point
classified unstable the motion leaves the orbit, from stable points at nearly the same frequency it stays.
"""

import jax.numpy as jnp
import numpy as np
import pytest

import hbjax as hb
from hbjax._stability._saltation import orbit_state
from hbjax.elements import cubic_spring, jenkins
from hbjax.timeint.newmark import newmark_period_map

H = 5


def model():
    return hb.Model(M=1.0, C=0.1, K=1.0, force=0.0, force_sin=1.0, autonomous=False,
                    elements=[jenkins([1.0], kd=1.0, slip_force=0.2), cubic_spring([1.0], 0.5)])


@pytest.fixture(scope="module")
def branch():
    br = hb.frf(model(), omega=(0.5, 4.0), harmonics=H)
    return br, hb.stability(br)


def test_saltation_is_the_default_and_its_multipliers_cross_one_at_the_folds(branch):
    br, st = branch
    assert isinstance(st.info["floquet_method"], hb.Saltation) and st.info["floquet_fallback"].size == 0
    folds = [e for e in st.events if e.kind == "fold"]
    assert len(folds) == 2
    lead = np.max(np.real(st.multipliers), axis=1) - 1.0
    crossings = np.flatnonzero(np.sign(lead[:-1]) != np.sign(lead[1:]))
    assert sorted(crossings.tolist()) == sorted(e.index for e in folds)       # in the steps with the folds
    for e in folds:  # 1 at the fold up to the truncation of the orbit (measured 7.7e-4 and 1.1e-4 at H = 5)
        assert abs(np.max(np.real(e.data["multipliers"])) - 1.0) < 2e-3
    unstable = ~st.stable
    assert unstable.sum() >= 10
    lo, hi = sorted(e.omega for e in folds)
    assert np.all((br.omega[unstable] > lo - 1e-9) & (br.omega[unstable] < hi + 1e-9))
    # Hill (the former default, still available) gives the same classification here
    hill = hb.stability(br, method=hb.Hill(), locate=False)
    assert np.array_equal(hill.stable, st.stable)


def test_saltation_multipliers_equal_the_newmark_period_map_where_hill_differs_most(branch):
    """Hill's leading |μ| differs from Saltation's by up to 0.35 on the lower branch (measured, ω ≈ 2.48, a
    complex pair): there the finite-difference monodromy of the Newmark period map (4096 steps per period, on
    its own periodic orbit) agrees with Saltation to 1e-3 (measured 6e-5; Hill's pair is 0.35 off)."""
    br, st = branch
    hill = hb.stability(br, method=hb.Hill(), locate=False)
    k = int(np.argmax(np.abs(np.abs(hill.multipliers[:, 0]) - np.abs(st.multipliers[:, 0]))))
    assert st.stable[k]
    m, om = model(), float(br.omega[k])
    P = newmark_period_map(m, om, steps_per_period=4096)
    z = orbit_state(m, br.basis, jnp.asarray(br.X[k]), om)
    for _ in range(10):
        z = P(z)
    ref = np.linalg.eigvals(np.asarray(hb.fd_monodromy(P, z, eps=1e-5).Phi))
    ref = ref[np.abs(ref) > 1e-3]                       # the slider's multiplier 0 removed
    mu = np.asarray(st.multipliers[k])
    assert ref.shape == mu.shape
    assert np.max(np.abs(np.sort_complex(ref) - np.sort_complex(mu))) < 1e-3, (ref, mu)


def test_time_integration_leaves_the_unstable_orbit_and_stays_on_the_stable_ones(branch):
    br, st = branch
    k_un = np.flatnonzero(~st.stable)[np.sum(~st.stable) // 2]
    # the stable point nearest in frequency on each side of it along the branch: the lower and the upper branch
    # at (nearly) the same frequency
    stable = np.flatnonzero(st.stable)
    near = [int(ks[np.argmin(np.abs(br.omega[ks] - br.omega[k_un]))]) for ks in (stable[stable < k_un],
                                                                               stable[stable > k_un])]
    assert all(abs(br.omega[k] - br.omega[k_un]) < 0.05 for k in near), (br.omega[k_un], br.omega[near])
    m = model()
    for k in [k_un, *near[:2]]:
        om = float(br.omega[k])
        z0 = orbit_state(m, br.basis, jnp.asarray(br.X[k]), om)
        P = newmark_period_map(m, om, steps_per_period=1024)
        z, dev = z0, []
        for _ in range(30):
            z = P(z)
            dev.append(float(jnp.linalg.norm(z - z0) / jnp.linalg.norm(z0)))
        if st.stable[k]:
            assert max(dev) < 5e-3, (k, om, dev)   # HB truncation + Newmark step (measured ≤ 1.7e-3)
        else:
            assert dev[-1] > 0.3, (k, om, dev)     # jumps to another branch (measured 1.6)


def test_points_without_a_saltation_monodromy_fall_back_to_hill_with_a_warning(branch):
    br, _ = branch
    bad = br.replace(y=np.asarray(br.y).copy())
    bad.y[3, :-1] = np.nan
    with pytest.warns(RuntimeWarning, match="saltation monodromy could not be built at 1 of"):
        st = hb.stability(bad, locate=False)
    assert st.info["floquet_fallback"].tolist() == [3]
    assert not st.stable[3]
    ok = np.delete(np.arange(br.n_points), 3)
    assert np.all(np.isfinite(st.multipliers[ok]))
