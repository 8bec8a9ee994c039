"""Random families of friction FRFs by defaults (issue 30): every run reaches its bound or ends with a status that
says why, and no start fails (the default start is the stuck linear response, hbjax._solve, with the fallbacks of
hbjax._continuation._start). Fixed seeds; the parameter ranges of real under-platform dampers (Griffin 1980;
Sanliturk & Ewins 1996): k_d/k 0.5–5, β = μN₀/Q₁ 0.3–4, ζ 0.005–0.05, η 0–0.9, H = 7, the start frequency drawn in
0.2–0.8 (below the stuck resonance √(1 + k_d/k) and the free one, 1), continued to 2.5.

The 60 contact FRFs with lift-off (1-DOF on a wedge-type 2-D contact, preloads and gaps, H = 5 by defaults) run
in benchmarks/bench_contact_family.py, stored in benchmarks/contact_family_results.json: a few members recomputed
against it here, and the whole family (slow)."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

import hbjax as hb

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from bench_contact_family import family, run_member  # noqa: E402

STORED = json.loads((Path(__file__).resolve().parents[1] / "benchmarks/contact_family_results.json").read_text())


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



def _same_as_stored(i, got):
    ref = STORED["members"][i]
    assert ref["params"] == family(i + 1)[i]                  # the stored family is this seed's
    assert got["status"] == ref["status"], (i, got["status"], ref["status"])
    assert abs(got["omega_end"] - ref["omega_end"]) <= 1e-9
    assert abs(got["max_liftoff"] - ref["max_liftoff"]) <= 1e-6
    assert abs(got["peak_h1"] - ref["peak_h1"]) <= 1e-6 * ref["peak_h1"]


@pytest.mark.parametrize("i", [3, pytest.param(6, marks=pytest.mark.slow)])                       # a gap that closes; a preload that opens half the cycle
def test_contact_family_members_equal_stored(i):
    _same_as_stored(i, run_member(STORED["members"][i]["params"]))


@pytest.mark.slow
def test_60_contact_frfs_with_liftoff_by_defaults():
    """Every member: the default start (none fails), the bound reached or a status with its reason; the family
    lifts off (preloads that open, gaps that close) as stored."""
    rows = []
    for i, p in enumerate(family(60)):
        got = run_member(p)
        _same_as_stored(i, got)
        rows.append(got)
    statuses = [r["status"] for r in rows]
    assert "START_FAILED" not in statuses
    assert all(r["message"] for r in rows)
    assert all(abs(r["omega_end"] - 3.0) <= 1e-12 for r in rows if r["status"] == "REACHED_BOUND")
    assert sum(r["max_liftoff"] > 0.2 for r in rows) >= 30
    assert sum(p["n0"] < 0 and r["min_liftoff"] < 1 for p, r in zip(family(60), rows)) >= 10     # gaps that close
    assert statuses.count("REACHED_BOUND") == STORED["summary"]["counts"].get("REACHED_BOUND", 0)
