"""NLvib's example 06 (two springs with geometric nonlinearity: a multivariate polynomial stiffness) rebuilt with
``hb.elements.polynomial`` and default settings: the FRF reaches both bounds and its located peak equals NLvib's
(stored from benchmarks/bench_contact.py's Octave run, tests/data/nlvib_contact_peaks.json) to 1e-4. The same
discretisation (H = 7, alias-free), so the difference is NLvib's sampling of the branch (step 0.005)."""

import json
from pathlib import Path

import numpy as np

import hbjax as hb

PEER = json.loads((Path(__file__).parent / "data" / "nlvib_contact_peaks.json").read_text())


def test_example_06_peak_equals_nlvib():
    om1, om2 = 1.13, 2.0
    c = (om1 ** 2 + om2 ** 2) / 2
    p = [[2, 0], [1, 1], [0, 2], [3, 0], [2, 1], [1, 2], [0, 3]]
    E = [[3 * om1 ** 2 / 2, om2 ** 2 / 2], [om2 ** 2, om1 ** 2], [om1 ** 2 / 2, 3 * om2 ** 2 / 2],
         [c, 0], [0, c], [c, 0], [0, c]]
    m = hb.Model(M=np.eye(2), C=np.diag([2e-3 * om1, 1e-2 * om2]), K=np.diag([om1 ** 2, om2 ** 2]),
                 force=[1e-3, 1e-3], elements=[hb.elements.polynomial(np.eye(2), p, E)])
    br = hb.frf(m, omega=(0.8, 1.6), harmonics=7)
    w = np.asarray(br.omega)
    assert br.ok and w.min() <= 0.8 + 1e-9 and w.max() >= 1.6 - 1e-9
    pk = hb.studies.peak(m, omega=(0.8, 1.6), harmonics=7, dof=0, measure="h1", branch=br)
    ref = PEER["06"]["peak"]
    assert int(pk.status) == 0
    assert abs(float(pk.amplitude) - ref["amplitude"]) <= 1e-4 * ref["amplitude"]
    assert abs(float(pk.omega) - ref["omega"]) <= 1e-4
    assert float(pk.amplitude) >= PEER["06"]["sampled_peak"]["amplitude"]        # located, not sampled
