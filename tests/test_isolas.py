"""trace_isolas on a 3-mass ring: closed isolas, symmetric duplicates removed (vs an independent orbit count),
catalogue resume after an interruption, and time-integration states on stable segments of traced branches."""

import itertools
import warnings

import numpy as np
import pytest

import hbjax as hb
from hbjax.studies.isolas import Catalogue, anticontinuum_seeds, canonical_pattern, recount_unique, symmetry_images, trace_isolas
from hbjax.studies.isolas._trace import on_branch
from hbjax.thesis.ch9_ring.study import hb_stable_states_by_ti
from hbjax.timeint import smooth

N = 3
KW = dict(bounds=(-0.4, 0.6), ds=0.005, ds_max=0.02, max_points=400, batch=8, switch=False)
PATTERNS = ["".join(p) for p in itertools.product("0+-", repeat=N) if set(p) != {"0"}]


@pytest.fixture(scope="module")
def traced(tmp_path_factory):
    model = hb.models.ring(n=N, xi1=0.1)
    seeds = anticontinuum_seeds(model, PATTERNS)
    out = tmp_path_factory.mktemp("cat_full")
    lines = []
    cat = trace_isolas(model, seeds, out=out, progress=lines.append, **KW)
    return model, seeds, cat, out, lines


def test_seed_orbits_and_deduplication(traced):
    model, seeds, cat, out, lines = traced
    # independent count of the seed orbits under D_3 x {sign}: D_3 = S_3 permutes the 3 masses freely, so an
    # orbit is a multiset of symbols, identified with its sign flip
    multisets = {tuple(sorted(c)) for c in itertools.combinations_with_replacement("0+-", N) if set(c) != {"0"}}
    flip = {"+": "-", "-": "+", "0": "0"}
    orbits = {min(m, tuple(sorted(flip[c] for c in m))) for m in multisets}
    assert len(orbits) == 5
    assert len({canonical_pattern(p) for p in PATTERNS}) == len(orbits)
    # all 26 seeds handled; every traced branch is new, every other seed was recognised (image or on a branch)
    assert set(cat.seeds_done) | set(cat.seeds_skipped) == set(range(len(PATTERNS)))
    assert 1 <= len(cat.unique) <= len(orbits)
    assert len(cat.branches) == len(cat.unique)
    assert len(lines) >= len(cat.branches)  # a progress line per branch
    traced_patterns = {canonical_pattern(PATTERNS[int(b.origin.split()[1])]) for b in cat.branches}
    assert len(traced_patterns) == len(cat.branches)  # no orbit traced twice
    # a rotated, reflected, sign-flipped and time-shifted copy of a branch is recognised as that branch only
    b0 = cat.branches[0]
    img = np.stack([symmetry_images(cat.basis, x, k=1, reflect=True, sign=-1, phase=0.9) for x in b0.X])
    idx = np.linspace(0, len(img) - 1, 8).astype(int)
    ok, _, dist = on_branch(cat.basis, img[idx], b0.param[idx], b0.X, b0.param, 0.015)
    assert ok and dist < 1e-9
    for b in cat.branches[1:]:
        assert not on_branch(cat.basis, img[idx], b0.param[idx], b.X, b.param, 0.015)[0]


def test_isola_closes_and_contains_time_integration_state(traced):
    model, seeds, cat, out, lines = traced
    closed = [b for b in cat.unique if b.closed]
    assert closed, "no closed isola found"
    for b in closed:
        # closure: the last point is within one step of the first in [X, xi1]
        gap = np.sqrt(np.sum((b.y[-1, :-2] - b.y[0, :-2]) ** 2) + (b.y[-1, -1] - b.y[0, -1]) ** 2)
        assert gap < KW["ds_max"]
        assert 0.0 < b.param.min() and b.param.max() < 0.2025 + 1e-6  # inside the bistability zone
    # TI at xi1 = 0.1 with one mass kicked: its polished state lies on a traced branch at a stable point
    ss = smooth.steady_state(model, np.array([[0.3, 0.0, 0.0]]), t_settle=400.0, harmonics=(1,))
    assert int(ss.status[0]) == smooth.SteadyStatus.PERIODIC
    sol = smooth.to_solutions(model, ss)[0]
    x = np.asarray(sol.X)
    hits = []
    for b in cat.unique:
        ok, (perm, sign), d = on_branch(cat.basis, x[None], np.array([0.1]), b.X, b.param, 1e-3)
        if ok:
            hits.append(b)
    assert hits, "the TI state is on no traced branch"
    b = hits[0]
    # nearest point at xi1 = 0.1 with the same U_max is stable
    near = np.argmin(np.abs(b.param - 0.1) + np.abs(b.U_max - 0.5 * np.sum(x * x)))
    assert abs(b.U_max[near] - 0.5 * np.sum(x * x)) < 1e-3
    assert bool(b.stable[near])


def test_resume_after_interruption(traced, tmp_path):
    model, seeds, cat, out, lines = traced

    class Stop(Exception):
        pass

    count = []

    def interrupting(line):
        if line.startswith("branch"):
            count.append(line)
            if len(count) == 2:
                raise Stop

    with pytest.raises(Stop):
        trace_isolas(model, seeds, out=tmp_path, progress=interrupting, **KW)
    partial = Catalogue.load(tmp_path)
    assert len(partial.branches) == 2
    resumed = trace_isolas(model, seeds, out=tmp_path, progress=None, **KW)
    assert len(resumed.branches) == len(cat.branches)
    for a, b in zip(resumed.branches, cat.branches):
        assert a.origin == b.origin and a.closed == b.closed
        np.testing.assert_allclose(a.U_max, b.U_max, atol=1e-12)
    assert sorted(resumed.seeds_done) == sorted(cat.seeds_done)
    reloaded = Catalogue.load(tmp_path)
    assert reloaded.summary()["branches_unique"] == cat.summary()["branches_unique"]


def test_an_earlier_piece_of_a_later_branch_stops_counting(traced, tmp_path):
    # a closed isola traced first as a short piece (max_points = 15 each way, from its seed), then whole from a
    # point of its far side (a second seed, resumed run): the whole isola is new (the piece does not contain it),
    # and the piece lies on it, so it is marked subsumed_by the whole one and the unique count is 1, as the recount
    # from scratch (both directions) says
    model, seeds, cat, out, lines = traced
    iso = next(b for b in cat.unique if b.closed)
    s0 = seeds[int(iso.origin.split()[1])]
    crossings = np.flatnonzero(np.diff(np.sign(iso.param - 0.1)))
    far = max(crossings, key=lambda j: np.linalg.norm(iso.X[j] - np.asarray(s0[0])))
    s1 = (iso.X[far], float(iso.omega[far]))
    kw = {**KW, "batch": 1}
    piece = trace_isolas(model, [s0], out=tmp_path, progress=None, **{**kw, "max_points": 15})
    assert not piece.branches[0].closed and len(piece.unique) == 1
    lines = []
    both = trace_isolas(model, [s0, s1], out=tmp_path, progress=lines.append, **kw)
    assert [b.closed for b in both.branches] == [False, True] and both.branches[1].duplicate_of is None
    assert both.branches[0].subsumed_by == 1 and [b.id for b in both.unique] == [1]
    assert recount_unique(both) == 1 and any("contains branch(es) 0" in line for line in lines)
    assert Catalogue.load(tmp_path).branches[0].subsumed_by == 1


def test_hb_stable_states_by_time_integration_and_hill_at_three_harmonics(traced):
    # the reverse check of the chapter-9 pipeline: time integration (Dopri8) from every state that the
    # one-harmonic Hill analysis calls stable at xi1 = 0.1. Independent reference for the classification:
    # the monodromy matrix of the time integration. One harmonic misses the slow phase dynamics between
    # neighbouring masses (their multipliers sit at 1 ± 0.03), so the state is polished with harmonics
    # (1, 3) and Hill's method there must agree with the monodromy wherever the latter is clear-cut.
    model, seeds, cat, out, lines = traced
    recs = hb_stable_states_by_ti(model, cat, 0.1, t_settle=600.0)
    assert len(recs) >= 2
    single = [r for r in recs if r["n_vibrating"] == 1]
    assert single and all(r["confirmed"] for r in single)  # the one-mass state: periodic, stable, same energy
    m = model.with_params(xi1=0.1)
    fine = hb.make_basis(m, (1, 3))
    checked = 0
    for r in recs:
        if r["ti_status"] != "periodic":
            continue
        assert r["energy_error"] < 0.1  # one-harmonic truncation (measured ~7 %)
        if abs(r["ti_mu_max"] - 1) < 2e-3:
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            sol = hb.solve(m, omega=r["omega"], harmonics=(1, 3), guess=hb.embed(cat.basis, fine, np.array(r["X"])))
        assert int(sol.status) == 0
        mu = float(np.max(np.abs(hb.floquet(sol).multipliers)))
        assert (mu < 1) == (r["ti_mu_max"] < 1), (r, mu)
        assert abs(mu - r["ti_mu_max"]) < 0.02  # (1, 3) truncation: measured 6e-3 on the amplitude mode
        checked += 1
    assert checked >= 1
