"""Random families of friction FRFs by defaults (issue 30): every run reaches its bound or ends with a status that
says why, and no start fails (the default start is the stuck linear response, hbjax._solve, with the fallbacks of
hbjax._continuation._start). Fixed seeds; the parameter ranges of real under-platform dampers (Griffin 1980;
Sanliturk & Ewins 1996): k_d/k 0.5–5, β = μN₀/Q₁ 0.3–4, ζ 0.005–0.05, η 0–0.9, H = 7, the start frequency drawn in
0.2–0.8 (below the stuck resonance √(1 + k_d/k) and the free one, 1), continued to 2.5."""

import numpy as np
import pytest

import hbjax as hb


def _griffin_family(n, seed):
    rng = np.random.default_rng(seed)
    return [dict(kd_over_k=rng.uniform(0.5, 5.0), beta=rng.uniform(0.3, 4.0), zeta=rng.uniform(0.005, 0.05),
                 eta=rng.uniform(0.0, 0.9), delta=rng.uniform(0.0, 2 * np.pi), start=rng.uniform(0.2, 0.8))
            for _ in range(n)]


def test_100_griffin_frfs_at_H7_start_and_end_by_defaults():
    statuses = []
    for p in _griffin_family(100, 30):
        start = p.pop("start")
        br = hb.frf(hb.models.griffin(**p), omega=(start, 2.5), harmonics=7, warn=False)
        statuses.append(br.status)
        assert br.info["start"]["method"] is not None
        w = np.asarray(br.omega)
        assert w[0] == start                                   # started where asked, by the default start
        if br.status == hb.RESULTS.REACHED_BOUND:
            assert abs(w[-1] - 2.5) <= 1e-12
    counts = {s.name: statuses.count(s) for s in set(statuses)}
    assert hb.RESULTS.START_FAILED not in statuses, counts
    assert all(s.message for s in statuses)
    assert statuses.count(hb.RESULTS.REACHED_BOUND) == 100, counts


def _wedge_family(n, seed):
    """1-DOF oscillators (m = k = 1) on a wedge contact u_t = x, u_n = r·x with a normal load n0 + kn·r·x that opens
    over part of the cycle once the amplitude exceeds n0/(kn·r)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        kt, kn, r = rng.uniform(0.5, 3.0), rng.uniform(0.5, 3.0), rng.uniform(0.2, 1.0)
        el = hb.elements.contact([1.0], [r], kt=kt, kn=kn, mu=rng.uniform(0.2, 0.8), n0=rng.uniform(0.05, 0.5))
        model = hb.Model(M=[[1.0]], C=[[2 * rng.uniform(0.01, 0.05)]], K=[[1.0]], force=[rng.uniform(0.1, 0.5)],
                         elements=[el])
        out.append((model, el, rng.uniform(0.2, 0.8)))
    return out


@pytest.mark.slow
def test_60_contact_frfs_with_liftoff_by_defaults():
    statuses, opened = [], 0
    for model, el, start in _wedge_family(60, 30):
        br = hb.frf(model, omega=(start, 2.5), harmonics=7, warn=False)
        statuses.append(br.status)
        assert np.asarray(br.omega)[0] == start
        X = np.asarray(br.X)
        fractions = [float(el.liftoff_fraction(br.basis, br.basis.as_matrix(x))) for x in X[:: max(len(X) // 20, 1)]]
        opened += max(fractions) > 0
    counts = {s.name: statuses.count(s) for s in set(statuses)}
    assert hb.RESULTS.START_FAILED not in statuses, counts
    assert all(s.message for s in statuses)
    assert statuses.count(hb.RESULTS.REACHED_BOUND) == 60, counts
    assert opened >= 30, opened                               # the family does lift off
