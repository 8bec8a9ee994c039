"""Chapter 9 to the end (issue 13 item 3): the harmonics-(1, 3) isola catalogue switched to exhaustion and the
twelve steps of the snaking diagram.

* The stored full results (``docs/reproduction/ring-h13/`` and the ``isolas``/``steps`` cache of the committed
  report) are asserted from the files: counts raw and modulo symmetry recounted from the stored branches,
  switching exhausted (every side of every located branch point logged), every step's monodromy against Hill's
  method (1, 3) and its U_max against a refined solve (1, 3, 5, 7).
* A small catalogue (3-mass ring) is recomputed and checked the same way, its branches against the HB residual;
  an interrupted run of it, resumed from its directory (and from a thinned copy without stored branch-point
  tangents, as the stored (1, 3) catalogue is), ends with the uninterrupted run's branches, switching exhausted.
* A small version of the steps (k = 1, 2, short integration) is recomputed: its persistence, settling and
  stability equal the stored full run's, its U_max and multipliers agree with it.
"""

import json
from collections import Counter
from pathlib import Path

import jax
import numpy as np
import pytest

import hbjax as hb
from hbjax.studies.isolas import Catalogue, anticontinuum_seeds, recount_unique, trace_isolas
from hbjax.thesis.ch9_ring.study import block_patterns
from hbjax.thesis.ch9_ring.claims import CATALOGUE_DIR, small_catalogue
from hbjax.thesis.ch9_ring.snaking_steps import snaking_steps

ROOT = Path(__file__).resolve().parent.parent
CACHE = ROOT / "docs" / "reproduction" / "cache"


def teardown_module():
    jax.clear_caches()


def _stored(key):
    meta = json.loads((CACHE / f"{key}-full.json").read_text())
    with np.load(CACHE / f"{key}-full.npz") as z:
        tables = {t: {c: z[f"{t}/{c}"] for c in cols} for t, cols in meta["tables"].items()}
    return {c["key"]: c for c in meta["claims"]}, tables


def _bookkept(cat):
    """Every logged side of a located branch point was followed, found known or failed; a followed side produced
    the branch it names; a known one names a catalogued branch. Returns the sides left unvisited."""
    n_bp = sum(sum(e["kind"] == "branch_point" and e["converged"] for e in b.events)
               for b in cat.branches if b.duplicate_of is None)
    ids = {b.id: b for b in cat.branches}
    for e in cat.switches:
        assert e["outcome"] in ("followed", "known", "failed")
        if e["outcome"] == "followed":
            assert ids[e["target"]].origin.startswith(f"switch from {e['branch']} ")
        if e["outcome"] == "known":
            assert e["target"] in ids
    assert cat.switches_pending == 2 * n_bp - len(cat.switches) >= 0
    return cat.switches_pending


def test_stored_catalogue_counts_and_exhaustion():
    cat = Catalogue.load(CATALOGUE_DIR)
    claims, tables = _stored("isolas")
    s = cat.summary()
    assert (s["branches_raw"], s["branches_unique"], s["closed_unique"]) == (
        claims["9.8-raw"]["ours"], claims["9.8-branches"]["ours"], claims["9.8-closed"]["ours"])
    assert cat.basis.harmonics == (1, 3) and cat.basis.n_dof == 12
    assert _bookkept(cat) == claims["9.9-exhausted"]["ours"]
    # modulo symmetry: the recount from scratch (both directions, ~20 CPU s on the stored branches) of the report
    assert claims["9.8-branches"]["check"] == s["branches_unique"]
    # no two closed isolas are images of each other (polyline test both ways, any group element)
    closed = [b for b in cat.unique if b.closed]
    assert recount_unique(Catalogue(basis=cat.basis, param=cat.param, branches=closed)) == len(closed)
    assert claims["9.8-branches"]["thesis"] == 53
    assert int(tables["counts"]["unique"][0]) == s["branches_unique"]


def test_stored_phase_loops_are_points_of_the_snaking_diagram():
    # the claim 9.8-phase-loops of the committed report, from the stored branches: the loops at one ξ1 are closed,
    # their relative phase makes whole turns (a closed branch must come back to its phases: integers, two here),
    # and exactly the masses of two groups separated by resting masses turn
    from hbjax.studies.isolas import is_phase_loop, phase_windings

    cat = Catalogue.load(CATALOGUE_DIR)
    claims, _ = _stored("isolas")
    loops = [b for b in cat.unique if is_phase_loop(cat.basis, b)]
    assert claims["9.8-phase-loops"]["ours"] == len(loops) == 2 == claims["9.8-phase-loops"]["check"]
    for b in loops:
        turns = phase_windings(cat.basis, b)
        assert b.closed and np.ptp(b.param) < 3e-4
        moving = np.flatnonzero(np.abs(turns) > 0.5)
        np.testing.assert_allclose(np.abs(turns[moving]), 2.0, atol=0.02)
        # one group turns against another: the first vibrating mass (the reference) and its group do not, and a
        # resting mass lies between the groups on the ring
        vib = np.flatnonzero(np.abs(phase_windings(cat.basis, b, vib_frac=0.2)) > 0.5)
        assert len(vib) >= 1 and 0 not in vib
        u = hb.studies.isolas.energy_shares(cat.basis, b.X[0])
        resting = np.flatnonzero(u < 0.01)
        assert any(m + 1 in vib or m - 1 in vib for m in resting)


@pytest.fixture(scope="module")
def small():
    return small_catalogue()[0]


@pytest.mark.slow  # switching to exhaustion on the 3-ring
def test_small_catalogue_switched_to_exhaustion(small):
    cat = small
    assert _bookkept(cat) == 0  # switching ran to exhaustion
    s = cat.summary()
    assert s["branches_unique"] >= 5 and s["switches"]["followed"] >= 3
    assert recount_unique(cat) == s["branches_unique"]
    m = hb.models.ring(n=3, xi1=0.1)
    for b in cat.unique:  # every traced point solves the HB equations (harmonics (1, 3)) at its own xi1
        for y in b.y[:: max(1, len(b.y) // 5)]:
            r = hb.hb_residual(m.with_params(xi1=float(y[-1])), cat.basis, y[:-2], float(y[-2]))
            assert float(np.max(np.abs(np.asarray(r)))) < 1e-8


@pytest.mark.slow  # two resumed catalogues
def test_interrupted_switching_resumes_to_the_uninterrupted_catalogue(small, tmp_path):
    # the settings of small_catalogue, interrupted by max_switches, then resumed from its directory (the queue is
    # rebuilt from the catalogue's branch points and switch log) and from a legacy copy: every 3rd point in
    # float32, without the stored branch-point points and tangents (recomputed from the thinned points). The
    # reference is the uninterrupted run: same symmetry-unique branches (no branch of either run is new to the
    # other: the recount of the union), every branch-point side visited once.
    m = hb.models.ring(n=3, xi1=0.1)
    seeds = anticontinuum_seeds(m, block_patterns(3, ("alternating",)), (1, 3))
    kw = dict(harmonics=(1, 3), switch=True, max_points=300, batch=4, progress=None)
    # interrupted just after the first switch that the uninterrupted run followed (known/failed sides are logged
    # as they are met, followed ones after their batch: the first followed side was met at most this far in)
    cap = 1 + [e["outcome"] for e in small.switches].index("followed")
    part = trace_isolas(m, seeds, out=tmp_path / "a", max_switches=cap, **kw)
    assert part.switches_pending > 0 and part.summary()["switches"]["followed"] >= 1
    legacy = Catalogue.load(tmp_path / "a")
    for b in legacy.branches:
        b.bp_y = b.bp_t = None
    legacy.save(tmp_path / "b", stride=3, dtype=np.float32)
    assert "bp_y" not in np.load(tmp_path / "b" / "branch_0000.npz").files
    n_ref = recount_unique(small)
    for d in ("a", "b"):
        res = trace_isolas(m, seeds, out=tmp_path / d, max_switches=None, **kw)
        assert res.switches[: len(part.switches)] == part.switches
        assert _bookkept(res) == 0
        # one log entry per side of every located branch point (a branch may pass one branch point twice)
        logged = Counter((e["branch"], round(e["param"], 9), e["side"]) for e in res.switches)
        located = Counter((b.id, round(e["param"], 9), side) for b in res.unique for e in b.events
                          if e["kind"] == "branch_point" and e["converged"] for side in (1, -1))
        assert logged == located
        assert recount_unique(res) == n_ref
        assert recount_unique(Catalogue(basis=res.basis, param=res.param, branches=small.unique + res.unique)) == n_ref


def test_stored_steps():
    claims, tables = _stored("steps")
    st = tables["states"]
    assert len(st["k"]) == 23  # k = 1..12 in phase, k = 2..12 in antiphase
    ok = (st["settled"] == 1) & (st["persists"] == 1)
    # the counts of the report, from the table
    found = len({int(k) for k in st["k"][ok]})
    assert claims["9.5-steps"]["ours"] == found == claims["9.5-steps"]["check"]
    stable = len({int(k) for k in st["k"][ok & (st["stable_ti"] == 1)]})
    assert claims["9.5-steps-stable"]["ours"] == stable == claims["9.5-steps-stable"]["check"]
    assert claims["9.5-persist"]["ours"] == int(st["persists"].sum())
    assert claims["9.5-settled"]["ours"] == int(ok.sum())
    # monodromy vs Hill (1, 3): same verdict, |μ| within 3e-3 (measured 1.8e-3); vs Hill (1, 3, 5, 7) within 1e-3
    # (measured 7e-4: the slowest states settle to ~1e-4 in amplitude); U_max vs the (1, 3, 5, 7) solve
    assert np.all(st["stable_ti"][ok] == st["stable_hill"][ok])
    assert np.max(np.abs(st["mu_ti"][ok] - st["mu_hill"][ok])) < 3e-3
    assert np.max(np.abs(st["mu_ti"][ok] - st["mu_ref"][ok])) < 1e-3
    # one harmonic (the thesis's truncation) misclassifies some of them; (1, 3) none
    h1 = ok & np.isfinite(st["stable_coarse"])
    wrong = int(np.sum(st["stable_coarse"][h1] != st["stable_ti"][h1]))
    assert claims["9.8-hill-h1"]["ours"] == wrong >= 1
    assert claims["9.8-hill-h13"]["ours"] == 0
    assert 0 < claims["9.7-h1-energy"]["ours"] == pytest.approx(np.max(1 - st["U_max_coarse"][h1] / st["U_max_ti"][h1]))
    # placed states: the catalogue's Hill verdict at the crossing is that of the polished state
    placed = ok & (st["branch"] >= 0) & np.isfinite(st["branch_stable_hill"])
    assert placed.sum() >= 10 and np.all(st["branch_stable_hill"][placed] == st["stable_hill"][placed])
    assert np.max(np.abs(st["U_max_ti"][ok] / st["U_max_ref"][ok] - 1)) < 2e-3
    # where the polished states lie: on a branch of the stored catalogue, or counted as missing from it
    polished = np.isfinite(st["U_max_hb"])
    assert claims["9.5-off-catalogue"]["ours"] == int(np.sum(polished & (st["branch"] < 0)))
    assert claims["9.5-steps-persist"]["ours"] == len({int(k) for k in st["k"][st["persists"] == 1]})
    # the one-mass state is stable; the 12-mass antiphase state is the last linear mode
    one = np.flatnonzero(st["k"] == 1)[0]
    assert ok[one] and st["stable_ti"][one] == 1
    assert claims["9.7-last-mode"]["ours"] > 0.98


@pytest.mark.slow  # time integration of the step states
def test_steps_small_recompute_matches_stored():
    _, tables = _stored("steps")
    st = tables["states"]
    res = snaking_steps(ks=(1, 2), t_chunk=300.0, t_max=600.0, progress=None)
    assert res["steps_found"] == 2
    for s in res["states"]:
        i = np.flatnonzero((st["k"] == s["k"]) & (st["alternating"] == (s["kind"] == "alternating")))[0]
        assert (s["persists"], s["settled"], s["stable_ti"], s["stable_hill"]) == (
            bool(st["persists"][i]), bool(st["settled"][i]), bool(st["stable_ti"][i]), bool(st["stable_hill"][i]))
        assert abs(s["U_max_ti"] / st["U_max_ti"][i] - 1) < 1e-3
        assert abs(s["mu_ti"] - st["mu_ti"][i]) < 1e-3
        # the independent references of this run: Hill (1, 3) and the refined solve
        assert abs(s["mu_ti"] - s["mu_hill"]) < 3e-3 and abs(s["mu_ti"] - s["mu_ref"]) < 1e-3
        assert abs(s["U_max_ti"] / s["U_max_ref"] - 1) < 2e-3


@pytest.mark.parametrize("bad", [dict(ks=(0,)), dict(t_chunk=10.0, t_max=5.0), dict(n=1)])
def test_snaking_steps_validates(bad):
    with pytest.raises(ValueError):
        snaking_steps(**bad)


def test_fig911_pairs_against_the_stored_catalogue():
    """Figs 9.11–9.12 (study ``fig9.11-9.12``): the committed numbers against the stored catalogue's records, a
    fresh Newton solve of the marked points and the energy distances recomputed from their definitions."""
    from hbjax.studies.isolas import energy_shares, symmetric_period, u_max
    from hbjax.thesis.ch9_ring.pairs import SAME_TOL, energy_distances

    claims, tables = _stored("fig9.11-9.12")
    meta = json.loads((CATALOGUE_DIR / "catalogue.json").read_text())
    rec = {r["id"]: r for r in meta["branches"]}
    pts, pairs = tables["points"], tables["pairs"]
    a_id, b_id = int(pts["branch"][0]), int(pts["branch"][-1])
    # the localisation counts against the tracer's records (every traced point, first-harmonic amplitudes)
    assert [claims[k]["ours"] for k in ("9.11-A-min", "9.11-A-max")] == rec[a_id]["n_vibrating"] == [2, 3]
    assert [claims[k]["ours"] for k in ("9.11-B-min", "9.11-B-max")] == rec[b_id]["n_vibrating"]
    closed = [tuple(r["n_vibrating"]) for r in meta["branches"] if r["closed"] and r["duplicate_of"] is None]
    assert claims["9.11-pair-found"]["ours"] == closed.count((2, 3)) * closed.count((3, 4)) == 0
    # branch A: open in the record, closed modulo symmetry after the stated number of stored points
    cat = Catalogue.load(CATALOGUE_DIR)
    A = next(b for b in cat.branches if b.id == a_id)
    assert not rec[a_id]["closed"] and symmetric_period(cat.basis, A) == 69
    assert f"after {69} stored points" in claims["9.11-A-closed"]["quantity"]
    reached = next(b for b in cat.branches if b.id == 0)  # symmetric between two bounds: its ends are images
    assert reached.status == "reached_bound" and symmetric_period(cat.basis, reached) is None
    # a marked point of A re-solved here from the stored float32 point: Ũ_max and ũ_i as committed
    m = hb.models.ring(12)
    u_cols = [f"u{i + 1}" for i in range(12)]
    for j in (0, 3):
        i = int(np.argmin(np.abs(A.param - pts["xi1"][j]) + np.abs(A.U_max - pts["U_max"][j])))
        y = A.y[i]
        sol = hb.solve(m.with_params(xi1=float(y[-1])), omega=float(y[-2]), harmonics=(1, 3), n_time=cat.basis.n_time,
                       guess=y[:-2], warn=False)
        assert int(sol.status) == hb.RESULTS.CONVERGED
        assert abs(u_max(cat.basis, np.asarray(sol.X)) / pts["U_max"][j] - 1) < 1e-8
        assert abs(pts["U_max"][j] / A.U_max[i] - 1) < 1e-5  # the catalogue stores float32
        np.testing.assert_allclose(energy_shares(cat.basis, np.asarray(sol.X)), [pts[c][j] for c in u_cols], atol=1e-8)
    # the pairs: at one ξ1, the same count; sorted distance ≤ symmetry-and-swap ≤ symmetry alone (any permutation is
    # bounded below by the sorted distance); the verdicts follow from the stated tolerance
    assert np.all(pairs["n_a"] == pairs["n_b"]) and claims["9.12-same-count"]["ours"] == 4
    for k in range(4):
        ua = np.array([pts[c][k] for c in u_cols])
        ub = np.array([pts[c][8 + k] for c in u_cols])
        assert pts["xi1"][k] == pts["xi1"][8 + k]
        d_perm = np.max(np.abs(np.sort(ua) - np.sort(ub)))
        d_sym = min(np.max(np.abs(np.roll(w, r) - ub)) for w in (ua, ua[::-1]) for r in range(12))
        assert pairs["d_perm"][k] == pytest.approx(d_perm, abs=1e-12) and pairs["d_sym"][k] == pytest.approx(d_sym)
        assert d_perm - 1e-12 <= pairs["d_swap"][k] <= d_sym + 1e-12
    assert claims["9.12-permutation"]["ours"] == np.sum(pairs["d_perm"] <= SAME_TOL) == 0
    assert claims["9.12-swap"]["ours"] == np.sum(pairs["d_swap"] <= SAME_TOL) == 0
    gap = np.max(np.abs(pairs["U_b"] / pairs["U_a"] - 1))
    assert claims["9.12-energy"]["ours"] == pytest.approx(gap) and gap < 0.01
    # energy_distances on a vector built from a known symmetry and swap: exactly zero where the definition says so
    u = np.array([1.0, 0.8, 0.6, 0.3, 0.1, 0, 0, 0, 0, 0, 0.05, 0.02])
    g = np.roll(u[::-1], 4)
    v = g.copy()
    k = int(np.argmax(g))
    v[[k, k + 1]] = v[[k + 1, k]]  # the largest mass exchanged with its neighbour (the thesis: masses 7 and 8)
    dp, ds, dw, sw = energy_distances(u, v)
    assert dp == 0 and dw == 0 and ds > 0.1 and energy_distances(u, g)[1] == 0
    with pytest.raises(ValueError, match="u, v"):
        energy_distances(u, v[:-1])
