"""``hbjax reproduce``: the claim verdicts, the resumable cache, the report, and the committed full report.

* The verdict logic is exact arithmetic (a 1 % regression against a reference with a 0.5 % tolerance fails).
* The cheap studies are recomputed at small size through the CLI (the same code as the full run), their
  independent checks asserted; a rerun loads them from the cache.
* The committed full-resolution report (docs/reproduction/) is checked against its cached data: every
  registered study is there, every claim is a row of the table, every independent check passes, and the
  stored numbers still satisfy their own references (the tolerances of the claims, ≤ 0.5 % where the
  reference is a time integration or a refined solve).
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from hbjax.cli import main
from hbjax import thesis as rep
from hbjax.thesis.registry import Claim

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs" / "reproduction"
CHEAP = ("eq9.10", "orbits", "fig7.3")
#: checks the committed full run fails, each explained in its study's remark (issue 13, open)
OPEN_CHECKS: set = set()


def test_claim_verdicts_catch_a_one_percent_regression():
    ok = Claim("k", "§", "w", "q", ours=1.004, thesis=1.0, thesis_tol=0.005, check=1.0, check_tol=5e-3)
    assert ok.check_ok and ok.thesis_ok and ok.verdict.startswith("agrees")
    bad = Claim("k", "§", "w", "q", ours=1.01, thesis=1.0, thesis_tol=0.005, check=1.0, check_tol=5e-3)
    assert bad.check_ok is False and bad.thesis_ok is False
    assert math.isclose(bad.check_error, 0.01, rel_tol=1e-12)
    assert "refuted" in bad.verdict and "+1 %" in bad.verdict  # ≈: the miss in per cent
    assert Claim("k", "§", "w", "q", ours=0.69, thesis=0.7, relation="<").thesis_ok
    assert not Claim("k", "§", "w", "q", ours=0.71, thesis=0.7, relation="<").thesis_ok
    absolute = Claim("k", "§", "w", "q", ours=3e-11, check=0.0, check_tol=1e-10, check_abs=True)
    assert absolute.check_ok and absolute.thesis_ok is None and absolute.verdict.startswith("not checkable")
    with pytest.raises(ValueError, match="relation"):
        Claim("k", "§", "w", "q", ours=1.0, relation="~")


def test_registry_covers_the_three_chapters():
    keys = [s.key for s in rep.STUDIES]
    assert len(keys) == len(set(keys))
    assert {s.chapter for s in rep.STUDIES} == {7, 8, 9}
    for k in ("fig7.3", "fig7.16-7.17", "fig8.7", "fig8.10", "fig8.9", "fig7.14", "fig9.3"):
        assert k in keys
    with pytest.raises(ValueError, match="--only"):
        rep.select(keys=["fig0.0"])


def _rows(report: str) -> list[str]:
    return [ln for ln in report.splitlines() if ln.startswith("| ") and not ln.startswith("| #")]


@pytest.mark.slow  # the CLI reproduces the cheap studies twice
def test_small_cli_run_checks_and_resumes(tmp_path, capsys):
    args = ["reproduce", "--small", "--out", str(tmp_path)] + [a for k in CHEAP for a in ("--only", k)]
    assert main(args) == 0
    report = (tmp_path / "report.md").read_text()
    outcomes = {p.stem: json.loads(p.read_text()) for p in (tmp_path / "cache").glob("*-small.json")}
    assert set(outcomes) == {f"{k}-small" for k in CHEAP}
    claims = [Claim(**c) for o in outcomes.values() for c in o["claims"]]
    assert len(_rows(report)) == len(claims) >= 20
    for c in claims:
        assert c.words.replace("|", "\\|") in report
        if c.check is not None:
            assert c.check_ok, (c.key, c.ours, c.check, c.check_tol)
    by = {c.key: c for c in claims}
    # Fig 7.3: 10, 6, 2, 0 stops (exact integers, Newmark agrees)
    assert [int(by[f"7.3-stops-{w}"].ours) for w in (0.05, 0.09, 0.47, 0.76)] == [10, 6, 2, 0]
    # slowly settling orbits: periodic and in energy balance to 1e-10
    for b in (0.05, 0.1, 0.2):
        assert by[f"7.orbit-period-{b}"].ours < 1e-10
        assert abs(by[f"7.orbit-energy-{b}"].ours / by[f"7.orbit-energy-{b}"].check - 1) < 1e-10
    # eq 9.10 table: ω_6 = √1.04 and the typeset formula's missing square root
    assert abs(by["9.10-omega6"].ours - math.sqrt(1.04)) < 1e-12
    assert by["9.10-typeset"].thesis_ok is False
    capsys.readouterr()
    # a rerun loads every study from the cache
    assert main(args) == 0
    err = capsys.readouterr().err
    assert err.count("cached") == len(CHEAP) and "computing" not in err


def _committed():
    cache = DOCS / "cache"
    return {p.name[: -len("-full.json")]: json.loads(p.read_text()) for p in cache.glob("*-full.json")}


def test_committed_full_report_is_complete_and_its_checks_pass():
    stored = _committed()
    assert set(stored) == {s.key for s in rep.STUDIES}, "docs/reproduction is not a full run of every study"
    for s in rep.STUDIES:  # the stored data is that of the registered code (its version), at full settings
        assert stored[s.key]["version"] == s.version and stored[s.key]["small"] is False, s.key
    report = (DOCS / "report.md").read_text()
    claims = [Claim(**c) for o in stored.values() for c in o["claims"]]
    assert len(_rows(report)) == len(claims)
    failed = {c.key for c in claims if c.check_ok is False}
    # the open item of issue 13 (see the Fig 8.10 remark): exactly these checks fail; a new failure or a fix shows
    assert failed == OPEN_CHECKS, failed
    for c in claims:
        if c.check is not None:
            assert c.check_tol <= 5e-3, c.key


def test_committed_numbers_against_closed_forms():
    """Stored full-run numbers, re-derived here from closed forms that do not need the engine."""
    stored = _committed()
    by = {c["key"]: Claim(**c) for o in stored.values() for c in o["claims"]}
    from hbjax.thesis.ch8_griffin.peaks import griffin_single_harmonic_peak, stuck_peak

    A, w = stuck_peak(1.5, 0.1)
    assert abs(by["8.7-stuck-peak"].ours / A - 1) < 1e-6
    assert abs(by["8.7-stuck-omega"].ours / w - 1) < 1e-6
    # β_opt at one harmonic: the stored engine value is a minimum of Griffin's closed-form peak
    b1 = by["8.7-beta-opt-H1"].ours
    p = [griffin_single_harmonic_peak(b1 * f)[0] for f in (0.99, 1.0, 1.01)]
    assert p[1] < p[0] and p[1] < p[2]
    assert abs(by["8.7-peak-opt-H1"].ours / p[1] - 1) < 1e-8
    # the extremal ratios at k_d/k = 1.5 and the in-phase one at 10 against their Newmark checks, within 0.5 %
    assert abs(by["8.7-inphase-min-beta"].ours / (1.5 * A) - 1) < 1e-4  # the η = 0 curve's kink into full stick
    for key in ("8.7-inphase-min", "8.7-quad-max", "8.10-inphase-kd10", "8.10-quad-kd10", "8.10-super-kd10"):
        c = by[key]
        assert c.check is not None and abs(c.ours / c.check - 1) < 5e-3, key
    # Fig 8.10 at k_d/k = 10: converged in H (H = 9 against H = 13), main resonance against the superharmonic
    for key in ("8.10-quad-kd10-H", "8.10-inphase-kd10-H"):
        assert abs(by[key].ours / by[key].check - 1) < 5e-3, key
    assert by["8.10-quad-kd10"].ours < by["8.10-quad-kd10-H1"].ours < 1.5  # the thesis's 1.4 is one harmonic's
    assert by["8.10-ok"].ours == 0  # every continuation and peak of Fig 8.10 converged
    q = np.array([by["7.41-qstc-W0"].ours, by["7.41-qstc-W0"].thesis])
    assert abs(q[0] / q[1] - 1) < 1e-9


def test_compare_against_the_committed_run_finds_missing_rows_and_moved_numbers():
    from hbjax.thesis.registry import Outcome

    stored = _committed()
    outcomes = [Outcome(s, {}, [Claim(**c) for c in stored[s.key]["claims"]], 0.0, True) for s in rep.STUDIES]
    same = rep.compare(outcomes, DOCS, small=False)
    assert same.ok and same.worst == 0.0 and same.rows == sum(len(o.claims) for o in outcomes)
    moved = outcomes[0].claims[0]
    moved.ours *= 1.01  # a 1 % regression of one number
    cmp = rep.compare(outcomes, DOCS, small=False)
    assert not cmp.ok and [d[0] for d in cmp.differ] == [moved.key]
    assert math.isclose(cmp.differ[0][3], 0.01 / 1.01, rel_tol=1e-9)
    # a small run lacking a thesis statement (every row of it) misses it; numbers are not compared
    lost = outcomes[1].claims[-1]
    outcomes[1].claims = [c for c in outcomes[1].claims if (c.where, c.words) != (lost.where, lost.words)]
    cmp = rep.compare(outcomes, DOCS, small=True)
    assert cmp.missing == [f"{lost.where}: {lost.words}"] and not cmp.differ and not cmp.ok
    assert "1 of its" in cmp.summary() and "thesis statements" in cmp.summary()
