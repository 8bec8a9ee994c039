"""Random families of friction FRFs by defaults (issue 30): every run reaches its bound or ends with a status that
says why, and no start fails (the default start is the stuck linear response, hbjax._solve, with the fallbacks of
hbjax._continuation._start). Fixed seeds; the parameter ranges of real under-platform dampers (Griffin 1980;
Sanliturk & Ewins 1996): k_d/k 0.5–5, β = μN₀/Q₁ 0.3–4, ζ 0.005–0.05, η 0–0.9, H = 7, the start frequency drawn in
0.2–0.8 (below the stuck resonance √(1 + k_d/k) and the free one, 1), continued to 2.5."""

import numpy as np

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

