"""NLvib-PEACE's example PEACE03 (a 30-node clamped-free FE beam, Jenkins contact at 0.4 L, nonlinear mode by EPMC)
rebuilt with `hb.models.friction_beam` and checked against NLvib's own numbers.

The reference, ``benchmarks/peers/nlvib_peace03.json``, is our measurement: NLvib-PEACE (github.com/maltekrack/NLvib,
branch NLvib-PEACE, commit f603c73) run under GNU Octave 7.3 by ``python benchmarks/bench_peace03.py --store``
(driver ``benchmarks/peers/nlvib_peace03_driver.py``: the example's setup, fsolve TolFun = TolX = 1e-13, its AFT of
the elastic dry friction element with N = 2^9 samples). It holds NLvib's points (log10 a, ω, D) of the example's
stages and the ROM's free-interface frequencies.
"""

import json
from pathlib import Path

import numpy as np

import hbjax as hb

PEER = json.loads((Path(__file__).resolve().parent.parent / "benchmarks" / "peers" / "nlvib_peace03.json").read_text())
A_RANGE = (10**-3.5, 1.5)


def _errors(model, H, stage, every=1):
    """max |Δω/ω|, max |ΔD/D| of hbjax's mode (``nonlinear_mode_at`` from its branch) at NLvib's points."""
    br = hb.nonlinear_mode(model, amplitude=A_RANGE, harmonics=H, normalisation="all")
    assert br.status == hb.RESULTS.REACHED_BOUND
    s = PEER[stage]
    ew, eD = [], []
    for lam, w, D in list(zip(s["log10a"], s["omega"], s["D"]))[::every]:
        p = hb.nonlinear_mode_at(model, 10.0**lam, harmonics=H, guess=br)
        ew.append(abs(float(p.omega) / w - 1))
        eD.append(abs(float(p.xi) / (2 * float(p.omega)) / D - 1))
    return max(ew), max(eD)


def test_beam_free_interface_frequencies_equal_nlvib():
    """`hb.models.beam` (29 Hermite elements) gives the ROM's 5 free-interface frequencies of NLvib's
    FE_EulerBernoulliBeam to 1e-8 (measured 2.4e-9: NLvib integrates the element matrices by adaptive quadrature)."""
    K = np.asarray(hb.models.friction_beam(5).K)
    assert np.max(np.abs(np.sqrt(np.diag(K)) / PEER["omega_free_rom"] - 1)) <= 1e-8


def test_mode_5_modes_H11_equals_nlvib_with_its_aft():
    """5 modes, H = 11 (the example's reference continuation, NLvib's 76 points, every 3rd): with NLvib's own
    discretisation of the contact (the sampled hysteresis on N = 2^9 samples, `method="aft"`), hbjax's ω and D equal
    NLvib's to 1e-7 and 1e-6 relative (measured 2.6e-9 and 5.4e-8: the FE quadrature above, and NLvib's tolerances)."""
    ew, eD = _errors(hb.models.friction_beam(5, method="aft", n_samples=512), 11, "ref", every=3)
    assert ew <= 1e-7 and eD <= 1e-6


def test_mode_5_modes_H11_exact_element_against_nlvib():
    """The same with hbjax's exact Jenkins element: ω to 1e-4 (measured 9.9e-6), D to 5e-4 (measured 2.3e-4, near
    log10 a = −2.9 where slip starts): the difference is NLvib's AFT sampling error, O(N^-2) (hbjax's own AFT on 2^9 samples
    differs from its exact element as much, on 2^11 samples ~16× less: benchmarks/bench_peace03.py). Slow lane."""
    ew, eD = _errors(hb.models.friction_beam(5), 11, "ref", every=3)
    assert ew <= 1e-4 and eD <= 5e-4


def test_low_fidelity_mode_1_mode_H1_equals_nlvib():
    """1 mode, H = 1 (the example's low-fidelity model): exact element against NLvib's AFT on 2^9 samples to 1e-5 in ω
    and 1e-4 in D (measured 2.9e-6, 2.8e-5)."""
    ew, eD = _errors(hb.models.friction_beam(1), 1, "lo", every=2)
    assert ew <= 1e-5 and eD <= 1e-4
