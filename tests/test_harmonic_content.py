"""Internal resonances located as events on mode branches (issue 31): hb.HarmonicContent, the share
ρ_h = X̂_hᴴ M X̂_h / Σ_k X̂_kᴴ M X̂_k of harmonic h in the motion, where it crosses a level or peaks.

References: the formula by hand on a two-harmonic motion; NLvib 1.3's example 04 under GNU Octave
(benchmarks/peers/nlvib_modes_driver.py: its shapes' ρ_3 at each of its points, computed in Octave), whose
1:3 tongue hands the mode to the second mode at 3ω: ρ_3 rises from 0.002 to 0.998 and back.
"""

import json
from pathlib import Path

import numpy as np
import pytest

import hbjax as hb
from hbjax._continuation._events import HarmonicContent

PEER = json.loads((Path(__file__).parents[1] / "benchmarks/peers/nlvib_modes.json").read_text())


def test_content_by_hand():
    """M = diag(1, 3), x = (cos θ + 2 sin 3θ, 0.5 cos θ): harmonic 1 carries 1 + 3·0.25 = 1.75 of the mass-weighted
    motion, harmonic 3 carries 4, so ρ_1 = 1.75/5.75 and ρ_3 = 4/5.75 (1e-14)."""
    model = hb.Model(M=np.diag([1.0, 3.0]), C=np.zeros((2, 2)), K=np.eye(2), force=[0.0, 0.0])
    basis = hb.fourier.HarmonicBasis((0, 1, 2, 3), 2, 16)

    class P:
        pass

    p = P()
    p.basis, p.model = basis, model
    Xm = np.zeros((basis.n_rows, 2))
    Xm[basis.cos_row(1)] = [1.0, 0.5]
    Xm[basis.sin_row(3), 0] = 2.0
    X = basis.as_vector(Xm)
    assert float(HarmonicContent(harmonic=3).content(p, X)) == pytest.approx(4 / 5.75, abs=1e-14)
    assert float(HarmonicContent(harmonic=1).content(p, X)) == pytest.approx(1.75 / 5.75, abs=1e-14)


def test_bad_input_names_the_argument():
    with pytest.raises(ValueError, match="harmonic: must be an integer >= 0"):
        hb.HarmonicContent(harmonic=-1)
    with pytest.raises(ValueError, match="level: the share of harmonic 3 must lie in"):
        hb.HarmonicContent(harmonic=3, level=1.5)


def _crossings(a, w, rho, level):
    """(a, ω) where NLvib's sampled ρ crosses ``level``, linear in log a and ω between its two points."""
    out = []
    for i in np.where(np.diff(np.sign(rho - level)) != 0)[0]:
        f = (level - rho[i]) / (rho[i + 1] - rho[i])
        out.append((10 ** ((1 - f) * np.log10(a[i]) + f * np.log10(a[i + 1])), (1 - f) * w[i] + f * w[i + 1]))
    return out


def test_one_to_three_tongue_of_nlvib_04_located():
    """NLvib example 04, normalisation="all", H = 9, 62 points from a = 0.1 (through the 1:3 loop): the two
    crossings of ρ_3 = 0.5 and the peak of ρ_3 are located where NLvib's own shapes put them: ω to 1e-6 and a to
    2e-3 (NLvib's samples are 4 % apart in a there; measured 4e-4, 1e-4, ω 1e-7) and the peak at NLvib's sampled
    maximum (a to 1e-3, ω to 1e-6: the loop's far end, a = 6.367, where the mode is 99.8 % the second mode)."""
    K = np.array([[2.0, -1.0], [-1.0, 2.0]])
    m = hb.Model(M=np.eye(2), C=np.zeros((2, 2)), K=K, force=[0.0, 0.0],
                 elements=[hb.elements.cubic_spring(w=[1, 0], k=0.5)])
    events = (hb.Fold(), hb.HarmonicContent(harmonic=3, level=0.5), hb.HarmonicContent(harmonic=3, level=None))
    br = hb.nonlinear_mode(m, amplitude=(0.1, 10 ** np.pi), harmonics=9, normalisation="all", max_points=62,
                           events=events, warn=False)
    N = br.basis.n_coef
    level = [e for e in br.events if e.kind == "harmonic_content"]
    peak = [e for e in br.events if e.kind == "harmonic_peak"]
    d = PEER["04"]
    a, w, rho = (np.asarray(d[k]) for k in ("a", "omega", "rho3"))
    ref = _crossings(a[:300], w[:300], rho[:300], 0.5)
    assert len(level) == len(ref) == 2 and len(peak) == 1
    for e, (ar, wr) in zip(level, ref):
        assert e.converged
        assert 10 ** e.y[-1] == pytest.approx(ar, rel=2e-3) and e.y[N] == pytest.approx(wr, abs=1e-6)
    k = int(np.argmax(rho[:300]))
    assert 10 ** peak[0].y[-1] == pytest.approx(a[k], rel=1e-3) and peak[0].y[N] == pytest.approx(w[k], abs=1e-6)
    assert float(HarmonicContent(harmonic=3).content(br.problem, peak[0].y[:N])) == pytest.approx(rho[k], abs=1e-3)
