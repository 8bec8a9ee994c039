"""The open tree's growth by localisation pattern and its end estimate (issue 33, hbjax.thesis.ch9_ring.open_tree).

References: hand-made pattern keys and a hand-made journal (counts, pending sides and the end worked out by hand);
the stored 12-ring journal, whose pending sides the run logged itself (2·Σ branch points − sides, at every
side) against the reconstruction from the side log; the recurrence's end against the closed form of its
continuous version P(t) = P − (t − S) + 2b ∫ f (a quadratic while the fitted f is positive), within one side.
"""

import json

import numpy as np
import pytest

from hbjax.thesis.ch9_ring.open_tree import JOURNAL, end_estimate, extrapolate, growth_by_class, key_class


def test_key_class():
    assert key_class("+00000000000") == (1, 1, "±")
    assert key_class("+-+000000000") == (3, 1, "±")
    assert key_class("+j+000000000") == (3, 1, "i/j")
    assert key_class("+0000+000000") == (2, 2, "±")
    assert key_class("+00-0000+00-") == (4, 3, "±")  # masses 12 and 1 are neighbours: one arc of two
    assert key_class("+-+-+-+-+-+-") == (12, 1, "±")
    assert key_class("000000000000") == (0, 0, "±")


def _branch(i, kind, bp, keys, k):
    return {"id": i, "origin": {"kind": kind}, "n_branch_points": bp, "exit": False, "keys": keys, "n_vibrating": [1, k]}


def _journal():
    branches = [_branch(0, "seed", 2, ["+00000"], 1), _branch(1, "seed", 3, ["+-0000"], 2),
                _branch(2, "seed", 1, ["+i-j00", "+0+000"], 4), _branch(3, "switch", 2, ["+0-0+0"], 3),
                _branch(4, "switch", 0, ["++++++"], 6)]
    out = ["followed", "known", "failed", "followed", "known", "known"]
    target = [3, 3, None, 4, 0, 1]
    sides = [{"branch": 0, "bp": 0, "side": 1, "outcome": o, "target": t} for o, t in zip(out, target)]
    return {"branches": branches, "sides": sides}


def test_growth_by_class_by_hand():
    g = growth_by_class(_journal())
    assert g["sides"].tolist() == [0, 1, 2, 3, 4, 5, 6]
    assert g["branches"].tolist() == [3, 4, 4, 4, 5, 5, 5]
    # pending: 2·(2 + 3 + 1) = 12 queued by the seeds, + 4 at side 1 (branch 3), + 0 at side 4, − one per side
    assert g["pending"].tolist() == [12, 15, 14, 13, 12, 11, 10]
    assert g["single_cluster"][-1] == 3 and g["multi_cluster"][-1] == 2  # branches 2 (+0+) and 3 (+0-0+)
    assert g["quarter"][-1] == 1 and g["in_anti"][-1] == 4
    assert [g[f"k{lo}_{lo + 2}"][-1] for lo in (1, 4, 7, 10)] == [3, 2, 0, 0]


def test_end_estimate_by_hand():
    est = end_estimate(_journal())
    # the second half (sides 4, 5, 6: followed, known, known) on a line: slope −1/2, f0 = 1/3 + 5/2
    assert est["slope"] == pytest.approx(-0.5, abs=1e-12) and est["f0"] == pytest.approx(1 / 3 + 2.5, abs=1e-12)
    assert est["b"] == 0.0  # branch 4, found at side 4, has no branch point
    # f(7) < 0 → 0: the 10 pending sides drain one per side, no new branch
    assert est["ends"] and est["sides_end"] == 16 and est["branches_end"] == 5


def test_extrapolate_against_the_continuous_closed_form():
    # f falls to 0 at t = 2000 with P(t) = 100 + t − 5e-4 t² > 0 there (P(2000) = 100): then one side per side
    e = extrapolate(P=100, F=70, S=0, f0=0.2, slope=-1e-4, b=5)
    assert e["ends"] and e["ratio"] == pytest.approx(2 * 5 * (0.2 - 1e-4))
    assert abs(e["sides_end"] - 2100) <= 1 and abs(e["branches_end"] - (70 + 0.2 * 2000 - 0.5e-4 * 2000**2)) <= 1
    # the root of P(t) = 10 − 0.1 t − 5e-5 t² before f reaches 0: t = (−0.1 + √0.012) / 1e-4
    e = extrapolate(P=10, F=0, S=0, f0=0.09, slope=-1e-5, b=5)
    assert abs(e["sides_end"] - (-0.1 + np.sqrt(0.012)) / 1e-4) <= 1
    # constant f: P falls at 1 − 2bf per side when 2bf < 1, never when 2bf ≥ 1
    e = extrapolate(P=50, F=10, S=300, f0=0.05, slope=0.0, b=4)
    assert e["sides_end"] == 300 + np.ceil(50 / 0.6) and e["branches_end"] == pytest.approx(10 + 0.05 * 84)
    e = extrapolate(P=50, F=10, S=300, f0=0.2, slope=0.0, b=4, horizon=100_000)
    assert not e["ends"] and np.isnan(e["sides_end"]) and e["ratio"] == pytest.approx(1.6)


def test_stored_journal_pending_and_classes():
    meta = json.loads(JOURNAL.read_text())
    g = growth_by_class(meta)
    S = len(meta["sides"])
    assert g["sides"][-1] == S == meta["summary"]["sides"]
    # the pending sides the run logged at every side, against the reconstruction from the side log
    assert g["pending"][1:].tolist() == [float(r["pending"]) for r in meta["growth"]]
    assert g["branches"][1:].tolist() == [float(r["branches"]) for r in meta["growth"]]
    # the classes partition the branches
    assert np.all(g["single_cluster"] + g["multi_cluster"] == g["branches"])
    assert np.all(g["in_anti"] + g["quarter"] == g["branches"])
    assert np.all(sum(g[f"k{lo}_{lo + 2}"] for lo in (1, 4, 7, 10)) == g["branches"])


def test_write_diagram_thins_each_branch(tmp_path):
    from hbjax.thesis.ch9_ring.open_tree import write_diagram

    run = tmp_path / "run"
    run.mkdir()
    lengths = (7, 250)
    meta = {"branches": [{"id": i} for i in range(len(lengths))]}
    (run / "catalogue.json").write_text(json.dumps(meta))
    for i, n in enumerate(lengths):
        lam = np.linspace(0.01 * (i + 1), 0.2, n)
        np.savez(run / f"branch_{i:04d}.npz", y=np.c_[np.zeros((n, 3)), lam], U_max=lam ** 2)
    with np.load(write_diagram(run, tmp_path / "d.npz", max_points=60)) as d:
        ids, xi, U = d["id"], d["xi1"], d["U_max"]
    # one NaN after each branch; at most 60 points each, its two ends kept, U_max read with its own xi1
    parts = np.split(np.arange(ids.size), np.flatnonzero(np.isnan(ids)) + 1)[:-1]
    assert [len(p) - 1 for p in parts] == [7, 60]
    for i, p in enumerate(parts):
        p = p[:-1]
        assert np.all(ids[p] == i) and xi[p[0]] == pytest.approx(0.01 * (i + 1)) and xi[p[-1]] == 0.2
        assert np.allclose(U[p], xi[p] ** 2, rtol=0, atol=0)
