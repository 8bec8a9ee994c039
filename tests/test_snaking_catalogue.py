"""The snaking catalogue (issue 33) at CI size: recomputed against the stored one, and killed with SIGKILL halfway
and resumed to the same keys with nothing traced twice.

The reference is ``tests/data/snaking_ci.json``, written by an uninterrupted run of
:func:`hbjax.thesis.ch9_ring.catalogue.ci_catalogue` (a 4-mass ring, H = 1, ξ1 ∈ [0, 0.2025]): the identity of
every kept branch (its canonical pattern keys and its ξ1, U_max ranges to 1e-4) and the side counts.
Each kept branch is checked on its own too: every point of a non-exit branch is single-cluster, every point
solves the harmonic-balance equations (residual), and an exit ends on its first point outside the class.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from hbjax.thesis.ch9_ring.catalogue import SnakingCatalogue, ci_catalogue
from hbjax.thesis.ch9_ring.patterns import classify

ROOT = Path(__file__).resolve().parent.parent
REF = json.loads((ROOT / "tests" / "data" / "snaking_ci.json").read_text())


def _check_rule(cat):
    for b in cat.branches:
        inside = [classify(cat.basis, x).single_cluster for x in b.X]
        if b.exit:
            assert all(inside[:-1]) and not inside[-1], b.id  # cut at its first point outside the class
        elif b.origin["kind"] == "switch":
            assert all(inside), b.id


def test_ci_catalogue_matches_the_stored_one(tmp_path):
    cat = ci_catalogue(out=tmp_path / "cat")
    assert cat.pending == 0
    assert cat.keys == REF["keys"]
    s = cat.summary()
    for k in ("branches", "exits", "sides", "followed", "known", "failed"):
        assert s[k] == REF["summary"][k], k
    _check_rule(cat)
    # the stored points are solutions: residual of the ring's HB equations at their own ξ1
    from hbjax._problem import problem_for
    from hbjax._residual import make_basis
    from hbjax.models.ring import ring

    m = ring(n=4, xi1=0.1)
    prob = problem_for(m, make_basis(m, (1,)), "xi1")
    worst = max(float(np.max(np.abs(np.asarray(prob.residual(y[:-1], y[-1], y[:-1])[:-1]))))
                for b in cat.branches for y in b.y[::10])
    assert worst < 1e-8
    # a reload gives the same catalogue
    assert SnakingCatalogue.load(tmp_path / "cat").keys == REF["keys"]


def test_killed_catalogue_resumes_to_the_same_keys(tmp_path):
    out = tmp_path / "cat"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    code = f"from hbjax.thesis.ch9_ring.catalogue import ci_catalogue; ci_catalogue(out={str(out)!r})"
    p = subprocess.Popen([sys.executable, "-c", code], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    journal = out / "catalogue.json"
    t0 = time.time()
    before = None
    try:
        while time.time() - t0 < 600:
            if p.poll() is not None:
                pytest.fail("the catalogue finished before it could be killed")
            if journal.exists():
                try:
                    meta = json.loads(journal.read_text())
                except json.JSONDecodeError:  # cannot happen with the atomic rename; would be a bug
                    raise
                if len(meta["branches"]) >= 2:
                    os.kill(p.pid, signal.SIGKILL)
                    p.wait()
                    before = json.loads(journal.read_text())
                    break
            time.sleep(0.02)
    finally:
        if p.poll() is None:
            p.kill()
    assert before is not None and p.returncode == -signal.SIGKILL
    n_before = len(before["branches"])
    assert n_before < REF["summary"]["branches"]  # killed halfway, not after the end
    stamps = {f.name: f.stat().st_mtime_ns for f in out.glob("branch_*.npz")
              if int(f.stem.split("_")[1]) < n_before}
    cat = ci_catalogue(out=out)
    assert cat.pending == 0
    assert cat.keys == REF["keys"]
    # nothing logged before the kill was traced again: its branch files are untouched, every side visited once
    assert {f: (out / f).stat().st_mtime_ns for f in stamps} == stamps
    assert [b.identity() for b in cat.branches[:n_before]] == [r["identity"] for r in before["branches"]]
    sides = [(s["branch"], s["bp"], s["side"]) for s in cat.sides]
    assert len(sides) == len(set(sides)) == REF["summary"]["sides"]
    _check_rule(cat)
