"""Fig 7.13 (dimensionless dissipation, DYN against QSTC) as committed in docs/reproduction: its numbers against
references computed here, without rerunning the study.

* the QSTC values against eqs 7.30 and 7.33 evaluated in the test (closed forms, as typeset; they agree with the
  quasi-static march, which the stored claims check);
* every claim against its stored check (Newmark for DYN: relative 5e-3, absolute 2e-3 for the limit; the
  quasi-static march for QSTC: 2e-3);
* the low-frequency end of the DYN table (Ω = 0.02) against the QSTC line (the quasi-static limit, within 5 %,
  the reading of Fig 7.6's "tends to 1 - β");
* at η = 0 the dissipation is the same for δ = 0° and 90° (the normal load does not vary: identical orbits).
"""

import csv
import json
import math
from pathlib import Path

import numpy as np

DOCS = Path(__file__).resolve().parent.parent / "docs" / "reproduction"


def _claims():
    return {c["key"]: c for c in json.loads((DOCS / "cache" / "fig7.13-full.json").read_text())["claims"]}


def _table(name):
    with open(DOCS / f"fig7.13-{name}.csv") as fh:
        rows = list(csv.DictReader(fh))
    return {k: np.array([float(r[k]) if r[k] not in ("", "nan") else np.nan for r in rows]) for k in rows[0]}


def test_qstc_values_are_eqs_7_30_and_7_33():
    c = _claims()
    for lab, b, d in (("a", 0.2, 0), ("b", 0.9, 0), ("c", 0.2, 90), ("d", 0.9, 90)):
        e = 0.9
        if d == 0:
            ref = 4 * (1 - b) * (1 - b * e * e) / (1 - b * b * e * e)
        else:
            r = math.sqrt(1 + b * b * e * e)
            ref = 4 * (r - b) / (1 + b * b * e * e)
        assert abs(c[f"7.13-qstc-{lab}"]["ours"] - ref) < 1e-12
        assert abs(c[f"7.13-qstc-{lab}"]["check"] / ref - 1) < 2e-3  # the quasi-static march
    q = _table("qstc")
    assert abs(q["W_a"][0] - 4 * (1 - 0.2)) < 1e-12 and abs(q["W_b"][0] - 4 * (1 - 0.9)) < 1e-12  # η = 0: 4(1 - β)


def test_every_check_of_the_committed_claims_passes():
    for k, c in _claims().items():
        if c["check"] is None:
            continue
        err = abs(c["ours"] - c["check"]) if c["check_abs"] else abs(c["ours"] / c["check"] - 1)
        assert err <= c["check_tol"], (k, c["ours"], c["check"])


def test_low_frequency_limit_and_constant_normal_load():
    q = _table("qstc")
    for lab in "abcd":
        t = _table(f"panel_{lab}")
        assert t["omega"][0] <= 0.02 + 1e-12
        for i, e in enumerate((0.0, 0.3, 0.6, 0.9)):
            assert abs(t[f"W_eta{e:g}"][0] / q[f"W_{lab}"][i] - 1) < 0.05, (lab, e)  # as 7.6-qstc-limit
    for b0, b9 in (("a", "c"), ("b", "d")):
        a, c = _table(f"panel_{b0}"), _table(f"panel_{b9}")
        ok = np.isfinite(a["W_eta0"]) & np.isfinite(c["W_eta0"])
        assert ok.sum() > 10 and np.max(np.abs(a["W_eta0"][ok] - c["W_eta0"][ok])) < 1e-9
